#!/usr/bin/env bash
# Installs the Debian 12 packages ginga needs. Idempotent; run as root
# (or with sudo available). Safe to run on every CI start.
set -euo pipefail

packages=(
  cmake g++ make pkg-config git
  libmujoco-dev libmujoco-samples libqhull-dev
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  catch2 libbenchmark-dev libcairo2-dev libssl-dev libzip-dev
  libaubio-dev libsndfile1-dev libavutil-dev
  clang libclang-rt-14-dev clang-format clang-tidy
  libglfw3-dev libimgui-dev libgl-dev libegl-dev libopengl-dev
  xvfb mesa-utils libgl1-mesa-dri
  ffmpeg portaudio19-dev libtinyxml2-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
