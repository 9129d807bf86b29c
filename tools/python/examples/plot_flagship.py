#!/usr/bin/env python3
"""V and the joint errors of a run, from its log, with arm_logs and matplotlib (notebook style:
each step is a few lines to copy into a notebook).

    /usr/bin/python3 tools/python/examples/plot_flagship.py build/runs/hotswap_panda.lcm \
        -o hotswap_panda.png [--prefix panda]

Needs the build's Python types (build/python/arm_msgs) and Debian's python3-numpy and
python3-matplotlib (tools/setup.sh installs them). Writes a PNG (and an SVG beside it): V of
each law on a log axis in the law's own unit, broken at every swap; q_i - q_d,i per joint [rad];
|q_i - q_d,i| on a log axis. Time is the arm's sim time [s] (the @sim_t column).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import matplotlib  # noqa: E402

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import arm_logs  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("log")
    ap.add_argument("-o", "--output", required=True, help="the PNG to write (an SVG goes beside)")
    ap.add_argument("--prefix", default=None, help="the arm's channel prefix (default: the first)")
    a = ap.parse_args()

    # 1. Read the log: one table per channel, numpy arrays per column.
    log = arm_logs.read(a.log)
    for line in log.damage_reports():
        print("arm_logs:", line, file=sys.stderr)
    prefixes = [c.rsplit("/", 1)[0] for c in log.channels if c.endswith("/LYAPUNOV")]
    if not prefixes:
        sys.exit(f"{a.log}: no LYAPUNOV channel (was the controller logged?)")
    prefix = a.prefix or prefixes[0]
    lyap = log[f"{prefix}/LYAPUNOV"]
    state = log[f"{prefix}/ARM_STATE"]

    # 2. V per law: split where the reporting law changes (a swap), so no line joins two laws.
    t = lyap["@sim_t"]
    v = lyap["v"]
    law = lyap["law_name"]
    unit = lyap["v_unit"]
    swaps = [i for i in range(1, len(law)) if law[i] != law[i - 1]]
    segments = np.split(np.arange(len(law)), swaps)

    # 3. Joint errors: q from the state each report evaluates (state_seq), minus its q_d.
    names = [state[f"joint_names[{j}]"][0] for j in range(int(state["num_joints"][0]))]
    q_by_seq = {int(s): i for i, s in enumerate(state["seq"])}
    rows = np.array([q_by_seq.get(int(s), -1) for s in lyap["state_seq"]])
    have = rows >= 0
    err = {}
    for j, name in enumerate(names):
        col = f"q_desired[{j}]"
        if col not in lyap:
            continue  # a task-space law reports no q_d
        q = state[f"q[{j}]"][rows[have]]
        err[name] = q - lyap[col][have]

    # 4. Draw: three panels on one time axis.
    fig, ax = plt.subplots(3, 1, figsize=(11, 9), sharex=True, constrained_layout=True)
    for seg in segments:
        if len(seg) == 0:
            continue
        pos = v[seg] > 0
        ax[0].semilogy(t[seg][pos], v[seg][pos], label=f"{law[seg[0]]} [{unit[seg[0]]}]")
    ax[0].set_ylabel("V (law's own unit)")
    ax[0].set_title(f"{os.path.basename(a.log)}: {prefix}")
    for name, e in err.items():
        ax[1].plot(t[have], e, label=name)
        ax[2].semilogy(t[have], np.abs(e), label=name)
    ax[1].set_ylabel("q - q_d [rad]")
    ax[2].set_ylabel("|q - q_d| [rad]")
    ax[2].set_xlabel("sim time [s]")
    for i in swaps:
        for x in ax:
            x.axvline(t[i], color="red", linestyle="--", linewidth=0.8)
        ax[0].annotate(f"swap to {law[i]}", (t[i], 1), xycoords=("data", "axes fraction"),
                       xytext=(3, -12), textcoords="offset points", color="red", fontsize=8)
    for x in ax:
        x.grid(True, which="both", alpha=0.3)
        x.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    fig.savefig(a.output, dpi=110)
    svg = os.path.splitext(a.output)[0] + ".svg"
    fig.savefig(svg)
    print(f"{a.output}, {svg}: {len(t)} reports, {len(swaps)} swaps, joints {', '.join(err)}")


if __name__ == "__main__":
    main()
