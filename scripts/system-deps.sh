#!/usr/bin/env bash
# Install the Debian packages shvis needs (Xvfb for the Qt GUI, PyQt5's xcb plugin libraries,
# Mesa's EGL/llvmpipe for offscreen VTK, npm where none is installed: the tests fetch real HDR
# maps from npm and Debian packages into the user cache, shvis.bench.maps, and three.js for the
# glTF viewer of examples/web; chromium: the browser the viewer's tests drive with Playwright;
# libllvm19: the CPU back end of Mitsuba 3, the path tracer `shvis bench accuracy --versus` runs).
# As root: apt-get installs what is missing.
# Otherwise: prints the exact apt-get line and fails.
set -euo pipefail
PACKAGES=(
  xvfb xauth
  libxcb-icccm4 libxcb-keysyms1 libxcb-xinerama0 libxkbcommon-x11-0 libxcb-image0
  libxcb-render-util0 libxcb-shape0 libxcb-xkb1 libxcb-randr0 libxcb-xfixes0
  libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libglib2.0-0 libfontconfig1 libdbus-1-3
  libxrender1 libx11-6
  chromium
  libllvm19
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
# the tests fetch real HDR maps from npm packages (shvis.bench.maps): npm, if none is here
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "shvis needs these Debian packages; run as root:" >&2
  echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi
echo "installing Debian packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
