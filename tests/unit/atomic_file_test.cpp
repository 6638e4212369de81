// SPDX-License-Identifier: MIT
// tilt::atomic_file: the new file appears whole or not at all, the old one stays
// until then, nothing planted beside it is followed, and a target that is not a
// regular file (FIFO, device, directory) is refused, never replaced.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tilt/atomic_file.hpp"
#include "temp_dir.hpp"
#include "tilt/error.hpp"

using namespace tilt;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path &p)
{
	std::ifstream in(p, std::ios::binary);
	std::stringstream ss;
	ss << in.rdbuf();
	return ss.str();
}

void spit(const fs::path &p, const std::string &text)
{
	std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

std::string refusal(const fs::path &target)
{
	try {
		write_file_atomically(target, "new\n");
	} catch (const file_error &e) {
		return e.what();
	}
	return "accepted";
}

using strings = std::vector<std::string>;

} // namespace

TEST(AtomicFile, WritesANewFileWithExactModeAndNoTempLeft)
{
	temp_dir d;
	const auto umask_was = ::umask(077); // the mode is exact, whatever the umask
	write_file_atomically(d / "out.json", "{}\n");
	::umask(umask_was);
	EXPECT_EQ(slurp(d / "out.json"), "{}\n");
	struct stat st {};
	ASSERT_EQ(::stat((d / "out.json").c_str(), &st), 0);
	EXPECT_EQ(st.st_mode & 07777, 0644u);
	EXPECT_EQ(d.entries(), strings{"out.json"});

	write_file_atomically(d / "secret", "x", 0600);
	ASSERT_EQ(::stat((d / "secret").c_str(), &st), 0);
	EXPECT_EQ(st.st_mode & 07777, 0600u);
}

TEST(AtomicFile, OldFileStaysUntilCommit)
{
	temp_dir d;
	const fs::path p = d / "cal.json";
	spit(p, "old\n");
	atomic_file f(p);
	f.write("new contents\n");
	// Before the commit the target is the old file, and the temp file sits beside
	// it under a hidden, unique name.
	EXPECT_EQ(slurp(p), "old\n");
	EXPECT_EQ(f.temp_path().parent_path(), d.path());
	EXPECT_THAT(f.temp_path().filename().string(), ::testing::StartsWith(".cal.json.tmp-"));
	EXPECT_EQ(slurp(f.temp_path()), ""); // still buffered: nothing half-written shows
	f.commit();
	EXPECT_EQ(slurp(p), "new contents\n");
	EXPECT_EQ(d.entries(), strings{"cal.json"});
}

TEST(AtomicFile, TempNamesAreUniquePerWriter)
{
	temp_dir d;
	atomic_file a(d / "x");
	atomic_file b(d / "x");
	EXPECT_NE(a.temp_path(), b.temp_path());
	a.write("a");
	b.write("b");
	a.commit();
	b.commit();
	EXPECT_EQ(slurp(d / "x"), "b");
	EXPECT_EQ(d.entries(), strings{"x"});
}

TEST(AtomicFile, WithoutCommitNothingChangesAndTheTempFileGoes)
{
	temp_dir d;
	spit(d / "keep", "old");
	{
		atomic_file f(d / "keep");
		f.stream() << std::string(300000, 'y'); // several buffer flushes reach the disk
		EXPECT_EQ(d.entries().size(), 2u);
	}
	EXPECT_EQ(slurp(d / "keep"), "old");
	EXPECT_EQ(d.entries(), strings{"keep"});
}

TEST(AtomicFile, StreamAndWriteKeepTheirOrder)
{
	temp_dir d;
	atomic_file f(d / "rows.csv");
	std::string expect;
	for (int k = 0; k < 20000; ++k) {
		const std::string row = std::to_string(k) + ",row\n";
		if (k % 2)
			f.write(row);
		else
			f.stream() << row;
		expect += row;
	}
	f.commit();
	EXPECT_EQ(slurp(d / "rows.csv"), expect);
}

// Regression: tiltctl export wrote through PATH.tmp, so a symlink planted there sent
// the export into whatever it named.
TEST(AtomicFile, SymlinkPlantedAtTheOldTempNameIsNotFollowed)
{
	temp_dir d;
	spit(d / "victim", "precious\n");
	fs::create_symlink(d / "victim", d / "cal.json.tmp");
	write_file_atomically(d / "cal.json", "exported\n");
	EXPECT_EQ(slurp(d / "victim"), "precious\n");
	EXPECT_TRUE(fs::is_symlink(d / "cal.json.tmp"));
	EXPECT_EQ(slurp(d / "cal.json"), "exported\n");
	EXPECT_EQ(d.entries(), (strings{"cal.json", "cal.json.tmp", "victim"}));
}

// Regression: "-o /dev/null" as root replaced /dev/null. Never the real one here: a
// FIFO, and symlinks to devices, in a temp dir.
TEST(AtomicFile, FifoTargetIsRefusedAndKept)
{
	temp_dir d;
	ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0600), 0);
	const std::string msg = refusal(d / "fifo");
	EXPECT_THAT(msg, HasSubstr((d / "fifo").string()));
	EXPECT_THAT(msg, HasSubstr("it is a FIFO, not a regular file"));
	EXPECT_TRUE(fs::is_fifo(fs::symlink_status(d / "fifo")));
	EXPECT_EQ(d.entries(), strings{"fifo"});
}

TEST(AtomicFile, SymlinkToADeviceIsRefusedAndKept)
{
	temp_dir d;
	fs::create_symlink("/dev/null", d / "null");
	const std::string msg = refusal(d / "null");
	EXPECT_THAT(msg, HasSubstr((d / "null").string()));
	EXPECT_THAT(msg, HasSubstr("a symbolic link to a character device"));
	EXPECT_TRUE(fs::is_symlink(d / "null"));
	EXPECT_EQ(fs::read_symlink(d / "null"), "/dev/null");
	EXPECT_THROW(check_replaceable(d / "null"), file_error);
	EXPECT_EQ(d.entries(), strings{"null"});
}

TEST(AtomicFile, DirectoryTargetIsRefused)
{
	temp_dir d;
	fs::create_directory(d / "sub");
	EXPECT_THAT(refusal(d / "sub"), HasSubstr("it is a directory"));
	EXPECT_THAT(refusal(d.path() / "sub" / ""), HasSubstr("not a file name"));
	EXPECT_TRUE(fs::is_directory(d / "sub"));
	EXPECT_TRUE(fs::is_empty(d / "sub"));
}

TEST(AtomicFile, SymlinkToARegularFileIsReplacedNotWrittenThrough)
{
	temp_dir d;
	spit(d / "real", "old");
	fs::create_symlink(d / "real", d / "link");
	fs::create_symlink(d / "nowhere", d / "dangling");
	write_file_atomically(d / "link", "new");
	write_file_atomically(d / "dangling", "new");
	EXPECT_EQ(slurp(d / "real"), "old");
	EXPECT_FALSE(fs::is_symlink(d / "link"));
	EXPECT_EQ(slurp(d / "link"), "new");
	EXPECT_FALSE(fs::is_symlink(d / "dangling"));
	EXPECT_FALSE(fs::exists(d / "nowhere"));
}

TEST(AtomicFile, MissingDirectoryIsNamed)
{
	temp_dir d;
	try {
		write_file_atomically(d.path() / "no" / "x.json", "x");
		FAIL() << "wrote into a missing directory";
	} catch (const file_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("cannot write " + (d.path() / "no" / "x.json").string()));
		EXPECT_THAT(e.what(), HasSubstr("cannot create a temp file in"));
		EXPECT_EQ(e.code(), ENOENT);
	}
	EXPECT_TRUE(d.entries().empty());
}

// A write that fails half way (a real EFBIG from the kernel's file size limit):
// the old file stays, the temp file goes, and the error names the step.
TEST(AtomicFile, FailedWriteKeepsTheOldFile)
{
	temp_dir d;
	spit(d / "data", "old");
	const auto previous = std::signal(SIGXFSZ, SIG_IGN);
	rlimit saved{};
	ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
	rlimit small = saved;
	small.rlim_cur = 100000;
	ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
	std::string msg = "no error";
	try {
		atomic_file f(d / "data");
		for (int k = 0; k < 100; ++k)
			f.write(std::string(4096, 'z'));
		f.commit();
	} catch (const file_error &e) {
		msg = e.what();
	}
	::setrlimit(RLIMIT_FSIZE, &saved);
	std::signal(SIGXFSZ, previous);
	EXPECT_THAT(msg, HasSubstr("write: File too large"));
	EXPECT_EQ(slurp(d / "data"), "old");
	EXPECT_EQ(d.entries(), strings{"data"});
}

TEST(AtomicFile, TargetTurnedIntoAFifoBeforeCommitIsRefused)
{
	temp_dir d;
	atomic_file f(d / "out");
	f.write("x");
	ASSERT_EQ(::mkfifo((d / "out").c_str(), 0600), 0);
	EXPECT_THROW(f.commit(), file_error);
	EXPECT_TRUE(fs::is_fifo(fs::symlink_status(d / "out")));
}

// What a writer killed inside its write leaves (tests/reliability/power_loss_test.sh
// kills tiltd there 1000 times): only the temp files of that target go, nothing else.
TEST(AtomicFile, StaleTempFilesOfTheTargetAreRemovedAndNothingElse)
{
	temp_dir d;
	spit(d / "cal.json", "old");
	spit(d / ".cal.json.tmp-aB3xY9", "torn ne");   // a killed write of cal.json
	spit(d / ".cal.json.tmp-Zz0000", "");          // killed before its first byte
	spit(d / ".other.json.tmp-aB3xY9", "other");   // another file's: kept
	spit(d / ".cal.json.tmp-aB3xY99", "7 chars");  // not a temp name: kept
	spit(d / ".cal.json.tmp-aB3x.9", "not alnum"); // not a temp name: kept
	fs::create_directory(d / ".cal.json.tmp-dirdir");
	fs::create_symlink(d / "cal.json", d / ".cal.json.tmp-linkto");

	EXPECT_EQ(remove_stale_temp_files(d / "cal.json"), 2u);
	EXPECT_EQ(d.entries(), (strings{".cal.json.tmp-aB3x.9", ".cal.json.tmp-aB3xY99", ".cal.json.tmp-dirdir",
					".cal.json.tmp-linkto", ".other.json.tmp-aB3xY9", "cal.json"}));
	EXPECT_EQ(slurp(d / "cal.json"), "old");
	EXPECT_EQ(remove_stale_temp_files(d / "cal.json"), 0u);
	EXPECT_EQ(remove_stale_temp_files(d / "no-such-dir" / "cal.json"), 0u);

	// The names atomic_file uses are the ones it removes.
	atomic_file f(d / "cal.json");
	f.write("new");
	EXPECT_EQ(remove_stale_temp_files(d / "cal.json"), 1u);
	EXPECT_FALSE(fs::exists(f.temp_path()));
}
