#!/usr/bin/env bash
# Installs the Debian 12 packages swarmfuse needs. Idempotent: when every
# package is already present it only runs dpkg-query and exits in seconds.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build make clang-format git
  # math and solver
  libceres-dev libeigen3-dev libsuitesparse-dev
  # testing and benchmarking
  libgtest-dev libgmock-dev libbenchmark-dev
  # configuration, CLI, output
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  # SHA-256 of the inputs recorded in provenance.json
  libssl-dev
  # notebooks and plots (run with /usr/bin/python3)
  python3 python3-numpy python3-pandas python3-matplotlib python3-yaml
  jupyter-nbconvert python3-nbformat python3-ipykernel
  # perception frontend: OpenCV (dnn, contrib MOSSE), offscreen OpenGL
  libopencv-dev libopencv-contrib-dev libosmesa6-dev
  # frontend training only (CI never trains)
  python3-torch python3-onnx python3-pil
  # gates and bounds (Boost.Math)
  libboost-dev
  # multi-process transport
  cyclonedds-dev cyclonedds-tools nftables iproute2
  # fuzzing and sanitizers
  clang libclang-rt-14-dev
  # ROS 1 bags (io/rosbag, docs/rosbag.md): Noetic's bag storage and message
  # headers, linked by name (and Boost.Filesystem, which rosbag's headers use);
  # Python's rosbag and messages for the bag tests
  librosbag-storage-dev libroscpp-core-dev libstd-msgs-dev libgeometry-msgs-dev
  libnav-msgs-dev libsensor-msgs-dev libboost-filesystem-dev
  python3-rosbag python3-std-msgs python3-geometry-msgs python3-nav-msgs python3-sensor-msgs
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
