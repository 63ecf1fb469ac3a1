"""``python kill_inside.py <checkpoint|spec_check> <n> <quadcurr args...>``: runs quadcurr and
SIGKILLs itself inside its n-th checkpoint write (the temporary file half written) or inside
its n-th spec check (its flights flown, its result not yet used): how the resume tests kill a
training at the moments a signal from outside would hit only by chance."""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable
from typing import Any

from quadcurr.cli import main
from quadcurr.training import stage
from quadcurr.training.resume_state import ResumeState


def killed_at_call(function: Callable[..., Any], n: int, before: bool) -> Callable[..., Any]:
    calls = 0

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        nonlocal calls
        calls += 1
        if calls == n and before:
            os.kill(os.getpid(), signal.SIGKILL)
        result = function(*args, **kwargs)
        if calls == n:
            os.kill(os.getpid(), signal.SIGKILL)
        return result

    return wrapper


if __name__ == "__main__":
    where, n, args = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    if where == "checkpoint":  # the learner's members are in the temporary zip, the run's state not yet
        ResumeState.write = killed_at_call(ResumeState.write, n, before=True)  # type: ignore[method-assign]
    elif where == "spec_check":
        stage.spec_check = killed_at_call(stage.spec_check, n, before=False)
    else:
        raise SystemExit(f"unknown place {where!r}")
    main(args)
