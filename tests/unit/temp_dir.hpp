// SPDX-License-Identifier: MIT
// A fresh directory under $TMPDIR for one test, removed with everything in it.
#pragma once

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

class temp_dir {
public:
	temp_dir()
	{
		std::string tmpl = (std::filesystem::temp_directory_path() / "tilt-test-XXXXXX").string();
		if (!::mkdtemp(tmpl.data()))
			throw std::runtime_error("mkdtemp failed");
		path_ = tmpl;
	}
	~temp_dir()
	{
		std::error_code ec;
		std::filesystem::permissions(path_, std::filesystem::perms::owner_all, ec);
		std::filesystem::remove_all(path_, ec);
	}
	temp_dir(const temp_dir &) = delete;
	temp_dir &operator=(const temp_dir &) = delete;

	[[nodiscard]] const std::filesystem::path &path() const { return path_; }
	[[nodiscard]] std::filesystem::path operator/(const char *name) const { return path_ / name; }
	// The names in it, sorted.
	[[nodiscard]] std::vector<std::string> entries() const
	{
		std::vector<std::string> out;
		for (const auto &e : std::filesystem::directory_iterator(path_))
			out.push_back(e.path().filename().string());
		std::sort(out.begin(), out.end());
		return out;
	}

private:
	std::filesystem::path path_;
};
