#!/usr/bin/env bash
# Installs every build and test dependency of imdial from Debian packages (run as root).
# The full set is installed up front so that later work does not change the set-up.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
PKGS=(
  build-essential cmake ninja-build pkg-config git curl
  libopencv-dev libeigen3-dev libpcl-dev libassimp-dev assimp-testmodels libsuitesparse-dev liblzf-dev
  libjemalloc-dev
  libsimdjson-dev libcli11-dev libfmt-dev libspdlog-dev libssl-dev libcpp-httplib-dev libre2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-dev pybind11-dev python3-numpy python3-scipy python3-pil python3-open3d python3-pytest python3-torch
  nodejs
  chromium
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}" >&2
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "install-deps: all packages present" >&2
fi
# Debian's nodejs comes without npm (a package of its own); NodeSource's bundles it, and Debian's
# npm would conflict with that one. So npm only when the nodejs installed has none.
if ! command -v npm >/dev/null 2>&1; then
  echo "install-deps: nodejs has no npm: installing Debian's npm" >&2
  $SUDO apt-get install -y -qq --no-install-recommends npm >/dev/null
fi
