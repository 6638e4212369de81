// SPDX-License-Identifier: MIT
// The data tiltd's D-Bus methods take, through the same calibration_service the
// bus handlers call (only the unpacking of the message is sd-bus's): Capture's
// position and sample count, Compute's method, Import's payload. Each either
// works or is refused with a bus_error whose name is one of org.tiltd.Tilt1's and
// whose message is clean; nothing else may escape. The service runs on the
// simulated part, as in the unit tests; its state directory is never written
// (Commit is not called).
//
// Byte 0 picks the method; for Capture bytes 1-4 are the sample count
// (little-endian) and the rest the position; otherwise the rest is the string.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "arguments.hpp"
#include "bus_errors.hpp"
#include "calibration_service.hpp"
#include "fuzz_check.hpp"
#include "log.hpp"
#include "sensor_link.hpp"

namespace {

class ignored_reply final : public tiltd::capture_reply {
public:
	void done(const std::string &, const tilt::capture_result &, double) override {}
	void failed(const char *, const std::string &) override {}
};

struct service_on_dummy {
	tiltd::sensor_link link;
	tiltd::calibration_service service{link, {}};

	service_on_dummy()
	{
		tiltd::log_set_max_priority(LOG_CRIT); // the refusals are expected
		tiltd::settings s;
		s.backend = tiltd::backend_kind::dummy;
		FUZZ_CHECK(link.open(s));
		tiltd::calibration_settings c;
		c.state_dir = (std::filesystem::temp_directory_path() /
			       ("tilt-fuzz-dbus-" + std::to_string(::getpid())))
				      .string();
		service.configure(c);
		service.load(); // no file there: uncalibrated
	}
};

service_on_dummy &env()
{
	static service_on_dummy e;
	return e;
}

bool named_error(const char *name)
{
	return name && std::strncmp(name, "org.tiltd.Error.", 16) == 0;
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***)
{
	(void)env();
	return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	if (size < 1)
		return 0;
	auto &svc = env().service;
	const std::uint8_t method = data[0] % 3;
	++data;
	--size;
	try {
		switch (method) {
		case 0: {
			if (size < 4)
				return 0;
			const std::uint32_t samples = std::uint32_t{data[0]} | std::uint32_t{data[1]} << 8 |
						      std::uint32_t{data[2]} << 16 | std::uint32_t{data[3]} << 24;
			const std::string position(reinterpret_cast<const char *>(data) + 4, size - 4);
			svc.capture(position, samples, std::make_unique<ignored_reply>());
			FUZZ_CHECK(samples >= tiltd::capture_samples_min && samples <= tiltd::capture_samples_max);
			svc.cancel_capture(); // the next input finds no capture running
			break;
		}
		case 1:
			(void)svc.compute(std::string(reinterpret_cast<const char *>(data), size));
			break;
		default:
			svc.import_calibration(std::string(reinterpret_cast<const char *>(data), size));
			break;
		}
	} catch (const tiltd::bus_error &e) {
		FUZZ_CHECK(named_error(e.name()));
		FUZZ_CHECK_MESSAGE(e.what());
	}
	return 0;
}
