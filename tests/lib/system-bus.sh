# SPDX-License-Identifier: MIT
# shellcheck shell=bash
# A dbus-daemon configuration like Debian's system bus
# (/usr/share/dbus-1/system.conf): nothing may be owned or called unless a
# policy file allows it. Shared by the host's D-Bus tests (tests/dbus/lib.sh)
# and the guest suites that run a system-like bus. Sourced, not run.

# system_bus_conf ADDRESS POLICY_FILE...: the configuration on stdout, listening
# on ADDRESS, with each policy file included exactly as installed.
system_bus_conf() {
	local address=$1 f
	shift
	cat <<CONF
<!DOCTYPE busconfig PUBLIC "-//freedesktop//DTD D-Bus Bus Configuration 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd">
<busconfig>
  <type>system</type>
  <listen>$address</listen>
  <auth>EXTERNAL</auth>
  <policy context="default">
    <allow user="*"/>
    <deny own="*"/>
    <deny send_type="method_call"/>
    <allow send_type="signal"/>
    <allow send_requested_reply="true" send_type="method_return"/>
    <allow send_requested_reply="true" send_type="error"/>
    <allow receive_type="method_call"/>
    <allow receive_type="method_return"/>
    <allow receive_type="error"/>
    <allow receive_type="signal"/>
    <allow send_destination="org.freedesktop.DBus" send_interface="org.freedesktop.DBus"/>
    <allow send_destination="org.freedesktop.DBus" send_interface="org.freedesktop.DBus.Introspectable"/>
    <allow send_destination="org.freedesktop.DBus" send_interface="org.freedesktop.DBus.Properties"/>
  </policy>
CONF
	for f in "$@"; do
		echo "  <include>$f</include>"
	done
	echo "</busconfig>"
}
