#!/usr/bin/env bash
# Installs the Debian packages the project needs, then configures and builds it in build/.
# Extra arguments go to cmake's configure step (e.g. -DARM_SANITIZE=address,undefined).
# A new build/ uses Ninja, which keeps both cores busy across targets where make's per-target
# steps left one idle; a build/ configured earlier keeps its generator.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
generator=()
[ -f "$root/build/CMakeCache.txt" ] || generator=(-G Ninja)
cmake -S "$root" -B "$root/build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DARM_WERROR=ON "$@" >/dev/null
cmake --build "$root/build" -j"$(nproc)"
