// SPDX-License-Identifier: MIT
#include "tilt/read_file.hpp"

#include <cerrno>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tilt/errno_text.hpp"
#include "tilt/error.hpp"
#include "tilt/unique_fd.hpp"

namespace tilt {

const char *file_type_name(unsigned mode)
{
	switch (mode & S_IFMT) {
	case S_IFREG:
		return "a regular file";
	case S_IFDIR:
		return "a directory";
	case S_IFIFO:
		return "a FIFO";
	case S_IFCHR:
		return "a character device";
	case S_IFBLK:
		return "a block device";
	case S_IFSOCK:
		return "a socket";
	case S_IFLNK:
		return "a symbolic link";
	default:
		return "not a regular file";
	}
}

std::string size_text(std::size_t bytes)
{
	constexpr std::size_t kib = 1024, mib = kib * kib;
	if (bytes >= mib && bytes % mib == 0)
		return std::to_string(bytes / mib) + " MiB";
	if (bytes >= kib && bytes % kib == 0)
		return std::to_string(bytes / kib) + " KiB";
	return std::to_string(bytes) + " bytes";
}

std::string read_file(const std::filesystem::path &path, std::size_t max_bytes)
{
	const std::string name = path.string();
	auto fail = [&](const std::string &reason, int code) {
		return file_error("cannot read " + name + ": " + reason, name, reason, code);
	};
	// O_NONBLOCK: opening a FIFO without a writer would wait for one forever. It
	// changes nothing for the regular file that is all this goes on to read.
	const unique_fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK));
	if (!fd) {
		const int e = errno;
		throw fail(e == ENOENT ? "it does not exist" : errno_text(e), e);
	}
	struct stat st {};
	if (::fstat(fd.get(), &st) < 0) {
		const int e = errno;
		throw fail(errno_text(e), e);
	}
	if (S_ISDIR(st.st_mode))
		throw fail("it is a directory", EISDIR);
	if (!S_ISREG(st.st_mode))
		throw fail(std::string("it is ") + file_type_name(st.st_mode) + ", not a regular file", 0);
	const std::string too_large = "larger than the " + size_text(max_bytes) + " limit";
	if (st.st_size > 0 && static_cast<std::size_t>(st.st_size) > max_bytes)
		throw fail(too_large + " (" + std::to_string(st.st_size) + " bytes)", EFBIG);

	// st_size is a hint only: the file may grow while it is read, and /proc and
	// sysfs files say 0. The limit holds for what is actually read.
	std::string text;
	text.reserve(static_cast<std::size_t>(st.st_size));
	char buf[16384];
	for (;;) {
		const ssize_t r = ::read(fd.get(), buf, sizeof(buf));
		if (r < 0) {
			if (errno == EINTR)
				continue;
			const int e = errno;
			throw fail(errno_text(e), e);
		}
		if (r == 0)
			break;
		if (text.size() + static_cast<std::size_t>(r) > max_bytes)
			throw fail(too_large, EFBIG);
		text.append(buf, static_cast<std::size_t>(r));
	}
	return text;
}

} // namespace tilt
