"""How an `sbot-drake` command stops on SIGINT (Ctrl-C) or SIGTERM: it says so and exits
with 128 + the signal's number (130, 143), as a shell reports a process killed by it.

SIGTERM is what a batch system, a cluster's scheduler or the end of a session sends. By
default Python dies of it silently: no line in the log, no worker stopped in order. Here it
raises `Terminated`, a KeyboardInterrupt, so it takes Ctrl-C's path: `parallel` stops its
workers, each command's own `except KeyboardInterrupt` (the evolutions: "the generation in
progress is lost, continue with --resume") and otherwise `cli.main` print what happened.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager


class Terminated(KeyboardInterrupt):
    """Raised in the main thread when the process receives SIGTERM (inside `sigterm_interrupts`)."""


def _raise_terminated(signum, frame):
    raise Terminated("SIGTERM")


@contextmanager
def sigterm_interrupts():
    """Within the block, SIGTERM raises `Terminated`; before and after it, the previous
    handler. Outside the main thread (where Python lets no one install handlers) a no-op."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def signal_name(stop: KeyboardInterrupt) -> str:
    """'SIGTERM' for `Terminated`, 'SIGINT' for any other KeyboardInterrupt (Ctrl-C)."""
    return "SIGTERM" if isinstance(stop, Terminated) else "SIGINT"


def exit_status(stop: KeyboardInterrupt) -> int:
    """128 + the signal's number: 143 for SIGTERM, 130 for SIGINT."""
    return 128 + signal.Signals[signal_name(stop)].value


def evolution_stopped(stop: KeyboardInterrupt, out) -> str:
    """The line an evolution prints when stopped during a generation (GA and CMA-ES alike:
    both checkpoint after every finished generation)."""
    return (f"stopped by {signal_name(stop)} during a generation, which is lost; the checkpoints in {out} are those "
            "of the last finished generation; continue with --resume")
