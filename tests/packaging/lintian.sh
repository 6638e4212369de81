#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# lintian on what make deb built: any error or warning fails; the overrides in
# debian/*lintian-overrides are the accepted ones, each with its reason.
set -euo pipefail
out=$1
changes=$(ls "$out"/*.changes)
# --fail-on: the tags at these levels fail, overridden ones do not.
lintian --fail-on error,warning --display-level '>=warning' --show-overrides $changes
echo "lintian: no error or warning left unexplained in $(basename $changes)"
