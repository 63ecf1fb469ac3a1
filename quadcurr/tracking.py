"""MLflow tracking, shared by training, evaluation and ``compare``: a parent run per
curriculum, a nested child run per stage, a run per evaluation.

Runs are addressed by id through ``MlflowClient`` (no global "active run"), so a resumed
training writes into the very runs it started. ``mlflow`` is imported lazily: it costs
seconds, and a bad config must fail before that.
"""

from __future__ import annotations

import contextlib
import fcntl
from collections import Counter
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

DEFAULT_TRACKING_URI = "sqlite:///mlflow.db"


@dataclass(frozen=True)
class TrackingSettings:
    """MLflow: ``tracking_uri`` null means ``sqlite:///mlflow.db`` in the working directory,
    the store a bare ``mlflow ui`` there reads."""

    tracking_uri: str | None = None
    experiment: str = "quadcurr"
    enabled: bool = True


def error_tag(exc: BaseException) -> str:
    """The ``error`` tag of a failed run: the exception's type and message (MLflow caps tags)."""
    return f"{type(exc).__name__}: {exc}"[:5000]


def flatten(values: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mapping -> {"a.b.c": value}, lists kept as their string form."""
    flat: dict[str, Any] = {}
    for key, value in values.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


@contextlib.contextmanager
def _store_creation_lock(uri: str) -> Iterator[None]:
    """Parallel sweep jobs would race to create a new SQLite store's tables and its
    experiment; a file lock beside the database lets one job at a time do it."""
    if not uri.startswith("sqlite:///"):
        yield
        return
    lock_path = Path(uri.removeprefix("sqlite:///") + ".lock")
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


class Tracker:
    """Logs to MLflow, or nowhere when tracking is disabled."""

    def __init__(self, settings: TrackingSettings) -> None:
        self.enabled = settings.enabled
        self.settings = settings
        self._client: Any = None
        self._experiment_id: str | None = None
        self._logged: dict[str, Counter[tuple[str, int]]] = {}  # a reopened run's points, by (key, step)

    @property
    def client(self) -> Any:
        if self._client is None:
            import mlflow
            from mlflow.tracking import MlflowClient

            uri = self.settings.tracking_uri or DEFAULT_TRACKING_URI
            mlflow.set_tracking_uri(uri)
            with _store_creation_lock(uri):
                client = MlflowClient(tracking_uri=uri)
                experiment = client.get_experiment_by_name(self.settings.experiment)
                self._experiment_id = (
                    experiment.experiment_id if experiment is not None else client.create_experiment(self.settings.experiment)
                )
            self._client = client
        return self._client

    def start(self, name: str, tags: Mapping[str, str], parent: str | None = None) -> str | None:
        """Create a run and return its id (None when disabled)."""
        if not self.enabled:
            return None
        all_tags = dict(tags)
        if parent is not None:
            all_tags["mlflow.parentRunId"] = parent
        run = self.client.create_run(self._experiment_id, run_name=name, tags=all_tags)
        return run.info.run_id

    def reopen(self, run_id: str | None) -> None:
        """Mark a run that a resumed training continues as running again. A resume replays
        exactly from its checkpoint, and what the killed process logged after that
        checkpoint is in the run already: :meth:`metrics` skips each point it holds, so every
        metric keeps one value per step."""
        if run_id is not None and self.enabled:
            self.client.update_run(run_id, status="RUNNING")
            keys = self.client.get_run(run_id).data.metrics
            self._logged[run_id] = Counter(
                (key, point.step) for key in keys for point in self.client.get_metric_history(run_id, key)
            )

    def params(self, run_id: str | None, values: Mapping[str, Any]) -> None:
        if run_id is None:
            return
        from mlflow.entities import Param

        flat = [Param(k, str(v)[:6000]) for k, v in flatten(values).items()]
        for start in range(0, len(flat), 100):
            self.client.log_batch(run_id, params=flat[start : start + 100])

    def metrics(self, run_id: str | None, values: Mapping[str, float], step: int) -> None:
        if run_id is None:
            return
        import time

        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        logged = self._logged.get(run_id, Counter())
        batch = []
        for key, value in values.items():
            if logged[(key, int(step))] > 0:  # logged before the resume (see reopen)
                logged[(key, int(step))] -= 1
            else:
                batch.append(Metric(key, float(value), now, int(step)))
        if batch:
            self.client.log_batch(run_id, metrics=batch)

    def artifact(self, run_id: str | None, path: Path, folder: str | None = None) -> None:
        if run_id is not None:
            self.client.log_artifact(run_id, str(path), folder)

    def tag(self, run_id: str | None, key: str, value: str) -> None:
        if run_id is not None:
            self.client.set_tag(run_id, key, value)

    def finish(self, run_id: str | None, status: str = "FINISHED") -> None:
        if run_id is not None:
            self.client.set_terminated(run_id, status=status)
