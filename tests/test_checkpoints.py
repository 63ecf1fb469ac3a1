"""Checkpoints load safely: tensors and plain JSON only, networks checked against the config,
and a stage checkpoint copied anywhere still loads as a policy."""

from __future__ import annotations

import base64
import json
import pickle
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
from smoke_configs import one_stage_smoke

from quadcurr import load_policy
from quadcurr.controllers.checkpoint import METADATA, POLICY_TENSORS
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.errors import ConfigError, PolicyLoadError
from quadcurr.task.observation import ObservationSettings
from quadcurr.training.curriculum import load_plan
from quadcurr.training.ppo import CheckpointMismatch, load_ppo
from quadcurr.training.runner import train
from quadcurr.training.widening import added_columns


class Payload:
    """Unpickling this creates ``marker``: proof that a file's code ran."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):  # type: ignore[no-untyped-def]
        return (Path.touch, (self.marker,))


@pytest.fixture
def final_zip(composer, tmp_path: Path) -> Path:
    train(one_stage_smoke(composer), tmp_path / "first")
    return tmp_path / "first" / "1_omega3" / "final.zip"


def replaced(source: Path, target: Path, member: str, data: bytes) -> Path:
    """A copy of the zip ``source`` at ``target`` with ``member``'s bytes replaced."""
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w") as new:
        for item in old.infolist():
            new.writestr(item, data if item.filename == member else old.read(item.filename))
    return target


def test_a_pickle_payload_in_the_tensors_is_refused_not_run(final_zip: Path, tmp_path: Path, composer) -> None:
    marker = tmp_path / "pwned"
    planted = replaced(final_zip, tmp_path / "planted.zip", POLICY_TENSORS, pickle.dumps(Payload(marker)))
    with pytest.raises(PolicyLoadError) as info:
        load_policy(planted)
    assert "\n" not in str(info.value) and "policy.pth is not a plain tensor file" in str(info.value)
    with pytest.raises(ConfigError) as refused:
        train(one_stage_smoke(composer, f"init_from={planted}"), tmp_path / "run")
    assert refused.value.key == "init_from" and "\n" not in str(refused.value)
    assert not (tmp_path / "run").exists()
    assert not marker.exists()


def test_a_pickle_payload_in_sb3_data_is_never_read(final_zip: Path, tmp_path: Path, composer) -> None:
    """SB3's ``data`` member holds pickled objects that ``PPO.load`` runs; quadcurr never reads
    it, so a checkpoint with a planted one trains as if it were not there."""
    marker = tmp_path / "pwned"
    with zipfile.ZipFile(final_zip) as archive:
        data = json.loads(archive.read("data"))
    data["policy_kwargs"] = {":serialized:": base64.b64encode(pickle.dumps(Payload(marker))).decode()}
    planted = replaced(final_zip, tmp_path / "planted.zip", "data", json.dumps(data).encode())
    load_policy(planted)
    summary = train(one_stage_smoke(composer, f"init_from={planted}"), tmp_path / "run")
    assert summary["stages"][0]["timesteps"] > 0
    assert not marker.exists()
    # the payload is live: Stable-Baselines3's own loader runs it
    script = f"from stable_baselines3 import PPO\ntry:\n    PPO.load({str(planted)!r}, device='cpu')\nexcept Exception:\n    pass"
    subprocess.run([sys.executable, "-c", script], check=True, capture_output=True)
    assert marker.exists()


def test_a_checkpoint_with_other_networks_is_refused_by_name(final_zip: Path, tmp_path: Path, composer) -> None:
    """ppo=paper trains SB3's stock policy (no tanh on the mean); loading it where the config
    builds a bounded mean must fail, naming the setting, before anything is written."""
    train(one_stage_smoke(composer, "ppo.bounded_mean=false", "ppo.pin_hover=false", "ppo.activation=relu"), tmp_path / "stock")
    stock = tmp_path / "stock" / "1_omega3" / "final.zip"
    with pytest.raises(ConfigError) as info:
        load_plan(one_stage_smoke(composer, f"init_from={stock}"))
    assert info.value.key == "init_from"
    assert "bounded_mean: checkpoint False, config True" in str(info.value) and "activation: checkpoint 'relu'" in str(info.value)
    plan = load_plan(one_stage_smoke(composer))
    stage = plan.stages[0]
    env = QuadVecEnv(stage.ppo.n_envs, plan.vehicle, plan.sim, stage.task, stage.domain, 0)
    with pytest.raises(CheckpointMismatch, match="bounded_mean"):
        load_ppo(stock, env, stage.ppo, 0, stage.task.observation)
    # the exported policy keeps the networks it was trained with
    assert load_policy(stock).header.bounded_mean is False and load_policy(stock).header.activation == "relu"
    assert (
        load_ppo(final_zip, env, stage.ppo, 0, stage.task.observation).num_timesteps
        == json.loads(zipfile.ZipFile(final_zip).read(METADATA))["num_timesteps"]
    )


def test_a_stage_checkpoint_loads_anywhere(final_zip: Path, tmp_path: Path) -> None:
    """No config.yaml beside it, no curriculum re-validated: the checkpoint says how it acts."""
    alone = tmp_path / "elsewhere" / "policy.zip"
    alone.parent.mkdir()
    shutil.copy(final_zip, alone)
    expected = load_policy(final_zip.parent / "policy.npz")
    got = load_policy(alone)
    for a, b in zip(expected.weights, got.weights):
        np.testing.assert_array_equal(a, b)
    assert got.header == expected.header


def test_a_finetuned_run_copied_elsewhere_loads_its_stage_checkpoints(final_zip: Path, tmp_path: Path, composer) -> None:
    train(one_stage_smoke(composer, f"init_from={final_zip}"), tmp_path / "tuned")
    shutil.rmtree(tmp_path / "first")  # init_from no longer exists, as on another machine
    moved = tmp_path / "copied"
    shutil.move(tmp_path / "tuned", moved)
    assert load_policy(moved / "1_omega3" / "final.zip").weights
    assert load_policy(moved).weights  # summary.json names its policy relative to the run


def test_a_corrupt_policy_header_is_a_policy_load_error(final_zip: Path, tmp_path: Path) -> None:
    with zipfile.ZipFile(final_zip) as archive:
        metadata = json.loads(archive.read(METADATA))
    del metadata["policy_header"]["observation"]
    broken = replaced(final_zip, tmp_path / "broken.zip", METADATA, json.dumps(metadata).encode())
    with pytest.raises(PolicyLoadError, match="corrupt policy header"):
        load_policy(broken)
    npz = tmp_path / "policy.npz"
    with np.load(final_zip.parent / "policy.npz") as data:
        arrays = {k: data[k] for k in data.files}
    header = json.loads(str(arrays.pop("header")))
    header["activation"] = 3
    np.savez(npz, header=np.array(json.dumps(header)), **arrays)
    with pytest.raises(PolicyLoadError, match="corrupt policy header"):
        load_policy(npz)


def test_a_policy_fine_tuned_with_more_memory_starts_as_it_was(final_zip: Path, tmp_path: Path, composer) -> None:
    """init_from a policy without the previous action into a stage that observes it: the new
    inputs start with zero weights, so actor and critic answer as before whatever they hold."""
    cfg = one_stage_smoke(composer, f"init_from={final_zip}", "task.observation.action_history=1")
    plan = load_plan(cfg)
    stage = plan.stages[0]
    env = QuadVecEnv(stage.ppo.n_envs, plan.vehicle, plan.sim, stage.task, stage.domain, 0)
    widened = load_ppo(final_zip, env, stage.ppo, 0, stage.task.observation)
    plain = one_stage_smoke(composer)
    base = load_plan(plain).stages[0]
    base_env = QuadVecEnv(base.ppo.n_envs, plan.vehicle, plan.sim, base.task, base.domain, 0)
    original = load_ppo(final_zip, base_env, base.ppo, 0, base.task.observation)
    width = base.task.observation.dim
    obs = np.random.default_rng(0).normal(size=(64, stage.task.observation.dim)).astype(np.float32)
    actions, _ = widened.predict(obs, deterministic=True)
    expected, _ = original.predict(obs[:, :width], deterministic=True)
    np.testing.assert_allclose(actions, expected, rtol=1e-6, atol=1e-6)
    values = [
        m.policy.predict_values(torch.as_tensor(o)).detach().numpy() for m, o in ((widened, obs), (original, obs[:, :width]))
    ]
    np.testing.assert_allclose(*values, rtol=1e-6, atol=1e-6)
    summary = train(cfg, tmp_path / "tuned")  # and it trains on
    assert summary["total_timesteps"] > 0 and load_policy(tmp_path / "tuned").header.observation.previous_action


def test_a_policy_is_not_fine_tuned_on_less_than_it_observes(final_zip: Path, tmp_path: Path, composer) -> None:
    train(one_stage_smoke(composer, "task.observation.action_history=1"), tmp_path / "memory")
    with_memory = tmp_path / "memory" / "1_omega3" / "final.zip"
    with pytest.raises(ConfigError) as info:
        load_plan(one_stage_smoke(composer, f"init_from={with_memory}"))
    assert info.value.key == "init_from" and "it observes previous_action, which the stage does not" in str(info.value)
    with pytest.raises(ConfigError, match="the relative state"):
        load_plan(one_stage_smoke(composer, f"init_from={final_zip}", "task.observation.kind=relative"))


def test_a_longer_action_history_widens_in_after_the_newest_action() -> None:
    """The saved previous action is the newest of the longer history: its columns keep their
    weights, the older actions enter as new (zero-weight) columns; a shorter history is refused."""
    one = ObservationSettings(kind="heading", action_history=1, disturbance_tau=0.3)
    three = ObservationSettings(kind="heading", action_history=3, disturbance_tau=0.3)
    columns = added_columns(one, three)
    assert columns is not None
    np.testing.assert_array_equal(columns, [*range(13), 13, 14, 15, 16, *range(25, 28)])  # state, newest, estimate
    with pytest.raises(ValueError, match="more of previous_action than the stage does"):
        added_columns(three, one)


def test_a_rate_history_widens_in_as_new_columns_after_the_actions() -> None:
    """A policy fine-tuned with the observed rates of its last steps keeps every saved input
    where it was meant; the rates enter between the actions and the disturbance estimate."""
    without = ObservationSettings(kind="heading", action_history=2, disturbance_tau=0.3)
    with_rates = ObservationSettings(kind="heading", action_history=2, rate_history=3, disturbance_tau=0.3)
    columns = added_columns(without, with_rates)
    assert columns is not None
    np.testing.assert_array_equal(columns, [*range(13 + 8), 30, 31, 32])  # state and actions, then the estimate
    with pytest.raises(ValueError, match="more of previous_rates than the stage does"):
        added_columns(with_rates, ObservationSettings(kind="heading", action_history=2, rate_history=1, disturbance_tau=0.3))
