// SPDX-License-Identifier: MIT
#include "iio_library.hpp"

#include <cstring>
#include <string>

#include <dlfcn.h>

#include "tilt/error.hpp"

namespace tilt::iio_detail {

namespace {

// The dlopen handle, closed with the process (a function-local static).
class iio_library {
public:
	iio_library()
	{
		// The soname of libiio 0.x: the runtime package provides it, -dev not needed.
		handle_ = ::dlopen("libiio.so.0", RTLD_NOW | RTLD_LOCAL);
		if (!handle_) {
			const char *e = ::dlerror();
			error_ = e ? e : "dlopen failed";
			return;
		}
#define TILT_IIO_RESOLVE(name) resolve(api_.name, #name);
		TILT_IIO_FUNCTIONS(TILT_IIO_RESOLVE)
#undef TILT_IIO_RESOLVE
		if (!error_.empty()) {
			::dlclose(handle_);
			handle_ = nullptr;
		}
	}
	~iio_library()
	{
		if (handle_)
			::dlclose(handle_);
	}
	iio_library(const iio_library &) = delete;
	iio_library &operator=(const iio_library &) = delete;

	[[nodiscard]] const iio_api *api() const { return handle_ ? &api_ : nullptr; }
	[[nodiscard]] const std::string &error() const { return error_; }

private:
	template <class F>
	void resolve(F &fn, const char *name)
	{
		// POSIX guarantees a data pointer from dlsym converts to a function pointer.
		void *sym = ::dlsym(handle_, name);
		if (!sym) {
			if (error_.empty())
				error_ = std::string("libiio.so.0 has no ") + name;
			return;
		}
		std::memcpy(&fn, &sym, sizeof(fn));
	}

	void *handle_ = nullptr;
	iio_api api_;
	std::string error_;
};

} // namespace

const iio_api &iio()
{
	static const iio_library lib;
	if (!lib.api())
		throw backend_error("cannot load libiio: " + lib.error() +
				    " (install the libiio0 package for the iio backend)");
	return *lib.api();
}

} // namespace tilt::iio_detail
