"""Project logs as per-channel tables, decoded with the lcm-gen --python types (arm_msgs).

    import arm_logs
    log = arm_logs.read("run.lcm")          # damage as armlog reports it: log.damage
    v = log["panda/LYAPUNOV"]["v"]          # a numpy array (a list without numpy)
    e0 = log["panda/LYAPUNOV"]["q_desired[0]"]

Columns are named as armlog csv names them: "@log_utime" (log time [us]), "@t" (log time [s]
from the first event), "@sim_t" (the arm's sim time [s], see sim_t below), "@event", then every
field, arrays and nested structs flattened ("q[0]", "knots[1].q[0]"). A column a message lacks
(a shorter array) is NaN for numbers, None otherwise.
"""
import importlib
import os
import struct
import sys

from .reader import LogReader

try:
    import numpy as _np
except ImportError:  # numpy is optional: columns are then lists
    _np = None

# Which type each channel carries, by its last component (the bus contract; armlog's
# message_types.cpp has the same list). A payload of another type there is malformed.
CHANNEL_TYPES = {
    "ARM_STATE": "arm_state_t", "ARM_COMMAND": "arm_command_t",
    "ARM_REFERENCE": "reference_trajectory_t", "ARM_OBJECTIVE": "task_objective_t",
    "CONTROLLER_SELECT": "controller_select_t", "CONTROLLER_STATUS": "controller_status_t",
    "LYAPUNOV": "lyapunov_report_t", "ARM_STALL": "stall_event_t",
    "PLANNER_REQUEST": "planner_request_t", "PLAN_STATUS": "plan_status_t",
    "SIM_CONTROL": "sim_control_t", "REFUSAL": "refusal_t", "SUPERVISOR": "supervisor_event_t",
    "PARAMETER_ESTIMATE": "parameter_estimate_t", "PLANT_PAYLOAD": "plant_payload_t",
    "PROVENANCE": "provenance_t", "ARM_DIRECTORY": "arm_directory_t",
}


def _here_build_python():
    # <repo>/tools/python/arm_logs -> <repo>/build/python (where the build writes arm_msgs)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__)))))
    return os.path.join(root, "build", "python")


def load_types():
    """The arm_msgs package lcm-gen wrote: on sys.path, in $ARM_MSGS_PYTHON, or in build/python
    of this tree. Returns {type name: class}."""
    try:
        pkg = importlib.import_module("arm_msgs")
    except ImportError:
        for d in (os.environ.get("ARM_MSGS_PYTHON"), _here_build_python()):
            if d and os.path.isdir(os.path.join(d, "arm_msgs")):
                sys.path.insert(0, d)
                break
        try:
            pkg = importlib.import_module("arm_msgs")
        except ImportError:
            raise ImportError("the generated arm_msgs Python types are missing: build the project "
                              "(tools/build.sh writes build/python/arm_msgs) or set "
                              "ARM_MSGS_PYTHON to the directory holding arm_msgs") from None
    return {n: getattr(pkg, n) for n in dir(pkg) if n.endswith("_t") and
            hasattr(getattr(pkg, n), "_get_packed_fingerprint")}


def _is_lcm(x):
    return hasattr(x, "__slots__") and hasattr(x, "_get_packed_fingerprint")


def flatten(msg, prefix=""):
    """[(path, value)] of a decoded message in field order, as armlog csv's columns."""
    out = []

    def walk(path, v):
        if _is_lcm(v):
            for f in v.__slots__:
                walk(f"{path}.{f}" if path else f, getattr(v, f))
        elif isinstance(v, (list, tuple)):
            for i, x in enumerate(v):
                walk(f"{path}[{i}]", x)
        elif isinstance(v, (bytes, bytearray)):  # byte arrays
            for i, x in enumerate(v):
                out.append((f"{path}[{i}]", x))
        else:
            out.append((path, v))

    for f in msg.__slots__:
        walk(prefix + f, getattr(msg, f))
    return out


class Table:
    """One channel: .messages (decoded, in log order), .columns (names), table[name] (array)."""

    def __init__(self, channel, type_name):
        self.channel = channel
        self.type_name = type_name
        self.messages = []
        self._rows = []  # dict path -> value per message
        self._cols = {}  # ordered set of column names
        self._arrays = {}

    def _add(self, pseudo, msg):
        row = dict(pseudo)
        row.update(flatten(msg))
        for k in row:
            self._cols.setdefault(k, None)
        self._rows.append(row)
        self.messages.append(msg)
        self._arrays.clear()

    @property
    def columns(self):
        return list(self._cols)

    def __len__(self):
        return len(self._rows)

    def __contains__(self, name):
        return name in self._cols

    def __getitem__(self, name):
        if name not in self._cols:
            raise KeyError(f"{self.channel} ({self.type_name}) has no column '{name}'; "
                           f"it has: {', '.join(self._cols)}")
        if name not in self._arrays:
            values = [r.get(name) for r in self._rows]
            self._arrays[name] = _column(values)
        return self._arrays[name]

    def __repr__(self):
        return f"Table({self.channel!r}, {self.type_name}, {len(self)} rows, {len(self._cols)} columns)"


def _column(values):
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        kind = "bool"
    elif present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        kind = "int"
    elif present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        kind = "float"
    else:
        kind = "object"
    missing = len(present) != len(values)
    if kind == "float" or (kind == "int" and missing):
        if kind == "int" and any(abs(v) > 2**53 for v in present):
            kind = "object"  # large ints (random sender ids) would not survive a float
        else:
            values = [float("nan") if v is None else float(v) for v in values]
            kind = "float"
    if _np is None:
        return values
    if kind == "int":
        return _np.array(values, dtype=_np.int64)
    if kind == "float":
        return _np.array(values, dtype=_np.float64)
    if kind == "bool" and not missing:
        return _np.array(values, dtype=bool)
    a = _np.empty(len(values), dtype=object)
    a[:] = values
    return a


class Malformed:
    """Messages on a channel that are not the type it carries or do not decode."""

    def __init__(self):
        self.count = 0
        self.first_event = -1
        self.first_offset = 0
        self.first_problem = ""


class Log:
    """A read log: .tables {channel: Table}, .damage [Damage], .malformed {channel: Malformed},
    .unknown {channel: count} (types this tree does not define), .path."""

    def __init__(self, path):
        self.path = path
        self.tables = {}
        self.damage = []
        self.malformed = {}
        self.unknown = {}

    def __getitem__(self, channel):
        try:
            return self.tables[channel]
        except KeyError:
            raise KeyError(f"no decoded message on '{channel}' in '{self.path}'; it has: "
                           f"{', '.join(self.tables)}") from None

    @property
    def channels(self):
        return list(self.tables)

    def provenance(self):
        """What ran, as the log's writer recorded it first: the decoded provenance_t messages
        (scenario, robot file, build; messages/provenance_t.lcm) of every <prefix>/PROVENANCE
        channel, in log order; [] for a log written without them (an older build, a bare
        arm-logger)."""
        out = []
        for channel, table in self.tables.items():
            if channel.rsplit("/", 1)[-1] == "PROVENANCE":
                out.extend(table.messages)
        return out

    def damage_reports(self):
        """armlog's lines for the damage, without its 'armlog: ' prefix."""
        return [d.describe(self.path) for d in self.damage]


def _normalize(msg):
    """lcm-gen 1.3.1's Python decodes a boolean array as a map object (an iterator, readable
    once): make it a list, in nested structs too."""
    for f in msg.__slots__:
        v = getattr(msg, f)
        if isinstance(v, map):
            v = list(v)
            setattr(msg, f, v)
        if _is_lcm(v):
            _normalize(v)
        elif isinstance(v, list):
            for x in v:
                if _is_lcm(x):
                    _normalize(x)


def _decode(cls, data):
    """The message, or raise ValueError: a wrong fingerprint, a short payload or extra bytes
    (the exact length armlog requires)."""
    import io
    buf = io.BytesIO(data)
    try:
        msg = cls.decode(buf)
    except (struct.error, ValueError, IndexError, UnicodeDecodeError) as e:
        raise ValueError(f"does not decode as {cls.__name__}: {e or 'short payload'}") from None
    _normalize(msg)
    if buf.tell() != len(data):
        raise ValueError(f"does not decode as {cls.__name__}: {len(data) - buf.tell()} bytes "
                         "follow the message")
    return msg


# Earlier message versions the current types read (messages/include/arm/messages/
# legacy_fingerprints.hpp, which armlog's reader applies): old fingerprint -> (current type,
# zero bytes to append: the counts of empty arrays appended at the end).
LEGACY = {
    bytes.fromhex("c410b9cecb71a3a3"): ("lyapunov_report_t", 0),  # seed_reference -> citation
    bytes.fromhex("ab5886543cbc681a"): ("arm_state_t", 4),        # num_contacts, contacts[]
}


def _upgrade(data, types):
    """The payload with an earlier version's fingerprint as the current version's bytes."""
    old = LEGACY.get(bytes(data[:8])) if len(data) >= 8 else None
    if old is None or old[0] not in types:
        return data
    name, zeros = old
    return types[name]._get_packed_fingerprint() + bytes(data[8:]) + bytes(zeros)


def read(path, skip_damaged=False, channels=None):
    """Reads a whole log into per-channel tables. channels: a regex (whole name) or None."""
    import re
    types = load_types()
    by_fp = {cls._get_packed_fingerprint(): cls for cls in types.values()}
    want = re.compile(channels) if channels else None
    log = Log(path)
    reader = LogReader(path, skip_damaged)
    first = None
    newest = {}   # prefix -> newest state's sim_utime
    by_seq = {}   # prefix -> {state seq: sim_utime}
    for e in reader:
        if first is None:
            first = e.timestamp
        suffix = e.channel.rsplit("/", 1)[-1]
        prefix = e.channel.rsplit("/", 1)[0] if "/" in e.channel else ""
        expected = CHANNEL_TYPES.get(suffix)
        e.data = _upgrade(e.data, types)
        cls = by_fp.get(bytes(e.data[:8])) if len(e.data) >= 8 else None
        problem = ""
        msg = None
        if expected is not None and (cls is None or cls.__name__ != expected):
            problem = f"not a {expected} (type fingerprint)"
        elif cls is not None:
            try:
                msg = _decode(cls, e.data)
            except ValueError as x:
                problem = str(x)
        own_sim = None
        if msg is not None and cls.__name__ == "arm_state_t":
            newest[prefix] = msg.sim_utime
            seqs = by_seq.setdefault(prefix, {})
            seqs[msg.seq] = msg.sim_utime
            if len(seqs) > 256:  # as armlog: the latest states per arm
                seqs.pop(next(iter(seqs)))
            own_sim = msg.sim_utime
        if want is not None and not want.fullmatch(e.channel):
            continue
        if problem:
            m = log.malformed.setdefault(e.channel, Malformed())
            if m.count == 0:
                m.first_event, m.first_offset, m.first_problem = e.index, e.offset, problem
            m.count += 1
            continue
        if msg is None:
            log.unknown[e.channel] = log.unknown.get(e.channel, 0) + 1
            continue
        sim = own_sim
        if sim is None:
            seq = getattr(msg, "state_seq", None)
            sim = by_seq.get(prefix, {}).get(seq) if isinstance(seq, int) else None
            if sim is None:
                sim = newest.get(prefix)
        t = log.tables.get(e.channel)
        if t is None:
            t = log.tables[e.channel] = Table(e.channel, cls.__name__)
        t._add([("@log_utime", e.timestamp), ("@sim_t", None if sim is None else sim / 1e6),
                ("@t", (e.timestamp - first) / 1e6), ("@event", e.number)], msg)
    log.damage = reader.damage
    return log
