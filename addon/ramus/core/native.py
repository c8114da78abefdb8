"""Loads the native module `_ramus` without ever raising: a missing or broken binary becomes a
message for the add-on preferences (what is wrong and what to do)."""
import importlib
import os
import platform
import sys

_module = None
_error = None


def _describe(exc):
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    found = sorted(f for f in os.listdir(here) if f.startswith("_ramus")) if os.path.isdir(here) else []
    lines = [
        "The Ramus native module could not be loaded: %s: %s" % (type(exc).__name__, exc),
        "Python %s on %s %s; module files in %s: %s" % (
            platform.python_version(), platform.system(), platform.machine(), here,
            ", ".join(found) or "none"),
    ]
    if sys.version_info < (3, 10):
        lines.append("What to do: Ramus needs Blender 3.1 or newer (Python 3.10+).")
    elif not found:
        lines.append("What to do: install ramus-addon.zip from a Ramus build (the zip holds "
                     "_ramus.abi3.so), not a copy of the source folder; then restart Blender.")
    else:
        lines.append("What to do: the binary does not match this system (it is built for "
                     "Linux x86-64, glibc 2.36+). Rebuild Ramus here (scripts/build) and install "
                     "the new build/ramus-addon.zip, then restart Blender.")
    return "\n".join(lines)


def load():
    """The `_ramus` module, or None (then `error()` says why)."""
    global _module, _error
    if _module is None and _error is None:
        try:
            package = __package__.rpartition(".")[0]
            _module = importlib.import_module(package + "._ramus")
        except Exception as exc:  # ImportError, OSError (bad ELF), anything the init raises
            _error = _describe(exc)
    return _module


def error():
    """None when the module loaded, otherwise a readable message with what to do."""
    load()
    return _error


def require():
    """The module, or RuntimeError with the readable message."""
    module = load()
    if module is None:
        raise RuntimeError(_error)
    return module
