"""``export_policy``: one policy → an export directory (ONNX or C, plus ``export.json``),
written whole or not at all, and checked against the policy before it is handed over."""

from __future__ import annotations

import dataclasses
import json
import shutil
import tempfile
from pathlib import Path
from typing import Any, Literal

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.errors import ConfigError, ExportError
from quadcurr.export.c_source import render_c
from quadcurr.export.compiled import CompiledPolicy, compile_library
from quadcurr.export.contract import contract_for
from quadcurr.export.onnx_model import OnnxController, build_onnx
from quadcurr.export.parity import max_relative_error
from quadcurr.provenance import git_commit
from quadcurr.vehicle import Vehicle

MANIFEST = "export.json"
ONNX_NAME = "quadcurr_policy.onnx"
PARITY_TOLERANCE = {"onnx": 1e-4, "c": 1e-3}  # relative RPM error allowed against load_policy
PARITY_DRONES, PARITY_STEPS = 2000, 5  # 10 000 random inputs, memory carried over 5 steps


def export_policy(
    policy: LearnedPolicy,
    source: str,
    vehicle: Vehicle,
    control_hz: int,
    fmt: Literal["onnx", "c"],
    out: Path,
    overwrite: bool = False,
    verify: bool = True,
    seed: int = 0,
) -> dict[str, Any]:
    """Write ``policy`` as ``fmt`` into ``out``; the manifest it also writes is returned.

    ``out`` must not exist unless ``overwrite`` (and then only an earlier export or an empty
    directory is replaced). With ``verify`` the export flies 10 000 random inputs next to the
    policy and an :class:`ExportError` stops it beyond the format's tolerance.
    """
    if fmt not in PARITY_TOLERANCE:
        raise ConfigError("format", f"must be onnx or c, got {fmt!r}")
    _check_destination(out, overwrite)
    contract = contract_for(policy, vehicle, control_hz)
    manifest: dict[str, Any] = {
        "format": fmt,
        "policy": source,
        "commit": git_commit(),
        "contract": contract.as_json(),
        "metadata": contract.metadata(),
        "vehicle": dataclasses.asdict(vehicle),  # what `quadcurr evaluate controller=exported` flies it on
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".{out.name}-", dir=out.parent) as staging_name:
        staging = Path(staging_name) / "export"
        staging.mkdir()
        if fmt == "onnx":
            model = build_onnx(policy, contract)
            (staging / ONNX_NAME).write_bytes(model.SerializeToString())
            exported = OnnxController(model)
            files = [ONNX_NAME]
        else:
            files = []
            for name, text in render_c(policy, contract, manifest["commit"]).items():
                (staging / name).write_text(text)
                files.append(name)
            build = Path(staging_name) / "build"
            build.mkdir()
            exported = CompiledPolicy(compile_library(staging, build)) if verify else None
        manifest["files"] = files
        if verify:
            worst = max_relative_error(policy, exported, exported.reset, PARITY_DRONES, PARITY_STEPS, seed)
            manifest["parity"] = {"inputs": PARITY_DRONES * PARITY_STEPS, "max_relative_rpm_error": worst, "seed": seed}
            if worst > PARITY_TOLERANCE[fmt]:
                raise ExportError(
                    f"the {fmt} export differs from the policy by {worst:.2e} (relative RPM), beyond {PARITY_TOLERANCE[fmt]:g}"
                )
        (staging / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
        if out.exists():
            shutil.rmtree(out)
        staging.rename(out)
    return manifest


def _check_destination(out: Path, overwrite: bool) -> None:
    if not out.exists():
        return
    if not out.is_dir():
        raise ConfigError("out", f"{out} exists and is not a directory")
    if not overwrite:
        raise ConfigError("out", f"{out} already exists; pass overwrite=true to replace it")
    if any(out.iterdir()) and not (out / MANIFEST).exists():
        raise ConfigError("out", f"{out} is not an earlier export ({MANIFEST} missing): not replacing it")
