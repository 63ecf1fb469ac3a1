"""``quadcurr evaluate [policy=...] [scenario=robust|inspection|disturbance|mismatch] [controller=ppo|pid|exported]``."""

from __future__ import annotations

import json
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from quadcurr.commands.common import CONFIG_PATH, run_reporting_errors


def _evaluate(cfg: DictConfig) -> dict:
    from quadcurr.evaluation.evaluator import evaluate, load_request

    request = load_request(cfg)
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    metrics = evaluate(request, out_dir)
    overall = metrics["overall"]
    print(
        json.dumps(
            {
                "overall": overall,
                request.scenario.group_key: {
                    g: {"success_rate": m["success_rate"], "trials": m["trials"]}
                    for g, m in metrics[request.scenario.group_key].items()
                },
            },
            indent=2,
        )
    )
    print(f"{overall['success_rate']:.1%} of {overall['trials']} met the spec; results in {out_dir}")
    return metrics


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="evaluate")
def main(cfg: DictConfig) -> None:
    run_reporting_errors(_evaluate, cfg)
