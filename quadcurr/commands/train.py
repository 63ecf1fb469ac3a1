"""``quadcurr train curriculum=<name> [overrides]`` (``-m`` sweeps; ``resume=<run dir>``)."""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from quadcurr.commands.common import CONFIG_PATH, run_reporting_errors


def _train(cfg: DictConfig) -> dict:
    from quadcurr.training.runner import train

    hydra_cfg = HydraConfig.get()
    tags = {"curriculum": str(cfg.curriculum.name), "seed": str(cfg.seed)}
    if hydra_cfg.mode == RunMode.MULTIRUN:
        tags |= {"sweep": Path(hydra_cfg.sweep.dir).name, "sweep_job": str(hydra_cfg.job.num)}
    summary = train(cfg, Path(hydra_cfg.runtime.output_dir), tags)
    print(f"done: {summary['total_timesteps']} timesteps in {summary['total_wall_clock_s']:.0f} s; policy {summary['policy']}")
    return summary


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="train")
def main(cfg: DictConfig) -> None:
    run_reporting_errors(_train, cfg)
