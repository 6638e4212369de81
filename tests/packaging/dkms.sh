#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# adxc1500-dkms installed on this machine: its postinst has DKMS build and
# install the module for the Debian 6.1 kernel whose headers are here (dkms
# status says "installed", the .ko is in that kernel's tree and carries its
# vermagic); the purge takes the module, the DKMS tree and the source away.
# Needs root (dpkg). The kernel is the newest 6.1 with a build tree, or KVER=.
set -euo pipefail
out=$1
deb=$(ls "$out"/adxc1500-dkms_*_all.deb)
version=$(dpkg-deb -f "$deb" Version)
kver=${KVER:-$(basename "$(dirname "$(ls -d /lib/modules/6.1.*-amd64/build /lib/modules/6.1.*-arm64/build 2>/dev/null | sort -V | tail -1)")")}
[ -d "/lib/modules/$kver/build" ] || { echo "dkms: no 6.1 kernel headers (linux-headers-amd64)" >&2; exit 1; }

fail=0
check() { # check NAME COMMAND...: one line per check, the output kept on failure
	local name=$1; shift
	local log
	if log=$("$@" 2>&1); then echo "ok   $name"; else echo "FAIL $name"; echo "$log" | sed 's/^/     /'; fail=1; fi
}
# depmod writes modules.* into a kernel's tree when DKMS installs there; what
# was not there before the test goes again, so the machine is left as found.
declare -A before=()
for k in /lib/modules/*; do before[$k]=$(ls -A "$k" | tr '\n' ' '); done
restore() {
	local k p f
	for k in "${!before[@]}"; do
		for p in "$k"/modules.* "$k"/updates; do
			[ -e "$p" ] || continue
			f=${p##*/}
			case " ${before[$k]} " in *" $f "*) ;; *) rm -rf "${p:?}" ;; esac
		done
	done
}
# Through apt so a dpkg lock held by another install is waited for, not failed on.
APT=(apt-get -y -qq --no-install-recommends -o DPkg::Lock::Timeout=600)
purge() { DEBIAN_FRONTEND=noninteractive "${APT[@]}" purge adxc1500-dkms >/dev/null 2>&1 || true; restore; }

if dpkg-query -W -f='${Status}' adxc1500-dkms 2>/dev/null | grep -q 'ok installed'; then
	echo "dkms: adxc1500-dkms is installed already: refusing to touch it" >&2; exit 1
fi
trap purge EXIT

echo "dkms: installing $(basename "$deb") (builds for every kernel with headers: $(ls /lib/modules | tr '\n' ' '))"
check "install adxc1500-dkms (postinst: dkms add, build, install)" env DEBIAN_FRONTEND=noninteractive "${APT[@]}" install "$(realpath "$deb")"
status=$(dkms status -m adxc1500 -v "$version" 2>/dev/null)
echo "$status" | sed 's/^/     dkms status: /'
check "dkms status: adxc1500/$version installed for $kver" \
	grep -Eq "^adxc1500/$version, $kver, [^:]+: installed" <<<"$status"
ko=$(find "/lib/modules/$kver/updates" -name 'adxc1500.ko*' 2>/dev/null | head -1)
check "the module is in /lib/modules/$kver/updates" test -n "$ko"
check "its vermagic is $kver" bash -c "modinfo -F vermagic '$ko' | grep -q '^$kver '"
check "its name and license (adxc1500, GPL)" bash -c "[ \"\$(modinfo -F name '$ko')\" = adxc1500 ] && [ \"\$(modinfo -F license '$ko')\" = GPL ]"
check "modprobe resolves it for $kver (depmod ran)" bash -c "modprobe -S '$kver' --show-depends adxc1500 | grep -q '$ko'"

check "purge adxc1500-dkms" env DEBIAN_FRONTEND=noninteractive "${APT[@]}" purge adxc1500-dkms
trap restore EXIT
check "dkms status is empty for adxc1500" test -z "$(dkms status -m adxc1500)"
check "no adxc1500 module left in /lib/modules" test -z "$(find /lib/modules -name 'adxc1500.ko*' -path '*/updates/*')"
check "no /var/lib/dkms/adxc1500 left" test ! -e /var/lib/dkms/adxc1500
check "no /usr/src/adxc1500-$version left" test ! -e "/usr/src/adxc1500-$version"
check "modprobe no longer finds it for $kver" bash -c "! modprobe -S '$kver' --show-depends adxc1500 >/dev/null 2>&1"
exit $fail
