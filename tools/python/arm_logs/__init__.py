"""arm_logs: the project's LCM logs in Python (pure Python; numpy arrays where numpy is there).

    import arm_logs
    log = arm_logs.read("run.lcm")
    for d in log.damage_reports(): print(d)
    lyap = log["panda/LYAPUNOV"]
    lyap["@sim_t"], lyap["v"], lyap["q_desired[0]"]

The message types are lcm-gen's Python output for messages/*.lcm (the build writes them to
build/python/arm_msgs). See tools/python/README.md.
"""
from .reader import Damage, Event, InputError, LogReader, describe
from .tables import CHANNEL_TYPES, Log, Table, flatten, load_types, read

__all__ = ["Damage", "Event", "InputError", "LogReader", "describe", "CHANNEL_TYPES", "Log",
           "Table", "flatten", "load_types", "read"]
