// SPDX-License-Identifier: MIT
// tilt::read_file, the reader of outside input: a regular file or a clear refusal,
// never a wait on a FIFO, never an endless read of a device.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "temp_dir.hpp"
#include "tilt/error.hpp"
#include "tilt/read_file.hpp"

using namespace tilt;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

struct refused {
	std::string what;
	int code = -1;
};

refused refusal(const fs::path &p, std::size_t limit = default_read_limit)
{
	try {
		(void)read_file(p, limit);
	} catch (const file_error &e) {
		return {e.what(), e.code()};
	}
	return {"accepted"};
}

} // namespace

TEST(ReadFile, ReadsARegularFileWhole)
{
	temp_dir d;
	std::string text;
	for (int k = 0; k < 5000; ++k)
		text += std::to_string(k) + '\n';
	text += std::string("\0binary\xff", 8);
	std::ofstream(d / "f", std::ios::binary) << text;
	EXPECT_EQ(read_file(d / "f"), text);
	std::ofstream(d / "empty").close();
	EXPECT_EQ(read_file(d / "empty"), "");
	fs::create_symlink(d / "f", d / "link");
	EXPECT_EQ(read_file(d / "link"), text);
}

TEST(ReadFile, MissingFileHasCodeEnoent)
{
	temp_dir d;
	const auto r = refusal(d / "none");
	EXPECT_EQ(r.code, ENOENT);
	EXPECT_THAT(r.what, HasSubstr("cannot read " + (d / "none").string() + ": it does not exist"));
}

// Regression: tiltd's startup read a calibration that was a FIFO and waited forever.
// Bounded by an alarm: if the reader blocks, the test dies instead of hanging.
TEST(ReadFile, FifoIsRefusedWithoutBlocking)
{
	temp_dir d;
	ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0600), 0);
	::alarm(30);
	const auto r = refusal(d / "fifo");
	::alarm(0);
	EXPECT_THAT(r.what, HasSubstr((d / "fifo").string() + ": it is a FIFO, not a regular file"));
}

// Regression: /dev/zero as a calibration ended in std::bad_alloc.
TEST(ReadFile, DevicesAreRefusedUnread)
{
	EXPECT_THAT(refusal("/dev/zero").what, HasSubstr("/dev/zero: it is a character device, not a regular file"));
	temp_dir d;
	fs::create_symlink("/dev/zero", d / "zero");
	EXPECT_THAT(refusal(d / "zero").what, HasSubstr("character device"));
}

// Regression: tiltctl import DIRECTORY said "file is empty".
TEST(ReadFile, DirectoryIsNamedAsOne)
{
	temp_dir d;
	fs::create_directory(d / "sub");
	const auto r = refusal(d / "sub");
	EXPECT_THAT(r.what, HasSubstr("sub: it is a directory"));
	EXPECT_EQ(r.code, EISDIR);
}

TEST(ReadFile, SizeLimitIsExact)
{
	temp_dir d;
	std::ofstream(d / "at", std::ios::binary) << std::string(4096, 'a');
	std::ofstream(d / "over", std::ios::binary) << std::string(4097, 'a');
	EXPECT_EQ(read_file(d / "at", 4096).size(), 4096u);
	const auto r = refusal(d / "over", 4096);
	EXPECT_THAT(r.what, HasSubstr("larger than the 4 KiB limit (4097 bytes)"));
	EXPECT_EQ(r.code, EFBIG);
	EXPECT_THAT(refusal(d / "over", 1u << 20).what, "accepted");
}

TEST(ReadFile, SizeTextIsReadable)
{
	EXPECT_EQ(size_text(1u << 20), "1 MiB");
	EXPECT_EQ(size_text(512u << 10), "512 KiB");
	EXPECT_EQ(size_text(1000), "1000 bytes");
}
