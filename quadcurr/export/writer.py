"""``export_policy``: one policy → an export directory (ONNX or C, plus ``export.json``),
written whole or not at all, and checked against the policy before it is handed over."""

from __future__ import annotations

import dataclasses
import json
import shutil
import tempfile
from pathlib import Path
from typing import Any, Literal

import numpy as np

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.errors import ConfigError, ExportError
from quadcurr.export import mcu
from quadcurr.export.c_source import render_c
from quadcurr.export.compiled import CompiledPolicy, compile_library
from quadcurr.export.contract import contract_for
from quadcurr.export.onnx_model import OnnxController, build_onnx
from quadcurr.export.parity import max_relative_error, random_flight, relative_rpm_error
from quadcurr.provenance import git_commit
from quadcurr.vehicle import Vehicle

MANIFEST = "export.json"
ONNX_NAME = "quadcurr_policy.onnx"
PARITY_TOLERANCE = {"onnx": 1e-4, "c": 1e-3}  # relative RPM error allowed against load_policy
PARITY_DRONES, PARITY_STEPS = 2000, 5  # 10 000 random inputs, memory carried over 5 steps
MCU_SHARE = 0.75  # of the firmware's 1 ms stabilizer tick a policy step may take (the estimator needs the rest)
MCU_STEPS = 200  # random steps timed on the emulated MCU at export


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
    mcu_share: float = MCU_SHARE,
) -> dict[str, Any]:
    """Write ``policy`` as ``fmt`` into ``out``; the manifest it also writes is returned.

    ``out`` must not exist unless ``overwrite`` (and then only an earlier export or an empty
    directory is replaced). With ``verify`` the export flies 10 000 random inputs next to the
    policy and an :class:`ExportError` stops it beyond the format's tolerance. A C export is
    also run on the emulated STM32F405 when its toolchain is installed (``quadcurr.export.mcu``):
    its cost there goes into the manifest, and an export whose step takes more than
    ``mcu_share`` of the stabilizer's 1 ms tick, or whose RPMs there differ, is refused.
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
        if fmt == "c":
            manifest["mcu"] = _on_the_mcu(policy, staging, Path(staging_name) / "mcu", seed)
            manifest["mcu_limit_share"] = mcu_share
            _check_mcu(manifest["mcu"], mcu_share)
        (staging / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
        if out.exists():
            shutil.rmtree(out)
        staging.rename(out)
    return manifest


def _on_the_mcu(policy: LearnedPolicy, export_dir: Path, work: Path, seed: int) -> dict[str, Any] | None:
    """The export's cost and agreement on the emulated STM32F405; None without its toolchain."""
    toolchain = mcu.Toolchain.find()
    if toolchain is None:
        return None
    build = mcu.build_image(export_dir, work, toolchain)
    states, targets = random_flight(np.random.default_rng(seed), MCU_STEPS)
    program = mcu.Program()
    for state, target in zip(states, targets, strict=True):
        program.step(state, target)  # memory carried from step to step
    answers = mcu.run_program(toolchain, build, program, work)
    policy.reset(1)
    expected = np.array([policy(state, target) for state, target in zip(states, targets, strict=True)])
    return mcu.cost(toolchain, build, answers) | {
        "max_relative_rpm_error": relative_rpm_error(answers.rpm, expected, policy.header.hover_rpm),
        "hard_float": mcu.hard_float(toolchain, build.elf),
    }


def _check_mcu(figures: dict[str, Any] | None, share: float) -> None:
    if figures is None:
        return
    if figures["max_relative_rpm_error"] > PARITY_TOLERANCE["c"] or not figures["hard_float"]:
        raise ExportError(
            f"on the emulated STM32F405 the export differs from the policy by {figures['max_relative_rpm_error']:.2e}"
        )
    if figures["stabilizer_period_share"] > share:
        raise ExportError(
            f"{figures['step_us_at_168mhz']:g} µs per step on the STM32F405 at 168 MHz "
            f"({figures['instructions_per_step_max']:.0f} instructions): more than mcu_share={share:g} of the 1 ms stabilizer tick"
        )


def _check_destination(out: Path, overwrite: bool) -> None:
    if not out.exists():
        return
    if not out.is_dir():
        raise ConfigError("out", f"{out} exists and is not a directory")
    if not overwrite:
        raise ConfigError("out", f"{out} already exists; pass overwrite=true to replace it")
    if any(out.iterdir()) and not (out / MANIFEST).exists():
        raise ConfigError("out", f"{out} is not an earlier export ({MANIFEST} missing): not replacing it")
