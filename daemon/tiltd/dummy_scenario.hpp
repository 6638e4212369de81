// SPDX-License-Identifier: MIT
// The dummy backend's scenario spec (--dummy-scenario, [sensor] dummy_scenario),
// parsed in backend_factory.cpp; the settings check it when it is given.
#pragma once

#include <string>

#include "tilt/dummy_backend.hpp"

namespace tiltd {

// Throws tilt::backend_error naming the bad item and why.
[[nodiscard]] tilt::dummy_config parse_dummy_scenario(const std::string &spec, unsigned long seed,
						      double rate);

} // namespace tiltd
