// SPDX-License-Identifier: MIT
// A main() for a fuzz harness without libFuzzer: every file named, or in a
// directory named, goes through LLVMFuzzerTestOneInput once, in name order. A
// harness aborts on a broken invariant, so a regression input that crashes again
// fails the test; under TILT_SANITIZE a memory error does too.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int *argc, char ***argv);

namespace fs = std::filesystem;

namespace {

bool run_file(const fs::path &p)
{
	std::ifstream in(p, std::ios::binary);
	if (!in) {
		std::fprintf(stderr, "cannot read %s\n", p.c_str());
		return false;
	}
	const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
	// A copy of exactly `size` bytes, as libFuzzer passes them: a read past the
	// end is caught by AddressSanitizer.
	std::vector<std::uint8_t> data(bytes.begin(), bytes.end());
	LLVMFuzzerTestOneInput(data.data(), data.size());
	return true;
}

} // namespace

int main(int argc, char **argv)
{
	if (LLVMFuzzerInitialize)
		LLVMFuzzerInitialize(&argc, &argv);
	std::size_t inputs = 0;
	bool ok = true;
	for (int i = 1; i < argc; ++i) {
		const fs::path arg = argv[i];
		std::error_code ec;
		if (fs::is_directory(arg, ec)) {
			std::vector<fs::path> files;
			for (const auto &e : fs::directory_iterator(arg))
				if (e.is_regular_file())
					files.push_back(e.path());
			std::sort(files.begin(), files.end());
			for (const auto &f : files) {
				ok = run_file(f) && ok;
				++inputs;
			}
		} else if (fs::exists(arg, ec)) {
			ok = run_file(arg) && ok;
			++inputs;
		} else {
			// regressions/<name>/ exists only once a fuzzer has found something.
			std::printf("%s: none\n", arg.c_str());
		}
	}
	std::printf("%zu inputs replayed\n", inputs);
	return ok && inputs > 0 ? 0 : 1;
}
