# SPDX-License-Identifier: MIT
# Client examples, built and run against tiltd in the D-Bus tests. The C one is
# C, so it gets the C subset of the project's warnings.
set_property(DIRECTORY PROPERTY COMPILE_OPTIONS
             -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wformat=2 -Werror)
add_executable(tilt_follow c/tilt_follow.c)
target_link_libraries(tilt_follow PRIVATE PkgConfig::LIBSYSTEMD)
set_target_properties(tilt_follow PROPERTIES C_STANDARD 11 C_EXTENSIONS OFF)
target_compile_definitions(tilt_follow PRIVATE _POSIX_C_SOURCE=200809L)
