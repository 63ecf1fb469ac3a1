"""Files replaced in one step: written beside their destination, then renamed over it, so a kill
during a write leaves the previous complete file (or none), never a torn one. Checkpoints,
``progress.json``, ``summary.json``, study files and evaluation outputs are all written so.

The signals that stop a run (Ctrl-C, SIGTERM, SLURM's warning SIGUSR2) are held while a file is
written and delivered right after: a handler that raises (KeyboardInterrupt, submitit's exit
after it requeues a job) inside a zip writer's close would leave the archive with an open
handle, and the zip's own close would then replace that exception with a ValueError.
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

STOPPING_SIGNALS = {signal.SIGINT, signal.SIGTERM, signal.SIGUSR2}


@contextmanager
def signals_held() -> Iterator[None]:
    """Hold the stopping signals for the block and deliver them, once each, after it. Python
    runs signal handlers in the main thread only (and only it may change them), so elsewhere
    there is nothing to hold. The handlers, not a signal mask: a process-directed signal
    masked in the main thread is still taken by any other thread (PyTorch's, MLflow's)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def hold(signum: int, frame: object) -> None:
        pending.append(signum)

    previous = {stop: signal.getsignal(stop) for stop in STOPPING_SIGNALS}
    held = [stop for stop, handler in previous.items() if handler is not None]  # None: set outside Python
    for stop in held:
        signal.signal(stop, hold)
    try:
        yield
    finally:
        for stop in held:
            signal.signal(stop, previous[stop])
        for stop in dict.fromkeys(pending):
            signal.raise_signal(stop)


@contextmanager
def replacing(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix, for writers that infer the format from
    it) that replaces ``path`` once the block has written it; removed if the block fails. The
    stopping signals wait until it is done (module docstring)."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    with signals_held():
        try:
            yield tmp
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)


def write_atomic(path: Path, text: str) -> None:
    """Replace ``path`` with ``text`` in one step."""
    with replacing(path) as tmp:
        tmp.write_text(text)
