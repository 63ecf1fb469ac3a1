"""``quadcurr bench [--out FILE] [overrides]``: throughput and backend agreement as JSON."""

from __future__ import annotations

import json
from pathlib import Path

import hydra
from omegaconf import DictConfig

from quadcurr.commands.common import CONFIG_PATH, run_reporting_errors

BENCH_KEYS = {
    "vehicle",
    "sim",
    "task",
    "domain",
    "ppo_presets",
    "out",
    "seed",
    "min_seconds",
    "vector_n_envs",
    "agreement_horizon_s",
    "ppo_rollouts",
}


def bench(cfg: DictConfig) -> dict:
    from quadcurr.bench import machine, ppo_rate, pybullet_rate, vector_rate
    from quadcurr.config import load_domain, load_environment
    from quadcurr.configtools import build, reject_unknown
    from quadcurr.errors import ConfigError
    from quadcurr.sim.agreement import backend_agreement
    from quadcurr.training.settings import PPOSettings

    reject_unknown(cfg, BENCH_KEYS, "")
    vehicle, sim, task = load_environment(cfg)
    domain = load_domain(cfg.domain, "domain")
    presets = {name: build(PPOSettings, values, f"ppo_presets.{name}") for name, values in cfg.ppo_presets.items()}
    sizes = [int(n) for n in cfg.vector_n_envs]
    if not sizes or min(sizes) < 1:
        raise ConfigError("vector_n_envs", f"needs positive env counts, got {sizes}")
    seconds, seed = float(cfg.min_seconds), int(cfg.seed)
    rollouts = int(cfg.ppo_rollouts)
    if rollouts < 1:
        raise ConfigError("ppo_rollouts", f"needs at least one timed rollout, got {rollouts}")

    report: dict = {
        "machine": machine(),
        "pybullet": {"n_envs": 1, "env_steps_per_s": pybullet_rate(vehicle, sim, task, domain, seconds, seed)},
        "vector": [{"n_envs": n, "env_steps_per_s": vector_rate(vehicle, sim, task, domain, n, seconds, seed)} for n in sizes],
    }
    best = max(report["vector"], key=lambda row: row["env_steps_per_s"])
    report["vector_best"] = {
        "n_envs": best["n_envs"],
        "speedup_vs_pybullet": best["env_steps_per_s"] / report["pybullet"]["env_steps_per_s"],
    }
    report["ppo"] = {}
    for name, ppo in presets.items():
        report["ppo"][name] = ppo_rate(vehicle, sim, task, domain, ppo, rollouts, seed)
    if {"paper", "tuned"} <= set(presets):
        report["ppo"]["tuned_vs_paper"] = report["ppo"]["tuned"]["samples_per_s"] / report["ppo"]["paper"]["samples_per_s"]
    report["agreement"] = backend_agreement(vehicle, sim, float(cfg.agreement_horizon_s), seed=seed, random_start=domain)
    text = json.dumps(report, indent=2)
    print(text)
    if cfg.out:
        Path(cfg.out).parent.mkdir(parents=True, exist_ok=True)
        Path(cfg.out).write_text(text + "\n")
    return report


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="bench")
def main(cfg: DictConfig) -> None:
    run_reporting_errors(bench, cfg)
