"""The launcher's code, run by launch/arm-launch (whose docstring describes the modes).

    layout.py       source tree or installed copy; where the programs are; the version
    cli.py          the options, their checks and what they imply
    main.py         main(): scenario check, mode, log path, the run, the summary
    processes.py    a started program (Child), signals (Stop), start banners, the ordered stop
    memq.py         --memq: arm-sim, one process over memq://
    netns.py        a network namespace with multicast on its loopback; the ip helper
    netns_mode.py   --netns: separate processes over udpm://, and --relay, --hosts, --arms on it
    relay.py        --relay: arm-relay between the plant's and the controller's namespaces
    hosts.py        --hosts: a namespace per host, joined by a bridge
    arms.py         --arms: the arms' channel prefixes and their own set points
    summary.py      the run mode for the provenance; arm-scenario report (per arm) and exit status

Only the Python 3 standard library.
"""
