#!/usr/bin/env bash
# Installs every Debian package the project needs to build, test and benchmark.
# Safe to run again: apt-get skips what is already installed.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config ninja-build clang-format clang-tidy
  # clang with libFuzzer and the sanitizers, for the fuzz harnesses (tools/fuzz.sh)
  clang
  # the bus: LCM runtime, headers and lcm-gen; LCM's pkg-config file needs glib's headers
  liblcm-dev liblcm-bin libglib2.0-dev
  # linear algebra
  libeigen3-dev
  # physics and collision (Debian builds Bullet with BT_USE_DOUBLE_PRECISION)
  libbullet-dev
  # planning; OMPL's pkg-config file forgets these Boost parts
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  # robot descriptions
  liburdfdom-dev liburdfdom-headers-dev
  # configuration, command lines, formatting, JSON
  libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  # tests and benchmarks: GoogleTest, Google Benchmark, and KDL as the independent reference
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev libmujoco-dev
  # message authentication (HMAC-SHA256)
  libssl-dev
  # network namespaces for bus tests
  iproute2
  # message-file lint and small scripts
  python3
  # armlog plot draws its PNGs with gnuplot (no X11)
  gnuplot-nox
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
