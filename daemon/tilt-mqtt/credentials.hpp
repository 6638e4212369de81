// SPDX-License-Identifier: MIT
// Secrets (the broker password, the TLS client key) as systemd credentials:
// LoadCredential=NAME:PATH in the unit puts a copy readable only by the service
// in $CREDENTIALS_DIRECTORY/NAME. A setting without '/' names such a credential;
// one with '/' is a path (running without systemd).
#pragma once

#include <string>

namespace tilt_mqtt {

// The file a setting means: `credentials_directory`/NAME for a bare name (the
// directory must be given: $CREDENTIALS_DIRECTORY), else the setting itself.
// Throws config_error saying which credential is missing and how to provide it.
[[nodiscard]] std::string credential_path(const std::string &setting,
					  const char *credentials_directory);

// The password in `path`: its first line (without the line end), which must not
// be empty. Throws config_error naming the file and why.
[[nodiscard]] std::string read_password(const std::string &path);

} // namespace tilt_mqtt
