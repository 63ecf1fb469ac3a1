"""The exported C controller compiled with the system compiler and driven from Python: the
parity checks and ``quadcurr evaluate controller=exported`` fly this, not a re-implementation.
"""

from __future__ import annotations

import ctypes
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from quadcurr.configtools import build
from quadcurr.controllers.inputs import as_batch, batch_targets
from quadcurr.errors import ExportError, PolicyLoadError
from quadcurr.export.c_source import HEADER_NAME, SOURCE_NAME
from quadcurr.vehicle import Vehicle

CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-O2")
HARNESS = Path(__file__).resolve().parent / "harness.c"
LIBRARY_NAME = "libquadcurr_policy.so"


def c_compiler() -> str:
    """``$CC``, else ``cc`` or ``gcc`` on the PATH."""
    found = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not found:
        raise ExportError("no C compiler found: install gcc (Debian: build-essential) or set CC")
    return found


def compile_c(sources: list[Path], output: Path, include: Path, extra: tuple[str, ...] = ()) -> None:
    """``cc -std=c99 -Wall -Wextra -Werror -O2``: a warning is an error, reported in one line."""
    command = [c_compiler(), *CFLAGS, *extra, "-I", str(include), *map(str, sources), "-o", str(output), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        lines = result.stderr.strip().splitlines() or ["(no output)"]
        first = next((line for line in lines if "error" in line), lines[0])
        raise ExportError(f"compiling {sources[0].name} failed: {first}")


def compile_library(export_dir: Path, output_dir: Path) -> Path:
    """The export in ``export_dir`` plus the batch harness as a shared library in ``output_dir``."""
    for name in (HEADER_NAME, SOURCE_NAME):
        if not (export_dir / name).is_file():
            raise PolicyLoadError(f"{export_dir} holds no exported C controller ({name} missing): run quadcurr export format=c")
    library = output_dir / LIBRARY_NAME
    compile_c([export_dir / SOURCE_NAME, HARNESS], library, export_dir, ("-shared", "-fPIC"))
    return library


class CompiledPolicy:
    """The compiled C controller as a :class:`~quadcurr.controllers.Controller`: float32
    inside, RPMs as float64 out, one C memory struct per drone."""

    name = "exported"

    def __init__(self, library: Path, keep_alive: Any = None) -> None:
        self._library = Path(library)
        self._keep_alive = keep_alive  # the temporary directory holding the library, if ours
        lib = ctypes.CDLL(str(self._library))
        floats = np.ctypeslib.ndpointer(np.float32, flags="C_CONTIGUOUS")
        lib.quadcurr_batch_reset.argtypes = [floats, ctypes.c_int]
        lib.quadcurr_batch_step.argtypes = [floats, ctypes.c_int, floats, floats, floats]
        lib.quadcurr_batch_memory_floats.restype = ctypes.c_int
        self._lib = lib
        self._memory_floats = lib.quadcurr_batch_memory_floats()  # the C state struct, every part used or not
        self._memory = np.zeros((0, self._memory_floats), np.float32)

    def reset(self, n: int) -> None:
        self._memory = np.zeros((n, self._memory_floats), np.float32)
        self._lib.quadcurr_batch_reset(self._memory, n)

    def __call__(self, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
        batch, single = as_batch(states, 12, "state")
        target_batch = batch_targets(targets, len(batch))
        if len(self._memory) != len(batch):
            self.reset(len(batch))
        rpm = np.zeros((len(batch), 4), np.float32)
        self._lib.quadcurr_batch_step(
            self._memory,
            len(batch),
            np.ascontiguousarray(batch, np.float32),
            np.ascontiguousarray(target_batch, np.float32),
            rpm,
        )
        rpm64 = rpm.astype(np.float64)
        return rpm64[0] if single else rpm64

    def __getstate__(self) -> dict[str, Any]:
        """Worker processes load the same library file; the process that compiled it owns it."""
        return {"library": str(self._library)}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(Path(state["library"]))


def exported_vehicle(export_dir: str | Path) -> Vehicle | None:
    """The vehicle an export directory's manifest says its controller was exported for (None
    for an export from before manifests held it, or no manifest)."""
    manifest = Path(export_dir) / "export.json"
    if not manifest.is_file():
        return None
    values = json.loads(manifest.read_text()).get("vehicle")
    return None if values is None else build(Vehicle, values, f"{manifest}:vehicle")


def load_exported(export_dir: str | Path) -> CompiledPolicy:
    """Compile the C controller exported to ``export_dir`` into a private temporary directory
    (removed with the returned object) and load it."""
    export_dir = Path(export_dir)
    if not export_dir.is_dir():
        raise PolicyLoadError(f"no export directory at {export_dir}")
    workspace = tempfile.TemporaryDirectory(prefix="quadcurr-compiled-")
    library = compile_library(export_dir, Path(workspace.name))
    return CompiledPolicy(library, keep_alive=workspace)
