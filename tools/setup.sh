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
  # ROS 1 bags (sim/rosbag: objslam run --bag, objslam synth --bag): rosbag's
  # storage library and the image/camera_info/imu/tf message headers. Not
  # librosbag-dev: it adds roscpp, topic_tools and ~70 more packages that
  # reading and writing a bag do not use.
  librosbag-storage-dev libsensor-msgs-dev libtf2-msgs-dev
  # The ROS 1 node (apps/ros: objslam_ros): roscpp, tf2_ros and the message
  # headers it uses; std_msgs' .msg files and genmsg/gencpp to generate the
  # project's detection messages; rosmaster and rosbag's player for its suites
  # (tests/ros start a master of their own). Not ros-core (roslaunch and the
  # command-line tools) nor rviz: docs/ROS.md says what to add for a robot,
  # tools/ros_screenshot.sh installs rviz and xvfb itself.
  libroscpp-dev libnav-msgs-dev libvisualization-msgs-dev libtf2-ros-dev libstd-srvs-dev
  ros-std-msgs python3-genmsg python3-gencpp python3-rosmaster python3-rosbag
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
