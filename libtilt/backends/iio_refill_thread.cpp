// SPDX-License-Identifier: MIT
#include "iio_refill_thread.hpp"

#include <cerrno>
#include <cstdint>

#include <sys/eventfd.h>
#include <unistd.h>

#include "iio_library.hpp"
#include "tilt/errno_text.hpp"
#include "tilt/error.hpp"

namespace tilt::iio_detail {

refill_thread::refill_thread(iio_buffer *buffer)
	: buffer_(buffer), efd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC))
{
	if (!efd_)
		throw backend_error("cannot create an eventfd for the IIO reader: " + errno_text(errno));
	th_ = std::thread([this] { run(); });
}

refill_thread::~refill_thread()
{
	{
		std::lock_guard<std::mutex> l(m_);
		stop_ = true;
	}
	cv_.notify_one();
	iio().iio_buffer_cancel(buffer_);
	if (th_.joinable())
		th_.join();
}

void refill_thread::run()
{
	for (;;) {
		const ssize_t ret = iio().iio_buffer_refill(buffer_);
		std::unique_lock<std::mutex> l(m_);
		if (stop_)
			return;
		result_ = ret;
		filled_ = true;
		signal();
		cv_.wait(l, [this] { return !filled_ || stop_; });
		if (stop_ || ret < 0)
			return;
	}
}

void refill_thread::signal()
{
	const std::uint64_t one = 1;
	if (::write(efd_.get(), &one, sizeof(one)) < 0) {
		// Only EAGAIN at a counter near 2^64: the fd is readable anyway.
	}
}

void refill_thread::rearm() { signal(); }

bool refill_thread::take(ssize_t &result)
{
	std::uint64_t v;
	if (::read(efd_.get(), &v, sizeof(v)) < 0) {
		// Nothing counted: the flags below still decide.
	}
	std::lock_guard<std::mutex> l(m_);
	if (holding_) {
		holding_ = false;
		filled_ = false;
		cv_.notify_one();
		return false;
	}
	if (!filled_)
		return false;
	holding_ = true;
	result = result_;
	return true;
}

} // namespace tilt::iio_detail
