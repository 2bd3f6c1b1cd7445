#!/usr/bin/env bash
# Installs the Debian packages imhap needs to build and test, when they are missing.
# Run as root (or with sudo available). Safe to run again: it installs only what is absent.
#   --with-blender   also Blender, whose BVH importer the tests use when it is installed
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev nlohmann-json3-dev libfmt-dev libcli11-dev
  libgtest-dev libbenchmark-dev
  libassimp-dev libtinygltf-dev libpugixml-dev libcairo2-dev libcpp-httplib-dev libssl-dev chromium
  clang libclang-rt-14-dev
)
if [ "${1:-}" = "--with-blender" ]; then
  packages+=(blender python3-numpy)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# the front-end packages (web/package-lock.json) from npm, when Node.js is there and they are not
web_packages() {
  local root
  root="$(cd "$(dirname "$0")/.." && pwd)"
  if command -v npm > /dev/null && [ ! -d "$root/web/node_modules/gltf-validator" ]; then
    echo "setup: installing the front-end packages (npm ci --prefix web)"
    npm ci --prefix "$root/web" --no-audit --no-fund --loglevel=error
  fi
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages are installed"
  web_packages
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
web_packages
