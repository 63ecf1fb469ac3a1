"""What a checkpoint holds besides the learner, so that a resumed run goes on exactly as the
uninterrupted one would have: the vector environment's whole state (every drone's physics,
motors and latency line, episode clocks, the policy's memory and observers, the random
generators that draw starts, mismatches and noise), the global random states PPO draws
actions and minibatches from, the learn loop's last observation, the latest update's
statistics and the stage's record.

Checkpoints are written at rollout boundaries (after an update, before the next rollout), so
nothing half-collected is lost. The state is stored as arrays (``.npz``, loaded without
pickles) and JSON, like the rest of a checkpoint (``controllers/checkpoint.py``): the
environment is walked attribute by attribute (:func:`capture`), so a new piece of state in
the simulator or the task is saved without a line here; the exact-resume test fails if one
is not.
"""

from __future__ import annotations

import dataclasses
import io
import json
import random
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from quadcurr.errors import PolicyLoadError

STATE_ARRAYS, STATE_VALUES = "resume_state.npz", "resume_state.json"
_SCALARS = (bool, int, float, str, type(None))


def _holds_state(value: object) -> bool:
    """Our own mutable objects (simulator, task, memory, observers) hold state; settings are
    frozen dataclasses, rebuilt from the config."""
    if not type(value).__module__.startswith("quadcurr."):
        return False
    frozen = dataclasses.is_dataclass(value) and type(value).__dataclass_params__.frozen  # type: ignore[attr-defined]
    return not frozen and hasattr(value, "__dict__")


def capture(root: object) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Every array, random generator and plain value reachable from ``root`` through our
    own objects, by dotted attribute path: (arrays, JSON values)."""
    arrays: dict[str, np.ndarray] = {}
    values: dict[str, Any] = {}
    visited: set[int] = set()

    def walk(obj: object, prefix: str) -> None:
        visited.add(id(obj))
        for name, value in vars(obj).items():
            path = prefix + name
            if isinstance(value, np.ndarray):
                arrays[path] = value
            elif isinstance(value, np.random.Generator):
                values[path] = {"generator": value.bit_generator.state}
            elif isinstance(value, np.generic):
                values[path] = value.item()
            elif isinstance(value, _SCALARS) or (isinstance(value, list) and all(isinstance(v, _SCALARS) for v in value)):
                values[path] = value
            elif _holds_state(value) and id(value) not in visited:
                walk(value, path + ".")

    walk(root, "")
    return arrays, values


def restore(root: object, arrays: dict[str, np.ndarray], values: dict[str, Any]) -> None:
    """Put what :func:`capture` took back into ``root``, an object built from the same config."""
    for path, value in {**values, **arrays}.items():
        *parents, name = path.split(".")
        owner = root
        for parent in parents:
            owner = getattr(owner, parent, None)
            if owner is None or not _holds_state(owner):
                raise PolicyLoadError(f"the checkpoint's environment state has {path}, which this environment lacks")
        current = getattr(owner, name, None)
        if isinstance(value, dict) and "generator" in value:
            if not isinstance(current, np.random.Generator):
                raise PolicyLoadError(f"the checkpoint's {path} is a random generator; here it is {type(current).__name__}")
            current.bit_generator.state = value["generator"]
        elif isinstance(value, np.ndarray):
            setattr(owner, name, value.copy())
        elif isinstance(current, np.generic):
            setattr(owner, name, type(current)(value))
        else:
            setattr(owner, name, value)


def global_random_state() -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """PyTorch's (action sampling), NumPy's legacy (SB3's minibatch order) and Python's."""
    kind, keys, position, has_gauss, gauss = np.random.get_state()
    version, python_state, python_gauss = random.getstate()
    arrays = {"torch": torch.get_rng_state().numpy(), "numpy_keys": keys}
    values = {"numpy": [kind, position, has_gauss, gauss], "python": [version, list(python_state), python_gauss]}
    return arrays, values


def set_global_random_state(arrays: dict[str, np.ndarray], values: dict[str, Any]) -> None:
    torch.set_rng_state(torch.from_numpy(arrays["torch"].copy()))
    kind, position, has_gauss, gauss = values["numpy"]
    np.random.set_state((kind, arrays["numpy_keys"], position, has_gauss, gauss))
    version, python_state, python_gauss = values["python"]
    random.setstate((version, tuple(python_state), python_gauss))


@dataclass
class ResumeState:
    """Everything but the learner's tensors that the next sample depends on."""

    env_arrays: dict[str, np.ndarray]
    env_values: dict[str, Any]
    random_arrays: dict[str, np.ndarray]
    random_values: dict[str, Any]
    last_obs: np.ndarray
    last_episode_starts: np.ndarray
    update_metrics: dict[str, float]  # the latest update's statistics, logged with the next rollout
    record: dict[str, Any]  # the stage's record (StageProgress) as it stood

    @classmethod
    def take(cls, model: Any, env: object, update_metrics: dict[str, float], record: dict[str, Any]) -> ResumeState:
        env_arrays, env_values = capture(env)
        random_arrays, random_values = global_random_state()
        return cls(
            env_arrays,
            env_values,
            random_arrays,
            random_values,
            np.asarray(model._last_obs),
            np.asarray(model._last_episode_starts),
            update_metrics,
            record,
        )

    def apply(self, model: Any, env: object) -> None:
        """Into a learner and env freshly built from the config and the checkpoint's tensors;
        the update statistics go to the learn loop's logger (:class:`RolloutMonitor`)."""
        restore(env, self.env_arrays, self.env_values)
        set_global_random_state(self.random_arrays, self.random_values)
        model._last_obs = self.last_obs.copy()
        model._last_episode_starts = self.last_episode_starts.copy()

    def write(self, archive: zipfile.ZipFile) -> None:
        arrays = {f"env/{k}": v for k, v in self.env_arrays.items()} | {f"random/{k}": v for k, v in self.random_arrays.items()}
        arrays |= {"last_obs": self.last_obs, "last_episode_starts": self.last_episode_starts}
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        archive.writestr(STATE_ARRAYS, buffer.getvalue())
        values = {
            "env": self.env_values,
            "random": self.random_values,
            "update_metrics": self.update_metrics,
            "record": self.record,
        }
        archive.writestr(STATE_VALUES, json.dumps(values))


def read_resume_state(path: Path) -> ResumeState | None:
    """The resume state stored in checkpoint ``path``; None in one without (a stage's final
    or best policy, an older checkpoint)."""
    try:
        with zipfile.ZipFile(path) as archive:
            names = set(archive.namelist())
            if STATE_ARRAYS not in names or STATE_VALUES not in names:
                return None
            with np.load(io.BytesIO(archive.read(STATE_ARRAYS)), allow_pickle=False) as stored:
                arrays = {name: stored[name] for name in stored.files}
            values = json.loads(archive.read(STATE_VALUES))
    except (OSError, zipfile.BadZipFile, ValueError, KeyError) as exc:
        raise PolicyLoadError(f"{path}: its resume state cannot be read ({exc})") from None
    part = {
        prefix: {k.removeprefix(prefix): v for k, v in arrays.items() if k.startswith(prefix)} for prefix in ("env/", "random/")
    }
    return ResumeState(
        part["env/"],
        values["env"],
        part["random/"],
        values["random"],
        arrays["last_obs"],
        arrays["last_episode_starts"],
        values["update_metrics"],
        values["record"],
    )
