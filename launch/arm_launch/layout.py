"""Where the launcher runs from: the source tree or an installed copy, and where the programs are.

init() is called once by the arm-launch script with its own path, before anything else; the
other modules read the names below through this module (layout.ROOT, layout.INSTALLED).
"""
import os
import re

ROOT = None       # the source tree's top, or the installation's prefix
SHARE = None      # <prefix>/share/lyapunov-arm (installed: the robots and scenarios)
INSTALLED = False
FLAGSHIP = None   # the default scenario
VERSION = "@ARM_PROJECT_VERSION@"


def init(script, version):
    """script: the arm-launch script's absolute path; version: its VERSION (written in at install
    time, else still the "@...@" placeholder)."""
    global ROOT, SHARE, INSTALLED, FLAGSHIP, VERSION
    ROOT = os.path.dirname(os.path.dirname(script))
    # An installed copy (cmake --install): this script is <prefix>/bin/arm-launch, the programs sit
    # beside it and the data under <prefix>/share/lyapunov-arm; else it runs from the source tree.
    SHARE = os.path.join(ROOT, "share", "lyapunov-arm")
    INSTALLED = (os.path.basename(os.path.dirname(script)) == "bin"
                 and os.path.isdir(SHARE))
    FLAGSHIP = os.path.join(SHARE, "scenarios", "hotswap_panda.yaml") if INSTALLED else \
        os.path.join(ROOT, "launch", "scenarios", "hotswap_panda.yaml")
    VERSION = version


def program(build, rel):
    """The path of a program: <prefix>/bin/<name> installed, else <build>/<rel>; a RuntimeError
    if it is not there."""
    if INSTALLED:
        path = os.path.join(ROOT, "bin", os.path.basename(rel))
        if not os.access(path, os.X_OK):
            raise RuntimeError("%s is missing from this installation" % path)
        return path
    path = os.path.join(build, rel)
    if not os.access(path, os.X_OK):
        raise RuntimeError("%s is not built (run tools/build.sh, or pass --build-dir)" % path)
    return path


def project_version():
    """The project's version: written in at install time, else from the top CMakeLists.txt."""
    if not VERSION.startswith("@"):
        return VERSION
    try:
        with open(os.path.join(ROOT, "CMakeLists.txt")) as f:
            m = re.search(r"project\(\S+\s+VERSION\s+(\S+)", f.read())
        return m.group(1) if m else "unknown"
    except OSError:
        return "unknown"
