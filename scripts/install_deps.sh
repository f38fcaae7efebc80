#!/usr/bin/env bash
# Installs the Debian 12 packages saga builds against. Idempotent and non-interactive:
# packages already present are skipped, and apt is only called when something is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libnanoflann-dev nlohmann-json3-dev liblbfgs-dev libnlopt-cxx-dev
  libopencv-dev libgtest-dev libgmock-dev libbenchmark-dev
  # scripts/sanitize.sh and scripts/fuzz.sh: ASan, UBSan and libFuzzer
  clang libclang-rt-14-dev libfuzzer-14-dev
  libtorch-dev libgloo-dev zlib1g-dev
  # LibTorch calls the system BLAS: without OpenBLAS it gets the reference BLAS, ~27x slower.
  libopenblas0-openmp
  # ros/: the ROS 1 nodes, their message generation and tests (roscore, rosbag, roslaunch)
  ros-core libroscpp-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libvisualization-msgs-dev
  libstd-msgs-dev ros-std-msgs ros-geometry-msgs python3-gencpp python3-rospy python3-roslaunch python3-rosbag
  # python/: the Python package (pybind11) and its tests
  pybind11-dev python3-dev
  # perf/pytorch/: the PyTorch twin of the networks (the twin_agreement test, perf/compare.sh)
  python3-torch python3-yaml python3-numpy
  # saga export: the ONNX file written by the twin and checked by onnx's checker
  python3-onnx
  # the replay page's browser test (tests/cli/replay_browser_test.sh): headless Chromium
  chromium
)
# web/: the replay page's three.js and esbuild come from npm (package-lock.json); Debian's nodejs
# and npm where the machine has no node and npm of its own.
command -v node > /dev/null 2>&1 || packages+=(nodejs)
command -v npm > /dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
