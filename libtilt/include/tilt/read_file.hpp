// SPDX-License-Identifier: MIT
// Reading a whole file of outside input (a calibration, an import) safely: only a
// regular file, never more than a limit, never blocking on a FIFO.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace tilt {

// Far beyond any calibration or configuration file, far below what hurts.
inline constexpr std::size_t default_read_limit = std::size_t{1} << 20;

// The contents of `path` (symlinks followed). Throws file_error ("cannot read
// PATH: it is a directory", "...: it is a FIFO, not a regular file", "...: larger
// than the 1 MiB limit", or the open/read errno) with code() ENOENT for a missing
// file. A FIFO or device is refused without reading from it (or blocking on it).
[[nodiscard]] std::string read_file(const std::filesystem::path &path,
				    std::size_t max_bytes = default_read_limit);

// "a FIFO", "a character device", ... for messages about a file's type.
[[nodiscard]] const char *file_type_name(unsigned mode);

// "1 MiB", "512 KiB", "4096 bytes".
[[nodiscard]] std::string size_text(std::size_t bytes);

} // namespace tilt
