"""Helpers of the command line's error handling (:func:`vscdyn.cli.main`): option types,
one-line warnings, the message of an operating-system error, and the program's exit."""

from __future__ import annotations

import argparse
import sys


def positive_int(text: str) -> int:
    """argparse type of ``--workers``: a positive integer."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive integer")
    return n


def one_line_warnings(command: str):
    """Warnings print as one line, ``vscdyn CMD: warning: message`` (no source line);
    returns the previous ``warnings.showwarning`` to restore."""
    import warnings

    def show(message, category, filename, lineno, file=None, line=None):  # noqa: ARG001
        print(f"vscdyn {command}: warning: {message}", file=file or sys.stderr)

    old = warnings.showwarning
    warnings.showwarning = show
    return old


def io_message(exc: OSError) -> str:
    name = exc.filename if exc.filename is not None else ""
    what = exc.strerror or str(exc)
    hint = {"FileNotFoundError": "check the path",
            "IsADirectoryError": "give a file, not a directory",
            "NotADirectoryError": "a part of the path is a file, not a folder",
            "PermissionError": "check the permissions or choose another path"}.get(
                type(exc).__name__, "check the path")
    return f"{name}: {what}; {hint}" if name else f"{what}; {hint}"


def end_process(code: int) -> None:
    """End the ``vscdyn`` program with exit code ``code`` without the interpreter's teardown
    of every module and object (numba's loaded machine code, matplotlib, the results), which
    only frees memory the operating system takes back anyway and costs a noticeable part of
    a short command's time. Before that, what a normal exit does that matters is done: the
    ``atexit`` handlers (multiprocessing's, the library's) and the flush of stdout and stderr.
    With a thread still running that is not a daemon, the normal exit (which waits for it)."""
    import atexit
    import os
    import threading

    if any(t is not threading.main_thread() and not t.daemon and t.is_alive()
           for t in threading.enumerate()):
        sys.exit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # closed, or a reader gone: nothing more to say
            if code == 0 and stream is sys.stdout:
                code = 141
    os._exit(code)
