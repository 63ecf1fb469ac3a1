"""What a stage sees of Stable-Baselines3's ``learn`` loop: one callback that gathers each
rollout's episode statistics and SB3's update statistics, draws the progress bar, and hands
every finished rollout to the stage (``training/stage.py``), which decides what happens next."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

UPDATE_METRICS = (
    "train/approx_kl",
    "train/clip_fraction",
    "train/value_loss",
    "train/policy_gradient_loss",
    "train/entropy_loss",
    "train/std",
    "train/explained_variance",
)


class RolloutMonitor(BaseCallback):
    """``at_start()`` before the first rollout and ``after_rollout(metrics)`` after each one
    return whether learning goes on; learning stops at the next environment step after a
    False (SB3 checks a callback once per step). ``before_rollout()`` runs at each rollout
    boundary (after an update, before the next rollout), where a checkpoint can be exact."""

    def __init__(
        self,
        at_start: Callable[[], bool],
        before_rollout: Callable[[], None],
        after_rollout: Callable[[dict[str, float]], bool],
        max_episode_steps: int,
        progress_bar: tuple[str, int, int] | None,
        update_metrics: dict[str, float] | None = None,
    ) -> None:
        """``progress_bar``: (label, total, done) timesteps, or None for no bar;
        ``update_metrics``: a resumed learner's latest update statistics (:meth:`update_metrics`)."""
        super().__init__()
        self.at_start, self.before_rollout, self.after_rollout = at_start, before_rollout, after_rollout
        self._restored_update = update_metrics or {}
        self.max_episode_steps = max_episode_steps
        self._bar_spec = progress_bar
        self._returns: list[float] = []
        self._lengths: list[int] = []
        self._go_on = True
        self._bar = None
        self._start_steps = 0

    def _on_training_start(self) -> None:
        for key, value in self._restored_update.items():  # SB3 builds a fresh logger in learn()
            self.model.logger.record(key, value)
        self._go_on = self.at_start()
        self._start_steps = self.model.num_timesteps
        if self._bar_spec is not None:
            from tqdm import tqdm

            label, total, done = self._bar_spec
            self._bar = tqdm(total=total, initial=done, desc=label, unit="step", unit_scale=True, dynamic_ncols=True)

    def _on_rollout_start(self) -> None:
        self.before_rollout()

    def _on_step(self) -> bool:
        infos = self.locals["infos"]
        for i in np.flatnonzero(self.locals["dones"]):  # only an ended episode has statistics
            episode = infos[i].get("episode")
            if episode is not None:
                self._returns.append(episode["r"])
                self._lengths.append(episode["l"])
        return self._go_on

    def _on_rollout_end(self) -> None:
        metrics: dict[str, float] = {}
        if self._returns:
            lengths = np.asarray(self._lengths)
            metrics = {
                "ecr": float(np.mean(self._returns)),
                "episode_length": float(lengths.mean()),
                "truncation_rate": float(np.mean(lengths < self.max_episode_steps)),
            }
            self._returns, self._lengths = [], []
        metrics |= self.update_metrics()
        self._go_on = self.after_rollout(metrics)
        if self._bar is not None:
            assert self._bar_spec is not None
            self._bar.update(self._bar_spec[2] + self.model.num_timesteps - self._start_steps - self._bar.n)
            self._bar.set_postfix(ecr=f"{metrics.get('ecr', float('nan')):.0f}", refresh=False)

    def update_metrics(self) -> dict[str, float]:
        """SB3's statistics of the latest PPO update (KL, clip fraction, losses, noise std):
        they are recorded after its log dump, so at rollout end they are the previous update's."""
        values = self.model.logger.name_to_value
        return {key: float(values[key]) for key in UPDATE_METRICS if key in values}

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()
