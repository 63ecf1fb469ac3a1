"""Files replaced in one step: written beside their destination, then renamed over it, so a kill
during a write leaves the previous complete file (or none), never a torn one. Checkpoints,
``progress.json``, ``summary.json``, study files and evaluation outputs are all written so."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def replacing(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix, for writers that infer the format from
    it) that replaces ``path`` once the block has written it; removed if the block fails."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_atomic(path: Path, text: str) -> None:
    """Replace ``path`` with ``text`` in one step."""
    with replacing(path) as tmp:
        tmp.write_text(text)
