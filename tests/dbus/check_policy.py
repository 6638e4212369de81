#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Static checks of tiltd's bus policy: every allow rule that opens sending names
# send_destination="org.tiltd.Tilt1" (a rule with only send_interface opens that
# interface on every service of the bus), only tiltd and root may own the name,
# and the default context opens nothing of org.tiltd.Tilt1.Calibration.
import sys
import xml.etree.ElementTree as ET

NAME = "org.tiltd.Tilt1"
problems = []
root = ET.parse(sys.argv[1]).getroot()
for policy in root.iter("policy"):
	who = dict(policy.attrib)
	for rule in policy:
		if rule.tag != "allow":
			continue
		a = rule.attrib
		if any(k.startswith("send_") for k in a) and a.get("send_destination") != NAME:
			problems.append(f"{who}: allow {a} does not name send_destination={NAME}")
		if "own" in a or "own_prefix" in a:
			if who not in ({"user": "tiltd"}, {"user": "root"}) or a.get("own") != NAME:
				problems.append(f"{who}: allow {a} lets someone else own a name")
		if who == {"context": "default"} and a.get("send_interface", "").endswith(".Calibration"):
			problems.append(f"default context opens the calibration interface: {a}")
		if who == {"context": "default"} and "send_interface" not in a and "send_destination" in a:
			problems.append(f"default context opens every interface: {a}")
for p in problems:
	print(p)
sys.exit(1 if problems else 0)
