#!/usr/bin/env bash
# `cmake --install` into a fresh prefix gives a working copy that needs nothing of the source or
# build tree: the tools answer from <prefix>/bin and find their robots under
# <prefix>/share/lyapunov-arm (a robot file that exists only there is listed by the installed
# arm-model and not by the build tree's), an out-of-tree CMake project finds the package
# (find_package(lyapunov_arm)), builds a PD-plus-gravity loop on the installed libraries and
# headers and brings the 2-link to its set point, and the installed arm-launch runs a shipped
# scenario to a passing summary, writing its log under the working directory. examples/custom_law,
# a control-law plugin, builds out of tree against the install and passes its own test; the
# installed arm-controller lists its law, the installed arm-law-check passes it, and the build's
# plugin swap test (given as the third argument) hot-swaps to it over memq:// while the arm moves.
#   usage: installed_tree_works_outside_the_source_tree_test.sh <build dir> <source dir>
#          [<controller_plugin_swap_memq_test>]
set -u
build=$(cd "${1:?usage: $0 <build dir> <source dir>}" && pwd)
src=$(cd "${2:?usage: $0 <build dir> <source dir>}" && pwd)
swap_test="${3:-}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0 passes=0
ok() { echo "ok: $*"; passes=$((passes + 1)); }
bad() { echo "FAIL: $*"; failures=$((failures + 1)); }
prefix="$tmp/prefix"

if cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" 2>&1; then
  ok "cmake --install into $prefix"
else
  bad "cmake --install failed: $(tail -5 "$tmp/install.log")"; exit 1
fi
for f in bin/arm-plant bin/arm-controller bin/arm-planner bin/arm-launch bin/armlog bin/arm-viewer \
         bin/arm-law-check include/arm/controller/plugin.hpp \
         lib/cmake/lyapunov_arm/lyapunov_armConfig.cmake include/arm/controller/control_law.hpp \
         include/arm_msgs/arm_state_t.hpp share/lyapunov-arm/robots/panda.yaml \
         share/lyapunov-arm/scenarios/hotswap_panda.yaml share/lyapunov-arm/viewer/web/index.html; do
  [ -e "$prefix/$f" ] || bad "$f is not installed"
done
[ "$failures" -eq 0 ] && ok "tools, libraries' package config, headers, robots, scenarios and the page installed"

# A robot only the installation has: the installed tools must look there, the build's must not.
cp "$src/launch/robots/planar_2link.yaml" "$prefix/share/lyapunov-arm/robots/installed_only_2link.yaml"
cp "$src/launch/robots/planar_2link.urdf" "$prefix/share/lyapunov-arm/robots/"
if "$prefix/bin/arm-model" --list 2>&1 | grep -qx "installed_only_2link"; then
  ok "the installed arm-model lists the robot that exists only under <prefix>/share"
else
  bad "the installed arm-model does not look under <prefix>/share: $("$prefix/bin/arm-model" --list 2>&1 | tr '\n' ' ')"
fi
if "$build/tools/arm-model" --list 2>&1 | grep -qx "installed_only_2link"; then
  bad "the build tree's arm-model lists an installed-only robot (the control is broken)"
else
  ok "the build tree's arm-model does not (it reads the source tree's robots)"
fi
v=$("$prefix/bin/arm-launch" --version 2>&1)
[[ "$v" == "arm-launch "[0-9]*" (lyapunov-arm)" ]] && ok "installed arm-launch --version: $v" ||
  bad "installed arm-launch --version: '$v'"

# The out-of-tree project.
cp -r "$src/tests/install/consumer" "$tmp/consumer"
if cmake -S "$tmp/consumer" -B "$tmp/consumer/build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
     -DCMAKE_BUILD_TYPE=Release >"$tmp/consumer.log" 2>&1 &&
   cmake --build "$tmp/consumer/build" >>"$tmp/consumer.log" 2>&1; then
  ok "an out-of-tree project found the package and built on it"
  out=$("$tmp/consumer/build/pd_gravity_closed_loop" 2>&1)
  # Theorem 3: the error decays; after 3 s at kp = 40, kd = 8 (time constant kp/kd ~ 0.2 s for the
  # slow mode) it is below 1 % of the start's.
  if awk -v o="$out" 'BEGIN { split(o, f, " "); exit !(f[1] == "error" && f[3] < 0.01 * f[2]) }'; then
    ok "its PD-plus-gravity loop reached the set point ($out)"
  else
    bad "its PD-plus-gravity loop: '$out' (the final error must be below 1 % of the first)"
  fi
else
  bad "the out-of-tree project did not build: $(tail -15 "$tmp/consumer.log")"
fi

# A control-law plugin out of tree (examples/custom_law), loaded by the installed tools.
cp -r "$src/examples/custom_law" "$tmp/custom_law"
if cmake -S "$tmp/custom_law" -B "$tmp/custom_law/build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
     -DCMAKE_BUILD_TYPE=Release >"$tmp/custom_law.log" 2>&1 &&
   cmake --build "$tmp/custom_law/build" >>"$tmp/custom_law.log" 2>&1; then
  ok "examples/custom_law found the package and built its plugin and test"
  plugin=$(find "$tmp/custom_law/build" -maxdepth 1 -name 'libbounded_spring_pd.so' | head -1)
  if ctest --test-dir "$tmp/custom_law/build" --output-on-failure >"$tmp/custom_law_test.log" 2>&1; then
    ok "its own test passed"
  else
    bad "its own test failed: $(tail -15 "$tmp/custom_law_test.log")"
  fi
  if [ -z "$plugin" ]; then
    bad "no libbounded_spring_pd.so in $tmp/custom_law/build"
  else
    if "$prefix/bin/arm-controller" --plugin "$plugin" --list-laws 2>&1 | grep -qx bounded_spring_pd; then
      ok "the installed arm-controller --plugin lists bounded_spring_pd"
    else
      bad "the installed arm-controller --plugin: $("$prefix/bin/arm-controller" --plugin "$plugin" --list-laws 2>&1 | tail -3)"
    fi
    if "$prefix/bin/arm-law-check" --plugin "$plugin" >"$tmp/law_check.log" 2>&1 &&
       grep -q "PASS closed_loop" "$tmp/law_check.log"; then
      ok "the installed arm-law-check passes it: $(tail -1 "$tmp/law_check.log")"
    else
      bad "the installed arm-law-check: $(cat "$tmp/law_check.log")"
    fi
    if [ -n "$swap_test" ]; then
      if ARM_TEST_PLUGIN="$plugin" "$swap_test" >"$tmp/swap.log" 2>&1 &&
         grep -q "plugin: $plugin" "$tmp/swap.log"; then
        ok "the out-of-tree plugin's law took over a moving arm over memq:// ($(grep 'error at the swap' "$tmp/swap.log"))"
      else
        bad "the swap to the out-of-tree plugin's law: $(tail -15 "$tmp/swap.log")"
      fi
    fi
  fi
else
  bad "examples/custom_law did not build: $(tail -15 "$tmp/custom_law.log")"
fi

# The installed launcher on a shipped scenario, from a directory of its own.
mkdir -p "$tmp/work"
if (cd "$tmp/work" && "$prefix/bin/arm-launch" --memq --progress 0 \
      "$prefix/share/lyapunov-arm/scenarios/pd_setpoint_pendulum.yaml" >"$tmp/launch.log" 2>&1); then
  ok "the installed arm-launch ran pd_setpoint_pendulum and its summary passed"
else
  bad "the installed arm-launch failed: $(tail -8 "$tmp/launch.log")"
fi
[ -s "$tmp/work/runs/pd_setpoint_pendulum.lcm" ] && ok "its log is ./runs/pd_setpoint_pendulum.lcm" ||
  bad "no log under the working directory: $(ls -R "$tmp/work" | head -5)"
grep -q "$src" "$tmp/launch.log" && bad "the installed launcher's output names the source tree" ||
  ok "nothing in its output names the source tree"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
