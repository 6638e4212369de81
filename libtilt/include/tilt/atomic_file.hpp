// SPDX-License-Identifier: MIT
// Every file the project persists is written through this: readers (and a power
// loss) see the old file or the new one, never a torn, empty or missing one.
//
// The new contents go to a temp file of a unique name in the target's directory
// (".NAME.tmp-XXXXXX", created O_EXCL|O_NOFOLLOW, so nothing planted there is
// followed), which is fsynced, renamed over the target, and then the directory is
// fsynced. Until commit() succeeds the target is untouched; when anything fails
// the temp file is removed.
//
// The target must be a regular file or not exist yet: a directory, FIFO, device
// or socket (or a symlink to one) is refused with file_error, never replaced (as
// root, "-o /dev/null" would otherwise swap the system's /dev/null for a file). A
// symlink to a regular file is itself replaced by the new file, as rename() does.
#pragma once

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <string_view>

#include <sys/types.h>

namespace tilt {

// Throws file_error unless `target` may be replaced (see above). Cheap: commands
// call it before long work so a bad output path is refused first.
void check_replaceable(const std::filesystem::path &target);

class atomic_file {
public:
	// Checks the target and creates the temp file (permissions exactly `mode`).
	// Throws file_error naming the target.
	explicit atomic_file(std::filesystem::path target, mode_t mode = 0644);
	// Without a successful commit(): the temp file is removed, the target kept.
	~atomic_file();
	atomic_file(const atomic_file &) = delete;
	atomic_file &operator=(const atomic_file &) = delete;

	// Buffered; throws file_error when the data cannot be written.
	void write(std::string_view data);
	// The same file as a stream, for << writers; its errors surface in commit().
	[[nodiscard]] std::ostream &stream();

	// Flush, fsync, rename over the target, fsync the directory. Throws
	// file_error naming the step; the target is replaced only if rename ran,
	// and then the error is not_durable_error (the directory sync failed).
	void commit();

	[[nodiscard]] const std::filesystem::path &target() const;
	[[nodiscard]] const std::filesystem::path &temp_path() const;

private:
	struct impl;
	std::unique_ptr<impl> impl_;
};

// One call for text that is complete in memory.
void write_file_atomically(const std::filesystem::path &target, std::string_view text,
			   mode_t mode = 0644);

// A writer killed inside its write (kill -9, power loss) leaves its temp file
// behind: the target is intact and nothing reads the temp file, but losses that
// repeat would fill the directory. This removes the regular files named like
// `target`'s temp files (".NAME.tmp-XXXXXX") and returns how many it removed.
// Only for a directory whose writer is the caller (tiltd's state directory, at
// start and reload): another process's write in progress would be cut short
// (its rename then fails; its target stays as it was). Never throws.
std::size_t remove_stale_temp_files(const std::filesystem::path &target) noexcept;

} // namespace tilt
