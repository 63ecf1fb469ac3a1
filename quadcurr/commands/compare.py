"""``quadcurr compare [sweep=...] [curricula=[...]] [filter=...]``: Table II, time to spec, per-seed lines and ECR curves."""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from quadcurr.commands.common import CONFIG_PATH, run_reporting_errors


def _compare(cfg: DictConfig) -> None:
    from quadcurr.configtools import build, to_plain
    from quadcurr.reports.collect import RunFilter, collect
    from quadcurr.reports.compare import (
        ecr_figure,
        markdown,
        mixed_commits,
        seed_markdown,
        seed_table,
        table,
        time_to_spec_markdown,
        time_to_spec_table,
    )
    from quadcurr.tracking import Tracker, TrackingSettings

    values = {k: v for k, v in (to_plain(cfg) or {}).items() if k != "mlflow"}
    selection = build(RunFilter, values, "compare")
    tracker = Tracker(build(TrackingSettings, {**to_plain(cfg.mlflow), "experiment": selection.experiment}, "mlflow"))
    data = collect(tracker.client, selection)
    if data.stages.empty:
        print(f"quadcurr compare: no finished training runs match {values}; nothing to compare", file=sys.stderr)
        raise SystemExit(1)
    out = Path(HydraConfig.get().runtime.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    result, reached, seeds = table(data), time_to_spec_table(data), seed_table(data)
    text = markdown(result) + "\n" + time_to_spec_markdown(reached) + "\n" + seed_markdown(seeds)
    print(text)
    result.to_csv(out / "table.csv", index=False)
    reached.to_csv(out / "time_to_spec.csv", index=False)
    seeds.to_csv(out / "seeds.csv", index=False)
    (out / "table.md").write_text(text)
    data.stages.to_csv(out / "stages.csv", index=False)
    written = "table.csv, time_to_spec.csv, seeds.csv, table.md"
    if data.ecr.empty:  # every stage met its check at its first look: no rollout, no ECR
        print("quadcurr compare: no stage logged an ECR; no ecr.png", file=sys.stderr)
    else:
        ecr_figure(data, out / "ecr.png")
        written += " and ecr.png"
    if mixed := mixed_commits(seeds):
        print(f"quadcurr compare: {mixed}", file=sys.stderr)
    print(f"{data.runs['run_id'].nunique()} runs; {written} in {out}")


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="compare")
def main(cfg: DictConfig) -> None:
    run_reporting_errors(_compare, cfg)
