// SPDX-License-Identifier: MIT
// Owns a plain file descriptor: closed when the owner goes.
#pragma once

#include <unistd.h>

namespace tilt {

class unique_fd {
public:
	unique_fd() noexcept = default;
	explicit unique_fd(int fd) noexcept : fd_(fd) {}
	unique_fd(unique_fd &&o) noexcept : fd_(o.release()) {}
	unique_fd &operator=(unique_fd &&o) noexcept
	{
		if (this != &o)
			reset(o.release());
		return *this;
	}
	unique_fd(const unique_fd &) = delete;
	unique_fd &operator=(const unique_fd &) = delete;
	~unique_fd() { reset(); }

	[[nodiscard]] int get() const noexcept { return fd_; }
	explicit operator bool() const noexcept { return fd_ >= 0; }

	[[nodiscard]] int release() noexcept
	{
		const int f = fd_;
		fd_ = -1;
		return f;
	}
	void reset(int fd = -1) noexcept
	{
		if (fd_ >= 0)
			::close(fd_);
		fd_ = fd;
	}
	// Close now and return close()'s result: a delayed write error (NFS, quota)
	// shows up here, which a writer must not ignore.
	int close() noexcept
	{
		const int r = fd_ >= 0 ? ::close(fd_) : 0;
		fd_ = -1;
		return r;
	}

private:
	int fd_ = -1;
};

} // namespace tilt
