// SPDX-License-Identifier: MIT
#include "tilt/atomic_file.hpp"

#include <array>
#include <cerrno>
#include <ctime>
#include <ostream>
#include <streambuf>
#include <string>

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tilt/errno_text.hpp"
#include "tilt/error.hpp"
#include "tilt/read_file.hpp"
#include "tilt/unique_fd.hpp"

namespace tilt {

namespace {

file_error write_error(const std::filesystem::path &target, const std::string &reason, int code)
{
	return file_error("cannot write " + target.string() + ": " + reason, target.string(), reason,
			  code);
}

// Six characters from the kernel's random pool; a name taken by then is retried.
std::string random_suffix()
{
	static constexpr char alphabet[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
	std::array<unsigned char, 6> bytes{};
	if (::getrandom(bytes.data(), bytes.size(), GRND_NONBLOCK) != static_cast<ssize_t>(bytes.size())) {
		// Early boot without entropy: the pid and the clock still differ per try.
		static unsigned counter = 0;
		unsigned v = static_cast<unsigned>(::getpid()) * 2654435761u + ++counter +
			     static_cast<unsigned>(::clock());
		for (auto &b : bytes) {
			b = static_cast<unsigned char>(v);
			v = v * 1103515245u + 12345u;
		}
	}
	std::string s;
	for (const unsigned char b : bytes)
		s += alphabet[b % (sizeof(alphabet) - 1)];
	return s;
}

std::filesystem::path directory_of(const std::filesystem::path &target)
{
	return target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
}

// What atomic_file names its temp files after `target`: "." + name + ".tmp-" and
// six characters of random_suffix()'s alphabet.
constexpr std::size_t suffix_length = 6;

std::string temp_stem(const std::filesystem::path &target)
{
	return "." + target.filename().string() + ".tmp-";
}

bool is_temp_name(const std::string &name, const std::string &stem)
{
	if (name.size() != stem.size() + suffix_length || name.compare(0, stem.size(), stem) != 0)
		return false;
	for (std::size_t i = stem.size(); i < name.size(); ++i) {
		const char c = name[i];
		if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')))
			return false;
	}
	return true;
}

// Writes the stream's bytes to the temp file; remembers the first error.
class fd_buffer final : public std::streambuf {
public:
	explicit fd_buffer(int fd) : fd_(fd) { setp(buf_.data(), buf_.data() + buf_.size()); }

	[[nodiscard]] int error() const { return error_; }

	// Everything buffered to the kernel; false (and error()) on failure.
	bool drain()
	{
		const char *p = pbase();
		while (p < pptr() && error_ == 0) {
			const ssize_t w = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
			if (w < 0) {
				if (errno != EINTR)
					error_ = errno;
				continue;
			}
			p += w;
		}
		setp(buf_.data(), buf_.data() + buf_.size());
		return error_ == 0;
	}

protected:
	int_type overflow(int_type ch) override
	{
		if (!drain())
			return traits_type::eof();
		if (!traits_type::eq_int_type(ch, traits_type::eof())) {
			*pptr() = traits_type::to_char_type(ch);
			pbump(1);
		}
		return traits_type::not_eof(ch);
	}
	int sync() override { return drain() ? 0 : -1; }

private:
	int fd_;
	int error_ = 0;
	std::array<char, 65536> buf_{};
};

} // namespace

void check_replaceable(const std::filesystem::path &target)
{
	if (target.empty() || !target.has_filename())
		throw write_error(target, "not a file name", EISDIR);
	struct stat st {};
	if (::lstat(target.c_str(), &st) < 0) {
		if (errno == ENOENT)
			return; // a new file
		const int e = errno;
		throw write_error(target, errno_text(e), e);
	}
	if (S_ISREG(st.st_mode))
		return;
	std::string what = file_type_name(st.st_mode);
	if (S_ISLNK(st.st_mode)) {
		struct stat to {};
		if (::stat(target.c_str(), &to) < 0 || S_ISREG(to.st_mode))
			return; // dangling, or to a regular file: rename replaces the link
		what = std::string("a symbolic link to ") + file_type_name(to.st_mode);
	}
	throw write_error(target, "it is " + what + ", not a regular file (refusing to replace it)",
			  S_ISDIR(st.st_mode) ? EISDIR : 0);
}

struct atomic_file::impl {
	std::filesystem::path target;
	std::filesystem::path temp;
	unique_fd fd;
	bool committed = false;
	std::unique_ptr<fd_buffer> buffer;
	std::unique_ptr<std::ostream> out;

	[[nodiscard]] file_error failed(const char *step, int e) const
	{
		return write_error(target, std::string(step) + ": " + errno_text(e), e);
	}
};

atomic_file::atomic_file(std::filesystem::path target, mode_t mode) : impl_(std::make_unique<impl>())
{
	auto &d = *impl_;
	d.target = std::move(target);
	check_replaceable(d.target);
	const auto dir = directory_of(d.target);
	const std::string stem = temp_stem(d.target);
	for (int attempt = 0; !d.fd; ++attempt) {
		d.temp = dir / (stem + random_suffix());
		// O_EXCL: a name that exists, a planted symlink included, is never opened.
		d.fd.reset(::open(d.temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
				  0600));
		if (!d.fd && (errno != EEXIST || attempt >= 100)) {
			const int e = errno;
			d.temp.clear();
			throw write_error(d.target, "cannot create a temp file in " + dir.string() + ": " +
							    errno_text(e),
					  e);
		}
	}
	// Exactly `mode`, whatever the umask: the store's readers (tiltctl as a user)
	// must be able to read what tiltd writes.
	if (::fchmod(d.fd.get(), mode) < 0) {
		const int e = errno;
		::unlink(d.temp.c_str());
		d.temp.clear();
		throw d.failed("fchmod", e);
	}
	d.buffer = std::make_unique<fd_buffer>(d.fd.get());
	d.out = std::make_unique<std::ostream>(d.buffer.get());
}

atomic_file::~atomic_file()
{
	if (!impl_->committed && !impl_->temp.empty())
		::unlink(impl_->temp.c_str());
}

void atomic_file::write(std::string_view data)
{
	auto &d = *impl_;
	if (d.committed)
		throw write_error(d.target, "write after commit", EINVAL);
	d.buffer->sputn(data.data(), static_cast<std::streamsize>(data.size()));
	if (d.buffer->error() != 0)
		throw d.failed("write", d.buffer->error());
}

std::ostream &atomic_file::stream() { return *impl_->out; }

void atomic_file::commit()
{
	auto &d = *impl_;
	if (d.committed)
		return;
	if (!d.buffer->drain() || d.buffer->error() != 0)
		throw d.failed("write", d.buffer->error());
	// Data on disk before the rename makes it visible: otherwise a power loss can
	// leave the new name pointing at an empty file.
	if (::fsync(d.fd.get()) < 0)
		throw d.failed("fsync", errno);
	if (d.fd.close() < 0)
		throw d.failed("close", errno);
	// Again: the target may have been replaced by something else meanwhile.
	check_replaceable(d.target);
	if (::rename(d.temp.c_str(), d.target.c_str()) < 0)
		throw d.failed("rename", errno);
	d.committed = true;

	// The rename itself is durable only once the directory is synced.
	const auto dir = directory_of(d.target);
	const unique_fd dfd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
	if (!dfd || ::fsync(dfd.get()) < 0) {
		const int e = errno;
		const std::string reason =
			"the file is in place but syncing " + dir.string() + " failed: " + errno_text(e);
		throw not_durable_error("cannot write " + d.target.string() + ": " + reason,
					d.target.string(), reason, e);
	}
}

const std::filesystem::path &atomic_file::target() const { return impl_->target; }
const std::filesystem::path &atomic_file::temp_path() const { return impl_->temp; }

void write_file_atomically(const std::filesystem::path &target, std::string_view text, mode_t mode)
{
	atomic_file f(target, mode);
	f.write(text);
	f.commit();
}

std::size_t remove_stale_temp_files(const std::filesystem::path &target) noexcept
{
	std::size_t removed = 0;
	try {
		if (!target.has_filename())
			return 0;
		const std::string stem = temp_stem(target);
		std::error_code ec;
		for (std::filesystem::directory_iterator it(directory_of(target), ec), end; !ec && it != end;
		     it.increment(ec)) {
			const auto &p = it->path();
			// Only regular files: a symlink or a directory by that name was not
			// made by atomic_file (it creates O_EXCL|O_NOFOLLOW), so it stays.
			std::error_code sec;
			if (!is_temp_name(p.filename().string(), stem) || !it->is_regular_file(sec) ||
			    it->is_symlink(sec))
				continue;
			if (::unlink(p.c_str()) == 0)
				++removed;
		}
	} catch (...) {
		// Allocation failure while listing: what is left stays for the next start.
	}
	return removed;
}

} // namespace tilt
