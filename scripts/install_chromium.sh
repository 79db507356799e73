#!/usr/bin/env bash
# Install Debian's chromium when it is absent: the headless browser the viewer and report tests
# drive (WebGL through SwiftShader). Safe to run again: it does nothing when chromium is there.
# Needs apt-get and root or password-less sudo; exits 1 with the reason otherwise.
set -euo pipefail

for exe in /usr/bin/chromium chromium chromium-browser; do
  if command -v "$exe" >/dev/null 2>&1; then
    echo "chromium present: $(command -v "$exe")"
    exit 0
  fi
done

if ! command -v apt-get >/dev/null 2>&1; then
  echo "install_chromium.sh: no apt-get on this system; install Chromium by hand" >&2
  exit 1
fi
SUDO=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    SUDO=(sudo -n)
  else
    echo "install_chromium.sh: need root or password-less sudo to install chromium" >&2
    exit 1
  fi
fi

export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -q
"${SUDO[@]}" apt-get install -y -q chromium
/usr/bin/chromium --version
