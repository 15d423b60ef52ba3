#!/usr/bin/env bash
# Installs the Debian 12 packages eyeinhand needs to build and test (run as root).
#   scripts/install-deps.sh            library, CLI, tests, benchmarks (without peers), and
#                                      Chromium for the report's browser test
#   scripts/install-deps.sh --peers    also the peers the benchmarks compare with (OpenCV 4.6,
#                                      Ceres 2.1, Orocos KDL); the library never needs them
set -euo pipefail
packages=(build-essential cmake pkg-config libeigen3-dev libcli11-dev nlohmann-json3-dev libpng-dev libjpeg62-turbo-dev libtiff-dev
          libgtest-dev libgmock-dev libbenchmark-dev libapriltag-dev liburdfdom-dev ccache
          libyaml-cpp-dev libtinyxml2-dev pybind11-dev python3-dev python3-numpy python3-pytest
          clang libclang-rt-14-dev chromium fonts-dejavu-core)
if [[ "${1:-}" == "--peers" ]]; then
  packages+=(libopencv-dev libceres-dev liborocos-kdl-dev)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
