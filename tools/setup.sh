#!/usr/bin/env bash
# Installs every Debian package the project needs to build, test and benchmark.
# Safe to run again: apt-get skips what is already installed.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config ninja-build clang-format clang-tidy
  # LLVM's linker: links the project's ~200 programs two to three times faster than GNU ld
  lld
  # clang with libFuzzer and the sanitizers, for the fuzz harnesses (tools/fuzz.sh)
  clang
  # the bus: LCM runtime, headers and lcm-gen; LCM's pkg-config file needs glib's headers
  liblcm-dev liblcm-bin libglib2.0-dev
  # LCM's spy with the project's types (tools/lcm-spy): its Java library and chart library, a
  # JDK for the build's arm_msgs.jar, and Xvfb for its test
  liblcm-java libjchart2d-java default-jdk-headless xvfb
  # linear algebra
  libeigen3-dev
  # physics and collision (Debian builds Bullet with BT_USE_DOUBLE_PRECISION); the extras hold
  # the InverseDynamics libraries whose CRBA gives the plant M(q) (their headers are vendored in
  # third_party/bullet3_inverse_dynamics: Debian ships none)
  libbullet-dev libbullet-extras-dev
  # planning; OMPL's pkg-config file forgets these Boost parts
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  # robot descriptions; tinyxml is the XML parser urdfdom uses (the URDF loader reads the inertial
  # numbers with it, as urdfdom zeroes those it cannot parse)
  liburdfdom-dev liburdfdom-headers-dev libtinyxml-dev
  # URDF <mesh> files (STL, OBJ, COLLADA) for visual and collision shapes
  libassimp-dev
  # the convex hulls of collision meshes (Qhull)
  libqhull-dev
  # configuration, command lines, formatting, JSON
  libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  # tests and benchmarks: GoogleTest, Google Benchmark, and KDL as the independent reference
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev libmujoco-dev
  # message authentication (HMAC-SHA256)
  libssl-dev
  # network namespaces for bus tests
  iproute2
  # the CPU hog beside the wall-clock tests (tools/test_busy.sh); pgrep, chrt and renice, with
  # which tools/test.sh sets the priority of the sanitized build it runs beside the tests
  stress-ng procps util-linux bsdutils
  # message-file lint and small scripts
  python3
  # tools/python/arm_logs (log tables as numpy arrays) and its example figures
  python3-numpy python3-matplotlib
  # armlog plot draws its PNGs with gnuplot (no X11)
  gnuplot-nox
  # arm-viewer: its web server (HTTP + WebSocket), npm for the page's libraries, and the
  # headless browser of its tests (tests/viewer; playwright-core drives it, downloads none)
  libcivetweb-dev npm chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

# npm may come with Node.js from another Debian source (nodejs ships its own npm there); it
# counts as installed when the command exists.
if command -v npm >/dev/null 2>&1; then
  keep=()
  for p in "${missing[@]}"; do [ "$p" = npm ] || keep+=("$p"); done
  missing=("${keep[@]}")
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The viewer page's libraries, at the exact versions of tools/arm_viewer/package.json, into
# tools/arm_viewer/node_modules (git ignores it). No lock file is written or kept; playwright-core
# is told not to fetch a browser (the tests use Debian's chromium).
viewer="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/arm_viewer"
if ! node -e "
  const p = require('$viewer/package.json');
  const want = Object.assign({}, p.dependencies, p.devDependencies);
  for (const [name, v] of Object.entries(want)) {
    if (require('$viewer/node_modules/' + name + '/package.json').version !== v) process.exit(1);
  }" 2>/dev/null; then
  echo "setup: installing the viewer page's npm packages (tools/arm_viewer/package.json)"
  (cd "$viewer" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm install --no-package-lock --no-audit \
     --no-fund --loglevel=error)
fi
echo "setup: done"
