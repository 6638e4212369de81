// SPDX-License-Identifier: MIT
// org.tiltd.Tilt1.Calibration without a bus: the service on a sensor link to the
// simulated part, its replies, errors, the store file and the hooks.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <unistd.h>

#include "bus_errors.hpp"
#include "calibration_service.hpp"
#include "log.hpp"
#include "manager.hpp"
#include "tilt/dummy_backend.hpp"

using namespace tiltd;
using namespace std::chrono;
namespace fs = std::filesystem;

namespace {

struct answer {
	std::optional<std::string> position; // done
	tilt::capture_result result;
	std::string error_name;              // failed
	std::string message;
};

class recording_reply final : public capture_reply {
public:
	explicit recording_reply(answer &a) : a_(a) {}
	void done(const std::string &position, const tilt::capture_result &r, double) override
	{
		a_.position = position;
		a_.result = r;
	}
	void failed(const char *error_name, const std::string &message) override
	{
		a_.error_name = error_name;
		a_.message = message;
	}

private:
	answer &a_;
};

class service_test : public ::testing::Test {
protected:
	void SetUp() override
	{
		dir_ = fs::temp_directory_path() /
		       ("tiltd-cal-" + std::to_string(::getpid()) + "-" +
			::testing::UnitTest::GetInstance()->current_test_info()->name());
		fs::remove_all(dir_);
		log_set_max_priority(LOG_WARNING); // quiet
	}
	void TearDown() override
	{
		log_set_max_priority(LOG_INFO);
		fs::remove_all(dir_);
	}

	void start(const std::string &scenario, double capture_timeout = 10.0)
	{
		settings s;
		s.backend = backend_kind::dummy;
		s.dummy_scenario = scenario;
		ASSERT_TRUE(link_.open(s));
		calibration_settings c;
		c.state_dir = dir_.string();
		c.capture_timeout = capture_timeout;
		service_.configure(c);
		service_.load();
	}

	// Feeds the service as the manager does: samples, then after_batch().
	void run_samples(std::size_t n)
	{
		for (std::size_t done = 0; done < n;) {
			const auto r = link_.read([&](const tilt::sample &s) { service_.push(s, s.time); }, 100);
			service_.after_batch();
			done += r.samples;
			if (r.stopped)
				break;
		}
	}

	static std::unique_ptr<tilt::backend> unpaced(const settings &s)
	{
		auto cfg = parse_dummy_scenario(s.dummy_scenario, s.dummy_seed, s.sample_rate);
		cfg.paced = false;
		return std::make_unique<tilt::dummy_backend>(cfg);
	}

	fs::path dir_;
	sensor_link link_{unpaced};
	std::size_t applied_ = 0;
	std::size_t progress_ = 0;
	calibration_service service_{link_, {[this](const tilt::calibration &) { ++applied_; },
					      [this](const std::string &, std::size_t, std::size_t) { ++progress_; }}};
};

} // namespace

TEST_F(service_test, CaptureRepliesWithItsMean)
{
	start("pitch=0,roll=0");
	answer a;
	service_.capture("level", 200, std::make_unique<recording_reply>(a));
	EXPECT_TRUE(service_.capturing());
	run_samples(2000);
	ASSERT_TRUE(a.position.has_value()) << a.error_name << ": " << a.message;
	EXPECT_EQ(*a.position, "level");
	EXPECT_EQ(a.result.samples, 200u);
	EXPECT_FALSE(service_.capturing());
	ASSERT_EQ(service_.captures().size(), 1u);
	EXPECT_GT(progress_, 0u);
}

// Issue: the NotStationary reply was built from the session's failure text
// after the session was destroyed; the caller never got it.
TEST_F(service_test, CaptureOfAMovingPartFailsNotStationaryWithTheReason)
{
	start("pitch=5,vibration=0.3@30", 2.0);
	answer a;
	service_.capture("level", 100, std::make_unique<recording_reply>(a));
	run_samples(10000); // 10 s of sample time, the timeout is 2 s
	EXPECT_FALSE(a.position.has_value());
	EXPECT_EQ(a.error_name, error::not_stationary);
	EXPECT_EQ(a.message, "capture at level failed: the part kept moving for 2 s; hold it still in position");
	EXPECT_FALSE(service_.capturing());
	EXPECT_TRUE(service_.captures().empty());
}

TEST_F(service_test, ArgumentsAndStateAreChecked)
{
	auto error_of = [](auto &&f) -> std::string {
		try {
			f();
		} catch (const bus_error &e) {
			return e.name();
		}
		return "no error";
	};
	EXPECT_EQ(error_of([&] { service_.capture("level", 100, nullptr); }), error::no_sensor);
	start("pitch=0");
	EXPECT_EQ(error_of([&] { service_.capture("sideways", 100, nullptr); }), error::invalid_argument);
	EXPECT_EQ(error_of([&] { service_.capture("level", 0, nullptr); }), error::invalid_argument);
	EXPECT_EQ(error_of([&] { (void)service_.compute("zero"); }), error::not_enough_captures);
	EXPECT_EQ(error_of([&] { service_.commit(); }), error::nothing_pending);
	EXPECT_EQ(error_of([&] { service_.import_calibration("not json"); }), error::invalid_calibration);
	answer a;
	service_.capture("level", 100, std::make_unique<recording_reply>(a));
	EXPECT_EQ(error_of([&] { service_.capture("+x", 100, nullptr); }), error::busy);
	service_.cancel_capture();
	EXPECT_EQ(a.error_name, error::cancelled);
}

TEST_F(service_test, SensorLossFailsTheCapture)
{
	start("pitch=0");
	answer a;
	service_.capture("level", 100, std::make_unique<recording_reply>(a));
	service_.sensor_lost();
	EXPECT_EQ(a.error_name, error::no_sensor);
	EXPECT_FALSE(service_.capturing());
}

TEST_F(service_test, ComputeCommitStoresAndAppliesResetDeletes)
{
	start("pitch=0,roll=0");
	EXPECT_EQ(service_.calibration_state(), "uncalibrated");
	answer a;
	service_.capture("level", 500, std::make_unique<recording_reply>(a));
	run_samples(5000);
	ASSERT_TRUE(a.position.has_value());
	(void)service_.compute("zero");
	EXPECT_TRUE(service_.pending());
	const std::size_t before = applied_;
	service_.commit();
	EXPECT_FALSE(service_.pending());
	EXPECT_EQ(applied_, before + 1) << "the pipeline is told";
	EXPECT_EQ(service_.calibration_state(), "zero");
	EXPECT_TRUE(fs::is_regular_file(service_.calibration_path()));

	// A fresh service on the same part finds it.
	calibration_service again(link_, {});
	calibration_settings c;
	c.state_dir = dir_.string();
	again.configure(c);
	again.load();
	EXPECT_EQ(again.calibration_state(), "zero");

	service_.reset(true);
	EXPECT_EQ(service_.calibration_state(), "uncalibrated");
	EXPECT_TRUE(service_.captures().empty());
	EXPECT_FALSE(fs::exists(service_.calibration_path()));
}

// A factory reset that cannot delete the file (here: a directory in its place,
// which no remove() takes; a read-only state directory in
// tests/reliability/full_disk_test.sh) fails with nothing changed: the captures
// and the pending calibration it would have dropped are kept.
TEST_F(service_test, AFactoryResetThatCannotDeleteTheFileDropsNothing)
{
	start("pitch=0,roll=0");
	answer a;
	service_.capture("level", 300, std::make_unique<recording_reply>(a));
	run_samples(3000);
	ASSERT_TRUE(a.position.has_value()) << a.error_name << ": " << a.message;
	(void)service_.compute("zero");
	ASSERT_TRUE(service_.pending());
	fs::create_directories(service_.calibration_path() / "in-the-way");

	std::string name;
	try {
		service_.reset(true);
	} catch (const bus_error &e) {
		name = e.name();
	}
	EXPECT_EQ(name, error::store_failed);
	EXPECT_TRUE(service_.pending()) << "the pending calibration is kept";
	EXPECT_EQ(service_.captures().size(), 1u) << "the capture is kept";

	fs::remove_all(service_.calibration_path());
	service_.reset(true);
	EXPECT_FALSE(service_.pending());
	EXPECT_TRUE(service_.captures().empty());
}

// Issue: the journal fields of this line viewed freed temporaries.
TEST_F(service_test, ARefusedFileIsLoggedWithItsPathAndMovedAsideOnCommit)
{
	fs::create_directories(dir_);
	std::ofstream(dir_ / "calibration.json") << "{ not a calibration";
	log_set_target(log_target::stderr_);
	log_set_max_priority(LOG_INFO);
	testing::internal::CaptureStderr();
	start("pitch=0");
	const std::string log = testing::internal::GetCapturedStderr();
	EXPECT_NE(log.find("Refusing the stored calibration"), std::string::npos) << log;
	EXPECT_NE(log.find("TILT_CALIBRATION=" + (dir_ / "calibration.json").string() + "\n"), std::string::npos)
		<< log;
	// CalibrationState says it is refused, and why; nothing is applied.
	const std::string state = service_.calibration_state();
	EXPECT_EQ(state.rfind("refused: " + (dir_ / "calibration.json").string() + ": ", 0), 0u) << state;
	EXPECT_NE(state.find("JSON at line 1"), std::string::npos) << state;
	EXPECT_FALSE(service_.active().calibrated());

	answer a;
	service_.capture("level", 200, std::make_unique<recording_reply>(a));
	run_samples(3000);
	ASSERT_TRUE(a.position.has_value());
	(void)service_.compute("zero");
	service_.commit();
	EXPECT_TRUE(fs::is_regular_file(dir_ / "calibration.json.refused"));
	EXPECT_EQ(service_.calibration_state(), "zero");
}

TEST_F(service_test, AWaitingCaptureIsCancelledWhenTheServiceGoes)
{
	start("pitch=0");
	answer a;
	{
		calibration_service other(link_, {});
		other.capture("level", 100, std::make_unique<recording_reply>(a));
	}
	EXPECT_EQ(a.error_name, error::cancelled);
	EXPECT_EQ(a.message, "tiltd is stopping");
}

// --- a store that cannot be written (full disk), and interrupted writes -----------

namespace {

std::string slurp(const fs::path &p)
{
	std::ifstream in(p, std::ios::binary);
	return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every file this process writes while it lives is cut at `bytes` (EFBIG), as a
// full disk cuts a write: the store's temp file fails, what is on disk stays.
class file_size_limit {
public:
	explicit file_size_limit(rlim_t bytes) : previous_(std::signal(SIGXFSZ, SIG_IGN))
	{
		::getrlimit(RLIMIT_FSIZE, &saved_);
		rlimit small = saved_;
		small.rlim_cur = bytes;
		::setrlimit(RLIMIT_FSIZE, &small);
	}
	~file_size_limit()
	{
		::setrlimit(RLIMIT_FSIZE, &saved_);
		std::signal(SIGXFSZ, previous_);
	}
	file_size_limit(const file_size_limit &) = delete;
	file_size_limit &operator=(const file_size_limit &) = delete;

private:
	rlimit saved_{};
	void (*previous_)(int);
};

std::vector<std::string> names_in(const fs::path &dir)
{
	std::vector<std::string> out;
	for (const auto &e : fs::directory_iterator(dir))
		out.push_back(e.path().filename().string());
	std::sort(out.begin(), out.end());
	return out;
}

} // namespace

TEST_F(service_test, ACommitThatCannotBeStoredIsStoreFailedAndChangesNothing)
{
	start("pitch=0,roll=0");
	answer a;
	service_.capture("level", 300, std::make_unique<recording_reply>(a));
	run_samples(4000);
	ASSERT_TRUE(a.position.has_value());
	(void)service_.compute("zero");
	service_.commit();
	const std::string old_file = slurp(service_.calibration_path());
	const std::string old_active = service_.export_calibration();

	service_.reset(false);
	answer b;
	service_.capture("level", 300, std::make_unique<recording_reply>(b));
	run_samples(4000);
	ASSERT_TRUE(b.position.has_value());
	(void)service_.compute("zero");
	const std::size_t applied = applied_;
	std::string name, message;
	{
		const file_size_limit full(100); // the file is about 1 kB
		try {
			service_.commit();
		} catch (const bus_error &e) {
			name = e.name();
			message = e.what();
		}
	}
	EXPECT_EQ(name, error::store_failed);
	EXPECT_NE(message.find("File too large"), std::string::npos) << message;
	EXPECT_EQ(slurp(service_.calibration_path()), old_file) << "the file on disk is the old one";
	EXPECT_EQ(service_.export_calibration(), old_active) << "the old calibration stays applied";
	EXPECT_EQ(applied_, applied) << "the pipeline is not told of a calibration that was not stored";
	EXPECT_EQ(service_.calibration_state(), "zero");
	EXPECT_TRUE(service_.pending()) << "the new one is still pending: Commit can be retried";
	EXPECT_EQ(names_in(dir_), std::vector<std::string>{"calibration.json"}) << "no temp file left";

	service_.commit(); // room again
	EXPECT_NE(slurp(service_.calibration_path()), old_file);
	EXPECT_EQ(slurp(service_.calibration_path()), service_.export_calibration());
}

// Before: the refused file was renamed aside before the store was written, so a
// failing store left no calibration.json and CalibrationState "uncalibrated".
TEST_F(service_test, ACommitThatCannotBeStoredLeavesARefusedFileWhereItWas)
{
	fs::create_directories(dir_);
	std::ofstream(dir_ / "calibration.json") << "{ not a calibration";
	start("pitch=0,roll=0");
	const std::string refused = service_.calibration_state();
	ASSERT_EQ(refused.rfind("refused: ", 0), 0u) << refused;
	answer a;
	service_.capture("level", 300, std::make_unique<recording_reply>(a));
	run_samples(4000);
	ASSERT_TRUE(a.position.has_value());
	(void)service_.compute("zero");
	std::string name;
	{
		const file_size_limit full(10);
		try {
			service_.commit();
		} catch (const bus_error &e) {
			name = e.name();
		}
	}
	EXPECT_EQ(name, error::store_failed);
	EXPECT_EQ(slurp(dir_ / "calibration.json"), "{ not a calibration");
	EXPECT_EQ(names_in(dir_), std::vector<std::string>{"calibration.json"}) << "nothing moved aside";
	EXPECT_EQ(service_.calibration_state(), refused);

	service_.commit();
	EXPECT_EQ(slurp(dir_ / "calibration.json.refused"), "{ not a calibration");
	EXPECT_EQ(service_.calibration_state(), "zero");
}

// A Commit killed inside its write leaves a temp file (tests/reliability kills
// tiltd there): the next start removes it, and the tracker's too.
TEST_F(service_test, LoadRemovesTempFilesLeftByAnInterruptedWrite)
{
	fs::create_directories(dir_);
	std::ofstream(dir_ / ".calibration.json.tmp-Ab12Cd") << "{ half a calib";
	std::ofstream(dir_ / ".offset_tracker.json.tmp-xY34zW") << "";
	std::ofstream(dir_ / "notes.txt") << "the operator's";
	start("pitch=0,roll=0");
	EXPECT_EQ(names_in(dir_), std::vector<std::string>{"notes.txt"});
	EXPECT_EQ(service_.calibration_state(), "uncalibrated");
}

// --- the part's identity (tilt/part_identity.hpp) against the stored file ---------

namespace {

// The simulated part with its serial (and model) withheld: another vendor's IIO
// accelerometer that does not tell who it is.
class unidentified_backend final : public tilt::backend {
public:
	explicit unidentified_backend(const tilt::dummy_config &cfg, bool keep_model)
		: inner_(cfg), info_(inner_.info())
	{
		info_.serial.clear();
		if (!keep_model)
			info_.model.clear();
	}
	[[nodiscard]] const tilt::sensor_info &info() const override { return info_; }
	[[nodiscard]] int poll_fd() const override { return inner_.poll_fd(); }
	tilt::read_status read(const tilt::sample_sink &sink, std::size_t max) override
	{
		return inner_.read(sink, max);
	}

private:
	tilt::dummy_backend inner_;
	tilt::sensor_info info_;
};

class identity_test : public service_test {
protected:
	// A zero calibration of the part now on the link, committed to the store.
	void commit_zero(calibration_service &svc, sensor_link &link)
	{
		answer a;
		svc.capture("level", 200, std::make_unique<recording_reply>(a));
		for (std::size_t done = 0; done < 3000 && !a.position;) {
			const auto r = link.read([&](const tilt::sample &s) { svc.push(s, s.time); }, 100);
			svc.after_batch();
			done += r.samples;
		}
		ASSERT_TRUE(a.position.has_value()) << a.error_name << ": " << a.message;
		(void)svc.compute("zero");
		svc.commit();
	}

	// A service on a fresh link to the simulated part of `seed`, optionally with
	// its identity withheld, loading the store; its log in `log`.
	struct other_part {
		sensor_link link;
		calibration_service service;
		std::string log;
		other_part(const fs::path &dir, unsigned long seed, int withheld)
			: link([withheld](const settings &s) -> std::unique_ptr<tilt::backend> {
				  auto cfg = parse_dummy_scenario(s.dummy_scenario, s.dummy_seed, s.sample_rate);
				  cfg.paced = false;
				  if (withheld == 0)
					  return std::make_unique<tilt::dummy_backend>(cfg);
				  return std::make_unique<unidentified_backend>(cfg, withheld == 1);
			  }),
			  service(link, {})
		{
			settings s;
			s.backend = backend_kind::dummy;
			s.dummy_scenario = "pitch=0,roll=0";
			s.dummy_seed = seed;
			if (!link.open(s))
				throw std::runtime_error("the simulated part does not open");
			calibration_settings c;
			c.state_dir = dir.string();
			service.configure(c);
			log_set_target(log_target::stderr_);
			log_set_max_priority(LOG_INFO);
			testing::internal::CaptureStderr();
			service.load();
			log = testing::internal::GetCapturedStderr();
			log_set_max_priority(LOG_WARNING);
		}
	};
	static constexpr int identified = 0, serial_withheld = 1, all_withheld = 2;

	std::string file_text() const
	{
		std::ifstream in(dir_ / "calibration.json");
		return {std::istreambuf_iterator<char>(in), {}};
	}
};

std::string bus_error_of(const std::function<void()> &f)
{
	try {
		f();
	} catch (const bus_error &e) {
		return std::string(e.name()) + ": " + e.what();
	}
	return "no error";
}

} // namespace

TEST_F(identity_test, TheSamePartAppliesItsCalibration)
{
	start("pitch=0,roll=0"); // seed 1: serial sim-0000000000000001
	commit_zero(service_, link_);
	other_part same(dir_, 1, identified);
	EXPECT_EQ(same.service.calibration_state(), "zero");
	EXPECT_TRUE(same.service.verified());
	EXPECT_EQ(same.log.find("cannot verify"), std::string::npos) << same.log;
}

TEST_F(identity_test, AnotherSerialIsRefusedNamingBothAndTheFileIsKept)
{
	start("pitch=0,roll=0");
	commit_zero(service_, link_);
	const std::string stored = file_text();

	other_part swapped(dir_, 2, identified); // serial sim-0000000000000002
	const std::string why = "calibration is for serial 'sim-0000000000000001', this part is "
				"'sim-0000000000000002'";
	EXPECT_EQ(swapped.service.calibration_state(), "refused: " + why);
	EXPECT_FALSE(swapped.service.active().calibrated()) << "Accuracy must be an uncalibrated part's";
	EXPECT_NE(swapped.log.find("Refusing the stored calibration " + (dir_ / "calibration.json").string() +
				   ": " + why + "; running uncalibrated, the file is kept"),
		  std::string::npos)
		<< swapped.log;
	EXPECT_NE(swapped.log.find("TILT_SENSOR_SERIAL=sim-0000000000000002 "), std::string::npos) << swapped.log;
	EXPECT_NE(swapped.log.find("TILT_CALIBRATION_SERIAL=sim-0000000000000001"), std::string::npos)
		<< swapped.log;
	EXPECT_EQ(file_text(), stored) << "nothing is deleted or rewritten";

	// Importing it is refused the same way; the refusal and the file stay.
	const std::string imported = bus_error_of([&] { swapped.service.import_calibration(stored); });
	EXPECT_EQ(imported, std::string(error::invalid_calibration) + ": imported calibration: wrong part: " + why);
	EXPECT_FALSE(swapped.service.pending());
	EXPECT_EQ(swapped.service.calibration_state(), "refused: " + why);

	// The original part comes back: its calibration applies again.
	other_part back(dir_, 1, identified);
	EXPECT_EQ(back.service.calibration_state(), "zero");
	EXPECT_EQ(file_text(), stored);
}

TEST_F(identity_test, ACommitOnTheOtherPartMovesTheRefusedFileAsideWithoutReplacingOne)
{
	start("pitch=0,roll=0");
	commit_zero(service_, link_);
	const std::string first = file_text();
	fs::create_directories(dir_);
	std::ofstream(dir_ / "calibration.json.refused") << "an earlier refused file";

	other_part swapped(dir_, 2, identified);
	commit_zero(swapped.service, swapped.link);
	EXPECT_EQ(swapped.service.calibration_state(), "zero");
	EXPECT_TRUE(swapped.service.verified());
	std::ifstream earlier(dir_ / "calibration.json.refused"), moved(dir_ / "calibration.json.refused.1");
	EXPECT_EQ(std::string(std::istreambuf_iterator<char>(earlier), {}), "an earlier refused file");
	EXPECT_EQ(std::string(std::istreambuf_iterator<char>(moved), {}), first);
}

TEST_F(identity_test, AnIdentifiedCalibrationOnAnUnidentifiedPartIsRefused)
{
	start("pitch=0,roll=0");
	commit_zero(service_, link_);
	for (const int withheld : {serial_withheld, all_withheld}) {
		other_part anonymous(dir_, 1, withheld); // the same part, but it cannot say so
		EXPECT_EQ(anonymous.service.calibration_state(),
			  "refused: calibration is for serial 'sim-0000000000000001', this part has no "
			  "serial to check it against");
		EXPECT_FALSE(anonymous.service.active().calibrated());
		EXPECT_TRUE(fs::is_regular_file(dir_ / "calibration.json"));
	}
}

TEST_F(identity_test, AnUnidentifiedCalibrationOnAnIdentifiedPartIsRefused)
{
	fs::create_directories(dir_);
	{
		other_part anonymous(dir_, 1, serial_withheld);
		commit_zero(anonymous.service, anonymous.link);
		EXPECT_EQ(anonymous.service.active().serial, "");
	}
	other_part identified_part(dir_, 1, identified);
	EXPECT_EQ(identified_part.service.calibration_state(),
		  "refused: calibration was made on an unidentified part (no serial), this part is "
		  "'sim-0000000000000001': calibrate this part");
	EXPECT_FALSE(identified_part.service.active().calibrated());
}

TEST_F(identity_test, AnUnidentifiedCalibrationOnAnUnidentifiedPartIsUsedWithAWarning)
{
	fs::create_directories(dir_);
	for (const int withheld : {serial_withheld, all_withheld}) {
		{
			other_part maker(dir_, 1, withheld);
			commit_zero(maker.service, maker.link);
			EXPECT_FALSE(maker.service.verified()) << "nothing proves it is this part's";
		}
		other_part user(dir_, 1, withheld);
		EXPECT_EQ(user.service.calibration_state(), "zero");
		EXPECT_TRUE(user.service.active().calibrated());
		EXPECT_FALSE(user.service.verified());
		EXPECT_NE(user.log.find("cannot verify the part"), std::string::npos) << user.log;
		EXPECT_EQ(user.log.find("Refusing"), std::string::npos) << user.log;
		fs::remove(dir_ / "calibration.json");
	}
}
