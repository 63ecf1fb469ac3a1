"""``quadcurr frontier [controllers=...] [spreads=[...]] [control_hz=[30,120]] [scenario.trials=N]``."""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from quadcurr.commands.common import CONFIG_PATH, run_reporting_errors


def _frontier(cfg: DictConfig) -> None:
    from quadcurr.evaluation.frontier import frontier_figure, measure

    out_dir = Path(HydraConfig.get().runtime.output_dir)
    table = measure(cfg)
    out_dir.mkdir(parents=True, exist_ok=True)
    table.to_csv(out_dir / "frontier.csv", index=False)
    frontier_figure(table, out_dir / "frontier.png")
    wide = table.pivot_table(
        index=["controller", "control_hz"], columns=["set_name", "spread"], values="success_rate", sort=False
    )
    print((100 * wide).round(1).to_string())
    print(f"results in {out_dir}")


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="frontier")
def main(cfg: DictConfig) -> None:
    run_reporting_errors(_frontier, cfg)
