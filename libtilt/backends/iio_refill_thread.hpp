// SPDX-License-Identifier: MIT
// For a context whose buffer cannot be polled (libiio 0.24's network backend, for
// iiod over ip:, has no non-blocking mode): a reader thread does the blocking
// refills and hands each filled buffer to the event loop through an eventfd. It
// refills again only once the loop has consumed the buffer, since a refill
// reuses its memory; iio_buffer_cancel() ends a refill that blocks at stop.
#pragma once

#include <condition_variable>
#include <mutex>
#include <thread>

#include <sys/types.h>

#include "tilt/unique_fd.hpp"

struct iio_buffer;

namespace tilt::iio_detail {

class refill_thread {
public:
	// Starts refilling `buffer` (in blocking mode) at once.
	explicit refill_thread(iio_buffer *buffer);
	// Stops the thread: cancels a refill in progress and joins.
	~refill_thread();
	refill_thread(const refill_thread &) = delete;
	refill_thread &operator=(const refill_thread &) = delete;

	// Readable when a refill result waits: poll this in the event loop.
	[[nodiscard]] int fd() const { return efd_.get(); }

	// The event loop's side, called twice per wakeup: the first call after a
	// take() hands the consumed buffer back (returns false), the next returns
	// the new refill's result (iio_buffer_refill's: bytes or -errno) once one
	// is ready. False when no result waits.
	bool take(ssize_t &result);
	// Makes fd() readable again: samples of the taken buffer are still unread
	// (max_samples was reached), and the loop must come back for them.
	void rearm();

private:
	void run();
	void signal();

	iio_buffer *buffer_;
	unique_fd efd_;
	std::mutex m_;
	std::condition_variable cv_;
	bool filled_ = false;  // a refill result waits for the event loop
	bool holding_ = false; // the event loop is reading the filled buffer
	bool stop_ = false;
	ssize_t result_ = 0;
	std::thread th_; // last: started once everything above exists
};

} // namespace tilt::iio_detail
