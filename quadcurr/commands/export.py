"""``quadcurr export [policy=...] [observers={...}] format=c|onnx [out=DIR] [overwrite=true]``."""

from __future__ import annotations

import json
from pathlib import Path

import hydra
from omegaconf import DictConfig

from quadcurr.commands.common import CONFIG_PATH, run_reporting_errors

EXPORT_KEYS = {"vehicle", "sim", "policy", "observers", "format", "out", "overwrite", "verify", "seed", "mcu_share"}


def _export(cfg: DictConfig) -> dict:
    from quadcurr.config import resolve_vehicle
    from quadcurr.configtools import build, reject_unknown
    from quadcurr.controllers.loading import load_policy
    from quadcurr.errors import ConfigError, PolicyLoadError
    from quadcurr.export.mcu import PACKAGES
    from quadcurr.export.writer import export_policy
    from quadcurr.sim.base import SimSettings
    from quadcurr.task.observers import ObserverSettings

    reject_unknown(cfg, EXPORT_KEYS, "")
    for key in ("overwrite", "verify"):
        if not isinstance(cfg[key], bool):
            raise ConfigError(key, f"must be true or false, got {cfg[key]!r}")
    if not isinstance(cfg.seed, int):
        raise ConfigError("seed", f"must be an integer, got {cfg.seed!r}")
    if isinstance(cfg.mcu_share, bool) or not isinstance(cfg.mcu_share, (int, float)) or not 0 < cfg.mcu_share <= 1:
        raise ConfigError("mcu_share", f"must be a share of the stabilizer tick in (0, 1], got {cfg.mcu_share!r}")
    sim = build(SimSettings, cfg.sim, "sim")
    observers = None if cfg.observers is None else build(ObserverSettings, cfg.observers, "observers")
    policy = load_policy(cfg.policy)
    vehicle = resolve_vehicle(cfg.get("vehicle"), policy.vehicle, has_policy=True)
    if policy.vehicle is not None and vehicle != policy.vehicle:
        raise ConfigError(
            "vehicle",
            f"the policy was trained on vehicle {policy.vehicle.name}; its RPMs mean that vehicle's thrust curve "
            f"(drop vehicle= to export for it)",
        )
    if observers is not None:  # what evaluate observers= flies
        try:
            policy = policy.with_correction(observers, vehicle, 1.0 / sim.control_hz)
        except PolicyLoadError as exc:
            raise ConfigError("observers", str(exc)) from None
    out = Path(str(cfg.out))
    manifest = export_policy(
        policy,
        str(cfg.policy or "shipped"),
        vehicle,
        sim.control_hz,
        cfg.format,
        out,
        cfg.overwrite,
        cfg.verify,
        cfg.seed,
        float(cfg.mcu_share),
    )
    contract = manifest["contract"]
    print(json.dumps({k: manifest[k] for k in ("format", "files", "parity", "mcu") if k in manifest}, indent=2))
    print(
        f"exported to {out}: {contract['weight_bytes_float32']} bytes of float32 weights, "
        f"{contract['multiply_adds']} multiply-adds per step at {contract['control_hz']:g} Hz"
    )
    if manifest.get("mcu"):
        figures = manifest["mcu"]
        print(
            f"on the emulated STM32F405: {figures['step_us_at_168mhz']:g} µs a step at 168 MHz "
            f"({figures['stabilizer_period_share']:.0%} of the 1 ms stabilizer tick), {figures['flash_bytes']} bytes of flash"
        )
    elif cfg.format == "c":
        print(f"not run on the emulated STM32F405: apt-get install {PACKAGES} to measure its cost there")
    return manifest


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="export")
def main(cfg: DictConfig) -> None:
    run_reporting_errors(_export, cfg)
