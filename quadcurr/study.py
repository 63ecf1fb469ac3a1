"""An Optuna study that outlives its sweep: kept in memory, written to JSON after every trial.

Hydra's Optuna sweeper (hydra-optuna-sweeper 1.3) needs Optuna < 3, whose SQL storage does
not work with SQLAlchemy 2 — and MLflow needs SQLAlchemy 2. So a sweep hands the sweeper this
storage instead (``conf/hparams_search/``): Optuna's own in-memory storage, which after every
change of a trial's state writes the whole study — each trial's number, state, parameters with
their search distributions, value and times — to one JSON file. A later sweep naming the same
file and study loads its finished trials back, so an interrupted search goes on where it
stopped (the sampler sees every earlier trial), and :func:`read_trials` gives the table.
"""

from __future__ import annotations

import json
import math
from datetime import datetime
from pathlib import Path
from typing import Any

from optuna.distributions import distribution_to_json, json_to_distribution
from optuna.storages import InMemoryStorage
from optuna.trial import FrozenTrial, TrialState

from quadcurr.atomicfiles import write_atomic

FORMAT_VERSION = 1


class RecordedStudyStorage(InMemoryStorage):
    """``InMemoryStorage`` that mirrors its studies to ``path`` (JSON, rewritten atomically)."""

    def __init__(self, path: str) -> None:
        super().__init__()
        self.path = Path(path)

    def create_new_study(self, study_name: str | None = None) -> int:
        study_id = super().create_new_study(study_name)
        for trial in _recorded_trials(self.path, self.get_study_name_from_id(study_id)):
            super().create_new_trial(study_id, template_trial=trial)  # written once, below
        self._write()
        return study_id

    def set_study_directions(self, study_id: int, directions: Any) -> None:
        super().set_study_directions(study_id, directions)
        self._write()

    def create_new_trial(self, study_id: int, template_trial: FrozenTrial | None = None) -> int:
        trial_id = super().create_new_trial(study_id, template_trial)
        self._write()
        return trial_id

    def set_trial_param(self, trial_id: int, param_name: str, param_value_internal: float, distribution: Any) -> None:
        super().set_trial_param(trial_id, param_name, param_value_internal, distribution)
        self._write()

    def set_trial_state(self, trial_id: int, state: TrialState) -> bool:
        changed = super().set_trial_state(trial_id, state)
        self._write()
        return changed

    def _write(self) -> None:
        studies = []
        for summary in self.get_all_study_summaries():
            study_id = summary._study_id
            studies.append(
                {
                    "name": summary.study_name,
                    "directions": [d.name for d in self.get_study_directions(study_id)],
                    "trials": [_trial_record(t) for t in self.get_all_trials(study_id, deepcopy=False)],
                }
            )
        held = {study["name"] for study in studies}
        others = [study for study in _read(self.path) if study["name"] not in held] if self.path.exists() else []
        studies = others + studies  # the file's other studies are kept as they were
        self.path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(self.path, json.dumps({"format": FORMAT_VERSION, "studies": studies}, indent=2))


def read_trials(path: Path | str, study_name: str | None = None) -> list[dict[str, Any]]:
    """The trials of ``study_name`` (or of the file's only study) as plain records:
    number, state, params, value (None if it has none, "inf" for +inf), datetime_start/complete."""
    path = Path(path)
    studies = _read(path)
    if study_name is None:
        if len(studies) != 1:
            raise ValueError(f"{path} holds {len(studies)} studies; name one")
        study_name = studies[0]["name"]
    for study in studies:
        if study["name"] == study_name:
            return study["trials"]
    raise ValueError(f"{path} has no study named {study_name!r}")


def _read(path: Path) -> list[dict[str, Any]]:
    data = json.loads(path.read_text())
    if data.get("format") != FORMAT_VERSION:
        raise ValueError(f"{path} is not a quadcurr study record")
    return data["studies"]


def _recorded_trials(path: Path, study_name: str) -> list[FrozenTrial]:
    """The finished trials of ``study_name`` recorded at ``path`` (none if it does not exist);
    a trial that was still running when its sweep stopped is not brought back."""
    if not path.exists():
        return []
    for study in _read(path):
        if study["name"] == study_name:
            return [_frozen(t) for t in study["trials"] if TrialState[t["state"]].is_finished()]
    return []


def _trial_record(trial: FrozenTrial) -> dict[str, Any]:
    return {
        "number": trial.number,
        "state": trial.state.name,
        "params": trial.params,
        "distributions": {name: distribution_to_json(d) for name, d in trial.distributions.items()},
        "value": None if trial.values is None else _json_number(trial.values[0]),
        "values": None if trial.values is None else [_json_number(v) for v in trial.values],
        "datetime_start": _iso(trial.datetime_start),
        "datetime_complete": _iso(trial.datetime_complete),
        "user_attrs": trial.user_attrs,
    }


def _frozen(record: dict[str, Any]) -> FrozenTrial:
    values = record["values"]
    return FrozenTrial(
        number=-1,  # renumbered on insertion
        trial_id=-1,
        state=TrialState[record["state"]],
        value=None,
        values=None if values is None else [float(v) for v in values],
        datetime_start=_from_iso(record["datetime_start"]),
        datetime_complete=_from_iso(record["datetime_complete"]),
        params=record["params"],
        distributions={name: json_to_distribution(d) for name, d in record["distributions"].items()},
        user_attrs=record["user_attrs"],
        system_attrs={},
        intermediate_values={},
    )


def _json_number(value: float) -> float | str:
    """JSON has no infinity (a trial whose seeds never met the spec is worth +inf): "inf"."""
    return str(value) if math.isinf(value) else value


def _iso(moment: datetime | None) -> str | None:
    return None if moment is None else moment.isoformat()


def _from_iso(text: str | None) -> datetime | None:
    return None if text is None else datetime.fromisoformat(text)
