"""What a training run has done so far, as ``progress.json``: rewritten atomically at every
checkpoint, read by ``resume=`` to go on where the run stopped."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from quadcurr.atomicfiles import write_atomic
from quadcurr.runfiles import PROGRESS_FILE


@dataclass
class StageProgress:
    """A stage's running record; saved with each checkpoint so a resume continues it."""

    name: str
    start_timesteps: int = 0  # the model's cumulative timesteps when the stage began
    timesteps: int = 0  # over all attempts
    wall_clock_s: float = 0.0
    attempt: int = 1
    attempt_start: int = 0  # stage timesteps when the current attempt began
    ecr_history: list[tuple[int, float]] = field(default_factory=list)  # (stage timesteps, ECR)
    last_checkpoint_at: int = 0
    last_eval_at: int = 0
    best_score: tuple[float, float] | None = None  # (success rate, −median position error)
    best_at: int | None = None
    stop_reason: str | None = None
    run_id: str | None = None
    spec_met_at: tuple[int, float] | None = None  # (stage timesteps, stage wall-clock s) of the first check that met the spec
    # an automatic curriculum's difficulty now, and where it started and each change: (stage
    # timesteps, new difficulty, the check's success that moved it; None at the start)
    difficulty: float | None = None
    difficulty_history: list[tuple[int, float, float | None]] = field(default_factory=list)
    last_difficulty_check_at: int = 0

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> StageProgress:
        """From its JSON form (``dataclasses.asdict``), its pairs as tuples again."""
        s = dict(values)
        s["ecr_history"] = [tuple(p) for p in s["ecr_history"]]
        s["difficulty_history"] = [tuple(p) for p in s.get("difficulty_history", [])]
        for key in ("best_score", "spec_met_at"):
            if s.get(key) is not None:
                s[key] = tuple(s[key])
        return cls(**s)

    def take(self, other: StageProgress) -> None:
        """Become ``other`` in place (the runner holds this object)."""
        for f in dataclasses.fields(self):
            setattr(self, f.name, getattr(other, f.name))

    @property
    def final_ecr(self) -> float | None:
        return self.ecr_history[-1][1] if self.ecr_history else None

    @property
    def end_timesteps(self) -> int:
        """The model's cumulative timesteps where this stage ended (or stands now)."""
        return self.start_timesteps + self.timesteps


@dataclass
class RunState:
    """``progress.json``: the MLflow parent run and each started stage's record."""

    parent_run_id: str | None
    stages: list[StageProgress]
    started_at: float

    def save(self, run_dir: Path) -> None:
        data = {
            "parent_run_id": self.parent_run_id,
            "started_at": self.started_at,
            "stages": [dataclasses.asdict(s) for s in self.stages],
        }
        write_atomic(run_dir / PROGRESS_FILE, json.dumps(data, indent=2))

    @classmethod
    def load(cls, run_dir: Path) -> RunState:
        data = json.loads((run_dir / PROGRESS_FILE).read_text())
        stages = [StageProgress.from_dict(s) for s in data["stages"]]
        return cls(data["parent_run_id"], stages, data["started_at"])
