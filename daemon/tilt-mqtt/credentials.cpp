// SPDX-License-Identifier: MIT
#include "credentials.hpp"

#include "config.hpp"
#include "tilt/error.hpp"
#include "tilt/message_text.hpp"
#include "tilt/read_file.hpp"

namespace tilt_mqtt {

std::string credential_path(const std::string &setting, const char *credentials_directory)
{
	if (setting.find('/') != std::string::npos)
		return setting;
	if (setting.empty() || setting == "." || setting == "..")
		throw config_error("credential name " + tilt::quoted_text(setting) + " is not a file name");
	if (!credentials_directory || !*credentials_directory)
		throw config_error("credential " + tilt::quoted_text(setting) +
				   " asked for, but $CREDENTIALS_DIRECTORY is not set (give it with "
				   "LoadCredential=" + setting + ":PATH in the unit, or give a path)");
	std::string dir = credentials_directory;
	if (dir.back() != '/')
		dir += '/';
	return dir + setting;
}

std::string read_password(const std::string &path)
{
	std::string text;
	try {
		// A password is short; a big file is a wrong file.
		text = tilt::read_file(path, 4096);
	} catch (const tilt::file_error &e) {
		throw config_error(std::string("password: ") + e.what());
	}
	const auto eol = text.find_first_of("\r\n");
	if (eol != std::string::npos)
		text.resize(eol);
	if (text.empty())
		throw config_error("password file " + path + " is empty (its first line is the password)");
	if (text.find('\0') != std::string::npos)
		throw config_error("password file " + path + " holds a NUL byte");
	return text;
}

} // namespace tilt_mqtt
