#!/usr/bin/env bash
# Installs the Debian packages named that are not installed yet, with one `apt-get update`
# and one `apt-get install` (root, or sudo). Does nothing when all are installed.
#   scripts/setup-debian.sh PACKAGE...
# scripts/setup-web.sh (chromium) and scripts/test-python.sh (blender, python3-numpy) call
# it; scripts/test.sh calls it for all three at its start, in the background, so that the
# downloads run while cargo builds.
set -euo pipefail
if [ $# -eq 0 ]; then
  echo "usage: scripts/setup-debian.sh PACKAGE..." >&2
  exit 2
fi
missing=()
for package in "$@"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "setup-debian.sh: apt-get install ${missing[*]}" >&2
if [ "$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi
$sudo apt-get update -q
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q "${missing[@]}"
