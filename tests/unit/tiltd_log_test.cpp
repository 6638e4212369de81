// SPDX-License-Identifier: MIT
// tiltd's structured log lines on stderr: the message, then NAME=value fields.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "log.hpp"

using namespace tiltd;

namespace {

std::string logged(int priority, const std::string &message, const log_field *f, std::size_t n)
{
	log_set_target(log_target::stderr_);
	testing::internal::CaptureStderr();
	log_message(priority, message, f, n);
	return testing::internal::GetCapturedStderr();
}

} // namespace

TEST(TiltdLog, MessageAndPriorityPrefix)
{
	EXPECT_EQ(logged(LOG_WARNING, "Sensor lost", nullptr, 0), "tiltd: warning: Sensor lost\n");
	EXPECT_EQ(logged(LOG_INFO, "Stopping", nullptr, 0), "tiltd: Stopping\n");
}

// Fields are built from temporaries, as the daemon does with path.string(): the
// text must still be there when the line is written. The path is longer than
// any short-string buffer, so a field that only viewed it would print freed heap.
TEST(TiltdLog, FieldsBuiltFromTemporariesKeepTheirText)
{
	const std::filesystem::path path =
		std::filesystem::path("/var/lib/tiltd/a-state-directory-with-a-long-name") / "calibration.json";
	const log_field f[] = {{"TILT_SENSOR", std::string("adxc1501 ") + "0000000000000001"},
			       {"TILT_CALIBRATION", path.string()}};
	// Allocations between building the fields and writing the line reuse any
	// memory the temporaries freed.
	std::vector<std::string> reuse;
	for (int i = 0; i < 8; ++i)
		reuse.emplace_back(path.string().size(), 'x');
	EXPECT_EQ(logged(LOG_ERR, "Refusing the stored calibration", f, 2),
		  "tiltd: error: Refusing the stored calibration TILT_SENSOR=adxc1501 0000000000000001 "
		  "TILT_CALIBRATION=/var/lib/tiltd/a-state-directory-with-a-long-name/calibration.json\n");
}

TEST(TiltdLog, DebugIsDroppedUnlessAsked)
{
	EXPECT_EQ(logged(LOG_DEBUG, "quiet", nullptr, 0), "");
	log_set_max_priority(LOG_DEBUG);
	EXPECT_EQ(logged(LOG_DEBUG, "loud", nullptr, 0), "tiltd: loud\n");
	log_set_max_priority(LOG_INFO);
}
