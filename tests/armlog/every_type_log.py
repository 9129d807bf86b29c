#!/usr/bin/env python3
"""every_type_log.py OUT.lcm SCHEMA.json [PYTHON_TYPES_DIR]: writes an LCM log holding messages of
every standalone type of messages/*.lcm, encoded by lcm-gen's Python types, for the tests of
armlog csv, armlog mcap and tools/python/arm_logs.

Field types come from SCHEMA.json (tools/armlog/lcm_schema.py --json); values are chosen to
catch mistakes of a decoder or of a text format: per type two messages on channel arm1/<SUFFIX>
and one on arm2/<SUFFIX> (different array lengths), integers near the int64 limits and beyond
2^53 (a JSON reader's doubles lose them), doubles NaN, +-inf, -0.0, subnormal and 17-digit ones,
strings with a comma, a quote and a newline, true and false booleans, nested structs in arrays.
"""
import json
import math
import os
import struct
import sys

SUFFIX = {
    "arm_state_t": "ARM_STATE", "arm_command_t": "ARM_COMMAND",
    "reference_trajectory_t": "ARM_REFERENCE", "task_objective_t": "ARM_OBJECTIVE",
    "controller_select_t": "CONTROLLER_SELECT", "controller_status_t": "CONTROLLER_STATUS",
    "lyapunov_report_t": "LYAPUNOV", "stall_event_t": "ARM_STALL",
    "planner_request_t": "PLANNER_REQUEST", "plan_status_t": "PLAN_STATUS",
    "sim_control_t": "SIM_CONTROL", "refusal_t": "REFUSAL", "supervisor_event_t": "SUPERVISOR",
    "parameter_estimate_t": "PARAMETER_ESTIMATE", "plant_payload_t": "PLANT_PAYLOAD",
    "provenance_t": "PROVENANCE", "arm_directory_t": "ARM_DIRECTORY",
}

DOUBLES = [0.1, -2.5, float("nan"), float("inf"), -0.0, 5e-324, 1.0 / 3.0, -float("inf"),
           123456.789012345678, 2.0 ** -40]
INTS = [7, -3, 0, 2 ** 53 + 1, -(2 ** 62), 12, 2 ** 31 - 1, 1]
STRINGS = ["panda_joint1", "a,b", 'say "hi"', "two\nlines", "", "x"]


class Filler:
    def __init__(self, schema, types, variant):
        self.structs = {t["name"]: t for t in schema["types"]}
        self.types = types
        self.variant = variant
        self.k = variant * 3

    def tick(self):
        self.k += 1
        return self.k

    def primitive(self, t):
        k = self.tick()
        if t == "double" or t == "float":
            return DOUBLES[k % len(DOUBLES)]
        if t == "string":
            return STRINGS[k % len(STRINGS)]
        if t == "boolean":
            return k % 2 == 0
        if t == "byte":
            return (k * 37) % 256
        limit = {"int8_t": 7, "int16_t": 15, "int32_t": 31, "int64_t": 63}[t]
        v = INTS[k % len(INTS)]
        return v if -(2 ** limit) <= v < 2 ** limit else k

    def make(self, name):
        s = self.structs[name]
        msg = self.types[name]()
        counts = {}
        # Counts first: every integer field named as a dimension gets a small length.
        dim_names = {d for f in s["fields"] for d in f["dims"] if isinstance(d, str)}
        for i, n in enumerate(sorted(dim_names)):
            counts[n] = 1 + (self.variant + i) % 3
        for f in s["fields"]:
            if f["name"] in counts:
                setattr(msg, f["name"], counts[f["name"]])
                continue
            setattr(msg, f["name"], self.value(f, f["dims"], counts))
        return msg

    def value(self, f, dims, counts):
        if dims:
            n = dims[0] if isinstance(dims[0], int) else counts[dims[0]]
            items = [self.value(f, dims[1:], counts) for _ in range(n)]
            if f["type"] == "byte" and len(dims) == 1:
                return bytes(items)
            return items
        if f["type"] in self.structs:
            return self.make(f["type"])
        return self.primitive(f["type"])


def main(argv):
    out, schema_path = argv[0], argv[1]
    if len(argv) > 2:
        sys.path.insert(0, argv[2])
    import arm_msgs
    schema = json.load(open(schema_path))
    types = {n: getattr(arm_msgs, n) for n in dir(arm_msgs) if n.endswith("_t")}
    events = []
    for variant, prefix in ((0, "arm1"), (1, "arm1"), (2, "arm2")):
        for name, suffix in SUFFIX.items():
            msg = Filler(schema, types, variant).make(name)
            if name == "arm_state_t":
                msg.seq = variant  # the sim-time column follows states by seq
                msg.sim_utime = 1000000 * (variant + 1)
            if hasattr(msg, "state_seq"):
                msg.state_seq = 0
            events.append((prefix + "/" + suffix, msg.encode()))
    with open(out, "wb") as f:
        for i, (channel, data) in enumerate(events):
            c = channel.encode()
            f.write(struct.pack(">Iqqii", 0xEDA1DA01, i, 1700000000000000 + 1000 * i, len(c),
                                len(data)))
            f.write(c)
            f.write(data)
    print(f"{len(events)} events of {len(SUFFIX)} types")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
