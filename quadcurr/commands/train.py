"""``quadcurr train curriculum=<name>``: not built yet (the curriculum issue)."""

from __future__ import annotations

import sys


def main() -> None:
    print("quadcurr train: curriculum training is not implemented yet", file=sys.stderr)
    raise SystemExit(3)
