#!/usr/bin/env bash
# Installs what objslam needs from Debian 12 packages, and nothing when all of
# it is already present (idempotent). Run as root (or with sudo available).
set -euo pipefail

PKGS=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev catch2
  libopencv-dev
  libcamera-dev
  libceres-dev
  libcurl4-openssl-dev nlohmann-json3-dev
  crossbuild-essential-arm64 qemu-user
  clang-14 libfuzzer-14-dev
  valgrind python3
)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
