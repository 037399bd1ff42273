"""Run skinrender with a fault at an exact moment (for the interruption and memory tests).

    python tests/fault_at.py WHEN FAULT skinrender-arguments...

WHEN is ``import:MODULE`` (as MODULE is first imported, whoever imports it: the fault
lands inside that import statement), ``before:MODULE:NAME`` or ``after:MODULE:NAME``
(around the first call of a function looked up at call time, such as ``os:replace``,
``multiprocessing.process:BaseProcess.start`` or ``PIL.Image:Image.save``).
FAULT is a stop signal to this process, ``INT`` or ``TERM``, or to its process group
(as a terminal's Ctrl-C), ``INT@group`` or ``TERM@group``; or an exception raised
there, ``MemoryError`` or ``GLOutOfMemory`` (OpenGL's GL_OUT_OF_MEMORY).
If the moment never comes, the last line of stderr says ``fault_at: never came``.
"""

from __future__ import annotations

import atexit
import importlib
import os
import runpy
import signal
import sys


class Fault:
    def __init__(self, text: str):
        self.text, self.done = text, False

    def strike(self) -> None:
        if self.done:
            return
        self.done = True
        if self.text == "MemoryError":
            raise MemoryError()
        if self.text == "GLOutOfMemory":
            from OpenGL.error import GLError

            raise GLError(err=0x0505, result=None, description=b"out of memory")
        name, _, who = self.text.partition("@")
        signum = getattr(signal, f"SIG{name}")
        if who == "group":
            os.killpg(0, signum)
        else:
            os.kill(os.getpid(), signum)

    def report(self) -> None:
        if not self.done:
            sys.stderr.write("fault_at: never came\n")


class OnImport:
    """A meta path finder that finds nothing, but strikes as ``module`` is looked up."""

    def __init__(self, module: str, fault: Fault):
        self.module, self.fault = module, fault

    def find_spec(self, name, path=None, target=None):
        if name == self.module:
            self.fault.strike()
        return None


def around_call(when: str, module: str, name: str, fault: Fault) -> None:
    owner = importlib.import_module(module)
    *path, attribute = name.split(".")
    for part in path:
        owner = getattr(owner, part)
    original = getattr(owner, attribute)

    def wrapped(*args, **kwargs):
        if when == "before":
            fault.strike()
        result = original(*args, **kwargs)
        if when == "after":
            fault.strike()
        return result

    setattr(owner, attribute, wrapped)


def main() -> None:
    when, text, *arguments = sys.argv[1:]
    fault = Fault(text)
    atexit.register(fault.report)
    kind, _, what = when.partition(":")
    if kind == "import":
        if what in sys.modules:
            raise SystemExit(f"fault_at: {what} is imported already")
        sys.meta_path.insert(0, OnImport(what, fault))
    else:
        around_call(kind, *what.split(":"), fault)
    sys.argv = ["skinrender", *arguments]
    runpy.run_module("skinrender", run_name="__main__", alter_sys=True)   # python -m


if __name__ == "__main__":
    main()
