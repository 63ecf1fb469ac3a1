"""A kill during a write leaves the previous complete file: every file a run or an evaluation
rewrites goes through quadcurr.atomicfiles. Here a process is killed inside each kind of write
(JSON text, a CSV, an .npz, a checkpoint zip) and the file it was replacing still loads."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from quadcurr.atomicfiles import replacing, write_atomic

# Each writer writes part of its file, says so, and hangs before the write completes.
WRITERS = {
    "progress.json": "tmp.write_text('{\"stages\": [' ); print('inside', flush=True); time.sleep(60)",
    "trials.csv": "open(tmp, 'w').write('trial,success\\n0,'); print('inside', flush=True); time.sleep(60)",
    "trajectories.npz": "open(tmp, 'wb').write(b'PK\\x03\\x04 torn'); print('inside', flush=True); time.sleep(60)",
    "checkpoint.zip": "zipfile.ZipFile(tmp, 'w').writestr('a', 'b' * 100); open(tmp, 'ab').write(b'torn'); print('inside', flush=True); time.sleep(60)",
}


def previous(path: Path) -> None:
    """The complete file that is being replaced."""
    if path.suffix == ".json":
        write_atomic(path, json.dumps({"stages": [1, 2]}))
    elif path.suffix == ".csv":
        with replacing(path) as tmp:
            pd.DataFrame({"trial": [0, 1], "success": [True, False]}).to_csv(tmp, index=False)
    elif path.suffix == ".npz":
        with replacing(path) as tmp:
            np.savez_compressed(tmp, states=np.arange(6.0))
    else:
        with replacing(path) as tmp, zipfile.ZipFile(tmp, "w") as archive:
            archive.writestr("quadcurr.json", json.dumps({"num_timesteps": 4096}))


def loads(path: Path) -> None:
    if path.suffix == ".json":
        assert json.loads(path.read_text()) == {"stages": [1, 2]}
    elif path.suffix == ".csv":
        assert pd.read_csv(path)["trial"].tolist() == [0, 1]
    elif path.suffix == ".npz":
        with np.load(path) as data:
            np.testing.assert_array_equal(data["states"], np.arange(6.0))
    else:
        with zipfile.ZipFile(path) as archive:
            assert json.loads(archive.read("quadcurr.json")) == {"num_timesteps": 4096}


@pytest.mark.parametrize("name", sorted(WRITERS))
def test_a_kill_inside_the_write_leaves_the_previous_file(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    previous(path)
    script = textwrap.dedent(
        f"""
        import sys, time, zipfile
        from pathlib import Path
        from quadcurr.atomicfiles import replacing
        with replacing(Path({str(path)!r})) as tmp:
            {WRITERS[name]}
        """
    )
    writer = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert writer.stdout.readline().strip() == "inside"
    os.kill(writer.pid, signal.SIGKILL)
    writer.wait()
    loads(path)  # the previous file, complete
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != name) == [f".{path.stem}.tmp{path.suffix}"]


def test_a_failed_write_leaves_the_previous_file_and_no_temporary(tmp_path: Path) -> None:
    path = tmp_path / "summary.json"
    previous(path)
    with pytest.raises(RuntimeError), replacing(path) as tmp:
        tmp.write_text("{")
        raise RuntimeError("the writer failed")
    loads(path)
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_the_next_write_replaces_a_temporary_a_kill_left() -> None:
    """What a kill leaves beside the file is overwritten by the next write, not mistaken for it."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "progress.json"
        path.with_name(".progress.tmp.json").write_text("{torn")
        write_atomic(path, json.dumps({"stages": [1, 2]}))
        loads(path)
        assert [p.name for p in Path(folder).iterdir()] == ["progress.json"]


@pytest.mark.parametrize("stop", [signal.SIGUSR2, signal.SIGTERM, signal.SIGINT])
def test_a_stopping_signal_during_a_write_acts_once_the_file_is_complete(tmp_path: Path, stop: int) -> None:
    """SLURM's warning (submitit exits from its handler), a preemption or Ctrl-C arriving while
    a checkpoint zip is being written: the handler runs after the new file has replaced the old,
    not inside the zip writer (whose close would turn its exception into a ValueError)."""

    class Stopped(Exception):
        pass

    def handler(signum: int, frame: object) -> None:
        raise Stopped

    path = tmp_path / "checkpoint.zip"
    previous = signal.signal(stop, handler)
    try:
        with pytest.raises(Stopped), replacing(path) as tmp, zipfile.ZipFile(tmp, "w") as archive:
            with archive.open("data", "w") as handle:
                os.kill(os.getpid(), stop)  # held until the block has written and replaced the file
                handle.write(b"x" * 1000)
            archive.writestr("more", "y")
    finally:
        signal.signal(stop, previous)
    with zipfile.ZipFile(path) as archive:
        assert archive.read("data") == b"x" * 1000 and archive.read("more") == b"y"
    assert [p.name for p in tmp_path.iterdir()] == ["checkpoint.zip"]
