"""Ctrl-C during learning: the first asks the stage to stop at the next rollout boundary,
after a checkpoint from which a resume continues exactly (``training/resume_state.py``);
a second stops at once, and the resume goes on from the last periodic checkpoint."""

from __future__ import annotations

import signal
import sys
import threading
from types import FrameType, TracebackType
from typing import Any


class StopAtBoundary:
    """A context that turns the first SIGINT into :attr:`requested` (in the main thread; a
    process that ignores SIGINT, like a background job, keeps ignoring it)."""

    def __init__(self) -> None:
        self.requested = False
        self._previous: Any = None

    def __enter__(self) -> StopAtBoundary:
        if threading.current_thread() is threading.main_thread():
            previous = signal.getsignal(signal.SIGINT)
            if previous is not signal.SIG_IGN:
                self._previous = previous
                signal.signal(signal.SIGINT, self._first_interrupt)
        return self

    def _first_interrupt(self, signum: int, frame: FrameType | None) -> None:
        self.requested = True
        signal.signal(signal.SIGINT, signal.default_int_handler)
        print("\ninterrupt: stopping after the next update, with a checkpoint (Ctrl-C again: at once)", file=sys.stderr)

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None, tb: TracebackType | None) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = None
