"""Train configs for tests: the smallest real training runs."""

from __future__ import annotations

from omegaconf import DictConfig


def one_stage_smoke(composer, *overrides: str) -> DictConfig:  # type: ignore[no-untyped-def]
    """Ω3 alone for a few thousand steps, no MLflow, no final evaluation."""
    return composer(
        "train",
        [
            "experiment=smoke",
            "curriculum=one_stage",
            "progress=false",
            "mlflow.enabled=false",
            "evaluation.enabled=false",
            *overrides,
        ],
    )
