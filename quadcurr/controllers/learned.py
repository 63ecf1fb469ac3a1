"""A trained PPO actor as a plain NumPy controller: raw SI state and target pose in, RPMs out.

The deterministic policy is the actor MLP's mean (tanh-squashed when trained with a bounded
mean), clipped to [−1, 1] and mapped to RPM exactly as in training. It is stored as a small
``.npz`` (weights + a JSON header with the observation and action settings), so deploying it
needs neither Stable-Baselines3, gymnasium nor a simulator. The evaluator flies this very
object, so what is evaluated is what users deploy.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from quadcurr.atomicfiles import replacing
from quadcurr.configtools import build
from quadcurr.controllers.inputs import as_batch, batch_targets
from quadcurr.errors import PolicyLoadError
from quadcurr.task.actions import ActionSettings, actions_to_rpm, rpm_to_actions
from quadcurr.task.observation import LiftModel, ObservationSettings, PolicyMemory
from quadcurr.task.observers import MotorCorrection, ObserverSettings
from quadcurr.vehicle import Vehicle

FORMAT_VERSION = 1
ACTIVATIONS = {"tanh": np.tanh, "relu": lambda x: np.maximum(x, 0.0)}


@dataclass(frozen=True)
class PolicyHeader:
    """Everything besides the weights that turns actor outputs into RPMs."""

    observation: ObservationSettings
    action: ActionSettings
    activation: str
    bounded_mean: bool
    hover_rpm: float
    max_rpm: float
    default_target: tuple[float, float, float, float]  # the training target (x, y, z, yaw rad)
    control_dt: float | None = None  # s between calls; what a policy with memory integrates over
    gravity: float | None = None  # m/s²; what a policy with a disturbance observer compares its lift with
    # the vehicle trained on (its motor correction, if any, models it); None in files from before
    # headers named it
    vehicle: Vehicle | None = None


class LearnedPolicy:
    """``policy(states, target)``: (12,) or (N, 12) raw states → (4,) or (N, 4) RPMs."""

    def __init__(self, weights: Sequence[np.ndarray], biases: Sequence[np.ndarray], header: PolicyHeader) -> None:
        if len(weights) != len(biases) or not weights:
            raise PolicyLoadError("a policy needs as many bias vectors as weight matrices, at least one")
        expected = header.observation.dim
        for w, b in zip(weights, biases):
            if w.ndim != 2 or w.shape[1] != expected or b.shape != (w.shape[0],):
                raise PolicyLoadError(f"layer shapes do not chain: {[x.shape for x in weights]}")
            expected = w.shape[0]
        if expected != 4:
            raise PolicyLoadError(f"the actor must output 4 motor commands, it outputs {expected}")
        self.weights = [np.asarray(w, dtype=np.float64) for w in weights]
        self.biases = [np.asarray(b, dtype=np.float64) for b in biases]
        if header.observation.has_memory and not (header.control_dt and header.control_dt > 0):
            raise PolicyLoadError("a policy with memory needs its control period (control_dt) in its header")
        if header.observation.disturbance_tau is not None and not (header.gravity and header.gravity > 0):
            raise PolicyLoadError("a policy with a disturbance observer needs gravity in its header")
        observers = header.action.observers
        if observers is not None and (header.vehicle is None or not (header.control_dt and header.control_dt > 0)):
            raise PolicyLoadError("a policy with a motor correction needs its vehicle and control period in its header")
        self._correction = None if observers is None else MotorCorrection(header.vehicle, observers, header.control_dt)
        self.name = "ppo" if observers is None else "ppo_observed"
        self.header = header
        self._activation = ACTIVATIONS[header.activation]
        self._lift = (
            None if header.gravity is None else LiftModel(header.gravity, header.hover_rpm, header.max_rpm, header.action)
        )
        self._memory = PolicyMemory(header.observation, 0, header.control_dt or 0.0, self._lift)

    def with_correction(self, settings: ObserverSettings, vehicle: Vehicle, control_dt: float) -> LearnedPolicy:
        """This policy with a motor correction after it (``evaluate observers=``, ``quadcurr
        export observers=...``): the same weights, the correction in the header, as a policy
        trained with ``task.action.observers`` carries it."""
        header = self.header
        if header.action.observers is not None:
            raise PolicyLoadError("this policy corrects its RPMs itself (trained with task.action.observers)")
        if not self.flies_at(control_dt):
            raise PolicyLoadError(f"the policy runs every {header.control_dt:g} s, not every {control_dt:g} s")
        action = replace(header.action, observers=settings)
        corrected = replace(header, action=action, vehicle=vehicle, control_dt=header.control_dt or control_dt)
        return LearnedPolicy(self.weights, self.biases, corrected)

    @property
    def vehicle(self) -> Vehicle | None:
        """The vehicle this policy was trained on: its RPMs mean that vehicle's motors."""
        return self.header.vehicle

    def flies_at(self, control_dt: float) -> bool:
        """Whether it may be called every ``control_dt`` s: the period it was trained at (a
        file from before headers named it: any)."""
        return self.header.control_dt is None or bool(np.isclose(self.header.control_dt, control_dt))

    def thrust(self, rpm: np.ndarray | Sequence[float]) -> np.ndarray:
        """Thrust per motor in N of RPMs this policy commanded, through the thrust curve of the
        vehicle it was trained on: what a firmware or another simulator needs to fly it."""
        if self.header.vehicle is None:
            raise PolicyLoadError("this policy file does not name its vehicle (it predates vehicles in policy headers)")
        return self.header.vehicle.thrust.thrust(rpm)

    def reset(self, n: int) -> None:
        """Forget the memory (integral, previous action, disturbance estimate) and prepare for
        ``n`` drones; call it at the start of every flight. A call with another number of
        drones resets too."""
        self._memory = PolicyMemory(self.header.observation, n, self.header.control_dt or 0.0, self._lift)
        if self._correction is not None:
            self._correction.reset(n)

    def pinned_at(self, at_rest: np.ndarray) -> LearnedPolicy:
        """This actor trained hover-pinned at the observation ``at_rest`` (``ppo.pin_hover``):
        the same layers with the last bias less the pre-squash output there, so that it
        commands exactly hover at rest at the target, as it did in training."""
        offset = self._last_layer(np.asarray(at_rest, dtype=np.float64)[None, :])[0]
        return LearnedPolicy(self.weights, [*self.biases[:-1], self.biases[-1] - offset], self.header)

    def _last_layer(self, obs: np.ndarray) -> np.ndarray:
        h = np.asarray(obs, dtype=np.float64)
        for w, b in zip(self.weights[:-1], self.biases[:-1]):
            h = self._activation(h @ w.T + b)
        return h @ self.weights[-1].T + self.biases[-1]

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic actions in [−1, 1] for (N, obs_dim) observations."""
        out = self._last_layer(obs)
        if self.header.bounded_mean:
            out = np.tanh(out)
        return np.clip(out, -1.0, 1.0)

    def __call__(self, states: np.ndarray | Sequence[float], target: np.ndarray | Sequence[float] | None = None) -> np.ndarray:
        batch, single = as_batch(states, 12, "state")
        targets = batch_targets(self.header.default_target if target is None else target, len(batch))
        rpm = self.command(batch, self.actions(self.observe(batch, targets)))
        return rpm[0] if single else rpm

    def observe(self, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """The first half of a call: the (N, obs_dim) observation of (N, 12) ``states`` at
        (N, 4) ``targets``, the correction's estimates updated with them."""
        if len(self._memory.integral) != len(states):
            self.reset(len(states))
        if self._correction is not None:
            self._correction.observe(states)
            targets = self._correction.shift(targets)
        return self._memory.observe(states, targets)

    def command(self, states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """The second half of a call: (N, 4) ``actions`` (this policy's, or a teacher's)
        remembered and turned into RPMs."""
        self._memory.record(actions)
        h = self.header
        rpm = actions_to_rpm(actions, h.hover_rpm, h.max_rpm, h.action)
        if self._correction is not None:
            rpm = self._correction(states, rpm)
        return rpm

    def actions_for(self, rpm: np.ndarray) -> np.ndarray:
        """The actions in [−1, 1] that :meth:`command` would turn into (N, 4) ``rpm`` now, as
        near as the action range allows (call it between :meth:`observe` and :meth:`command`)."""
        wanted = rpm if self._correction is None else self._correction.requested(rpm)
        return rpm_to_actions(wanted, self.header.hover_rpm, self.header.action)

    def save(self, path: Path) -> None:
        arrays = {f"w{i}": w for i, w in enumerate(self.weights)} | {f"b{i}": b for i, b in enumerate(self.biases)}
        header = {"format": FORMAT_VERSION, "layers": len(self.weights)} | asdict(self.header)
        path.parent.mkdir(parents=True, exist_ok=True)
        with replacing(path) as tmp:
            np.savez(tmp, header=np.array(json.dumps(header)), **arrays)

    @classmethod
    def load(cls, path: Path) -> LearnedPolicy:
        try:
            with np.load(path, allow_pickle=False) as data:
                header = json.loads(str(data["header"]))
                layers = int(header.pop("layers"))
                weights = [data[f"w{i}"] for i in range(layers)]
                biases = [data[f"b{i}"] for i in range(layers)]
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            raise PolicyLoadError(f"{path} is not a quadcurr policy file ({exc})") from None
        if header.pop("format", None) != FORMAT_VERSION:
            raise PolicyLoadError(f"{path} has an unknown policy format")
        return cls(weights, biases, header_from(header, str(path)))


def saved_observation(values: Any, source: str) -> ObservationSettings:
    """The observation settings of a saved policy header; one saved before a key was renamed
    loads as it is, without the warning a config's old key gets."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        return build(ObservationSettings, values, source)


def header_from(values: dict[str, Any], source: str) -> PolicyHeader:
    """A :class:`PolicyHeader` from its JSON form; anything missing or malformed is a
    :class:`PolicyLoadError` naming ``source``."""
    try:
        values = dict(values)
        values["observation"] = saved_observation(values["observation"], f"{source}:observation")
        values["action"] = build(ActionSettings, values["action"], f"{source}:action")
        values["default_target"] = tuple(float(v) for v in values["default_target"])
        if values.get("vehicle") is not None:
            values["vehicle"] = build(Vehicle, values["vehicle"], f"{source}:vehicle")
        header = PolicyHeader(**values)
    except (KeyError, TypeError, ValueError) as exc:  # ConfigError is a ValueError
        raise PolicyLoadError(f"{source} has a corrupt policy header ({type(exc).__name__}: {exc})") from None
    if header.activation not in ACTIVATIONS:
        raise PolicyLoadError(f"{source} has a corrupt policy header (unknown activation {header.activation!r})")
    return header


def actor_layers(state_dict: dict[str, Any]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The actor's linear layers, input first, from an SB3 ``ActorCriticPolicy`` state dict."""

    def linear(prefix: str) -> list[tuple[int, str]]:
        found = sorted(
            (int(key[len(prefix) :].split(".")[0]), key[: -len(".weight")])
            for key in state_dict
            if key.startswith(prefix) and key.endswith(".weight") and key[len(prefix) :].split(".")[0].isdigit()
        )
        return found

    names = [name for _, name in linear("mlp_extractor.policy_net.")]
    head = "action_net" if "action_net.weight" in state_dict else "action_net.0"
    names.append(head)
    try:
        weights = [state_dict[f"{n}.weight"].detach().cpu().numpy().astype(np.float64) for n in names]
        biases = [state_dict[f"{n}.bias"].detach().cpu().numpy().astype(np.float64) for n in names]
    except KeyError as exc:
        raise PolicyLoadError(f"not an actor-critic policy: missing {exc}") from None
    return weights, biases
