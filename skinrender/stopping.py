"""Stop requests (Ctrl-C, SIGTERM) for the whole process: recorded from the start of a
command, never lost, honoured at safe points, and never half way through publishing.

A command runs armed (:func:`armed`). The first stop signal is recorded; it also raises
KeyboardInterrupt at once when it lands in skinrender's own code, outside a
:func:`deferred` block (OpenGL work, the walk's frame loop, starting workers). Landing
in a library's code it only is recorded: a library may swallow KeyboardInterrupt
(trimesh's imports catch BaseException) or be running a callback, where Python prints
the exception and drops it. Either way :func:`check` raises at the next safe point, and
:func:`publishing` refuses to put any output in place. A second signal raises at once.
Once an output is being put in place it is finished, and from then on a signal only
raises at a safe point (a later output's publishing), so a command of one output has
either written nothing or all of it.

Light on purpose: the CLI imports it before click, numpy or OpenGL.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)
PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep


class _State:
    armed = 0            # depth of armed() blocks
    previous: dict = {}  # the handlers armed() replaced
    signum = None        # the first stop signal's number, once one came
    deferred = 0         # depth of deferred() blocks
    publishing = 0       # depth of publishing() blocks
    written = False      # some output was put in place
    settled = False      # the exit code is decided: signals are only recorded


_state = _State()


def _handle(signum, frame) -> None:
    first = _state.signum is None
    if first:
        _state.signum = signum
    if _state.publishing or _state.written or _state.settled:
        return
    if first and (_state.deferred or not _in_package(frame)):
        return
    raise KeyboardInterrupt


def _in_package(frame) -> bool:
    return frame is not None and frame.f_code.co_filename.startswith(PACKAGE)


def arm() -> None:
    """Record stop signals from now on, for the rest of the process (the CLI's entry)."""
    if threading.current_thread() is not threading.main_thread():
        return        # signal handlers can only be set there
    if not _state.armed:
        _state.previous = {s: signal.signal(s, _handle) for s in SIGNALS}
        _state.signum, _state.deferred, _state.publishing = None, 0, 0
        _state.written = _state.settled = False
    _state.armed += 1


def disarm() -> None:
    """Undo one :func:`arm`; the last one puts the previous handlers back."""
    if threading.current_thread() is not threading.main_thread() or not _state.armed:
        return
    _state.armed -= 1
    if not _state.armed:
        for s, handler in _state.previous.items():
            signal.signal(s, handler)


@contextlib.contextmanager
def armed():
    """Record stop signals while the block runs (one command), keeping an earlier record."""
    arm()
    try:
        yield
    finally:
        disarm()


def requested() -> bool:
    """Did a stop signal come while armed?"""
    return _state.armed > 0 and _state.signum is not None


def written() -> bool:
    """Was some output put in place?"""
    return _state.written


def check() -> None:
    """A safe point: raise KeyboardInterrupt if a stop was asked for (not while publishing)."""
    if requested() and not _state.publishing:
        raise KeyboardInterrupt


@contextlib.contextmanager
def deferred():
    """While the block runs, a first stop signal is only recorded (for :func:`check`)."""
    _state.deferred += 1
    try:
        yield
    finally:
        _state.deferred -= 1


@contextlib.contextmanager
def publishing():
    """Put an output in place: refused (KeyboardInterrupt) if a stop was asked for; once
    begun, no signal interrupts it. Nests: a sequence of files is one output."""
    check()
    _state.publishing += 1
    try:
        yield
    finally:
        _state.publishing -= 1


def settle() -> None:
    """The command's exit code is decided: from now on stop signals are only recorded."""
    if _state.armed:
        _state.settled = True


def mark_written() -> None:
    """An output is in place: from now on stop signals are only recorded."""
    if _state.armed:
        _state.written = True


def hold_for_exit() -> None:
    """The process is about to exit with its code: block the stop signals, so that one
    that comes while Python shuts down (which puts the default handlers back) cannot
    turn that code into a death by the signal."""
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)


@contextlib.contextmanager
def signals_held():
    """Block the stop signals in this thread; pending ones arrive when the block ends.

    Processes started inside inherit the blocked mask, so that a signal cannot reach
    them before they set their own handling (see :mod:`.parallel`).
    """
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, SIGNALS)
