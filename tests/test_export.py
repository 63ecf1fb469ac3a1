"""``quadcurr export``: the ONNX model and the compiled C are the controller ``load_policy``
returns, on 10 000 random inputs and in closed-loop flights; bad input is one clear line."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnx
import pandas as pd
import pytest

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.controllers.loading import load_policy
from quadcurr.errors import ConfigError, ExportError, PolicyLoadError
from quadcurr.export import writer
from quadcurr.export.c_source import HEADER_NAME, SOURCE_NAME, render_c
from quadcurr.export.compiled import CFLAGS, CompiledPolicy, c_compiler, compile_library, load_exported
from quadcurr.export.contract import contract_for
from quadcurr.export.onnx_model import OnnxController, build_onnx
from quadcurr.export.parity import max_relative_error, random_inputs
from quadcurr.export.writer import ONNX_NAME, export_policy
from quadcurr.task.observers import ObserverSettings
from quadcurr.vehicle import load_vehicle

ALLOWED_LIBM = {"sinf", "cosf", "sincosf", "tanhf", "atan2f", "sqrtf"}  # gcc fuses sinf + cosf into sincosf


def with_correction(policy: LearnedPolicy, settings: ObserverSettings, vehicle: str = "cf2x") -> LearnedPolicy:
    """``policy`` with a motor correction in its header, as training with ``task.action.observers``
    on ``vehicle`` writes it."""
    trained_on = load_vehicle(vehicle)
    header = dataclasses.replace(
        policy.header,
        action=dataclasses.replace(policy.header.action, observers=settings),
        vehicle=trained_on,
        hover_rpm=trained_on.hover_rpm,
        max_rpm=trained_on.max_rpm,
        control_dt=1 / 30,
    )
    return LearnedPolicy(policy.weights, policy.biases, header)


POLICIES = {
    "paper": lambda make: load_policy("paper"),
    "paper, corrected and shifted": lambda make: with_correction(
        load_policy("paper"), ObserverSettings(horizontal_stiffness=8.0)
    ),
    "heading+memory, lift only, instant motors": lambda make: with_correction(
        make("heading", memory=True), ObserverSettings(torque_tau=None, motor_tau=0.0)
    ),
    "relative, torque only": lambda make: with_correction(
        make("relative", memory=False, seed=2), ObserverSettings(lift_tau=None)
    ),
    "heading+memory, corrected through cf21's thrust curve": lambda make: with_correction(
        make("heading", memory=True, seed=6), ObserverSettings(horizontal_stiffness=8.0), vehicle="cf21"
    ),
    "heading+memory": lambda make: make("heading", memory=True),
    "relative+memory, relu, clipped mean": lambda make: make("relative", True, "relu", bounded_mean=False),
    "heading+memory, three actions kept": lambda make: make("heading", memory=True, seed=3, action_history=3),
    "heading+memory, three rates kept, corrected": lambda make: with_correction(
        make("heading", memory=True, seed=7, action_history=2, rate_history=3), ObserverSettings(), vehicle="cf21"
    ),
    "relative, one rate kept and nothing else": lambda make: make("relative", memory=False, seed=8, rate_history=1),
    "relative, no memory": lambda make: make("relative", memory=False, seed=1),
    "heading+memory, attitude filtered, corrected": lambda make: with_correction(
        make("heading", memory=True, seed=4, attitude_filter_tau=0.1), ObserverSettings()
    ),
    "relative+memory, complementary attitude filter": lambda make: make(
        "relative", memory=True, seed=5, attitude_filter_tau=0.3, attitude_filter_rates=True
    ),
}


@pytest.fixture(params=list(POLICIES))
def policy(request: pytest.FixtureRequest, synthetic_policy) -> LearnedPolicy:
    return POLICIES[request.param](synthetic_policy)


def compiled(policy: LearnedPolicy, vehicle, tmp_path: Path) -> CompiledPolicy:
    export_dir = tmp_path / "c"
    export_dir.mkdir()
    for name, text in render_c(policy, contract_for(policy, policy.vehicle or vehicle, 30), "test").items():
        (export_dir / name).write_text(text)
    return CompiledPolicy(compile_library(export_dir, tmp_path))


def test_onnx_matches_the_policy_on_10000_inputs(policy: LearnedPolicy, vehicle) -> None:
    model = OnnxController(build_onnx(policy, contract_for(policy, policy.vehicle or vehicle, 30)))
    assert max_relative_error(policy, model, model.reset, n=2000, steps=5, seed=3) < 1e-4


def test_c_matches_the_policy_on_10000_inputs(policy: LearnedPolicy, vehicle, tmp_path: Path) -> None:
    controller = compiled(policy, vehicle, tmp_path)
    assert max_relative_error(policy, controller, controller.reset, n=2000, steps=5, seed=4) < 1e-3


def test_the_inputs_reach_saturation_wraparound_and_the_integral_limit(vehicle, synthetic_policy) -> None:
    """The parity inputs are worth something only if they hit the edges."""
    policy = synthetic_policy("heading", memory=True)
    states, targets = random_inputs(np.random.default_rng(0), 2000)
    yaw_error = states[:, 5] - targets[:, 3]
    assert (np.abs(yaw_error) > np.pi).mean() > 0.3  # past the seam
    assert (np.linalg.norm(states[:, :3] - targets[:, :3], axis=1) > 0.3).mean() > 0.2  # position clip
    policy.reset(2000)
    for _ in range(5):
        policy(states, targets)
    assert np.isclose(np.abs(policy._memory.integral), 0.01).mean() > 0.05  # integral at its limit
    unbounded = synthetic_policy("relative", True, "relu", bounded_mean=False)
    contract = contract_for(unbounded, vehicle, 30)
    rpm = unbounded(states, targets)
    assert np.isclose(rpm, contract.rpm_min).mean() > 0.01 and np.isclose(rpm, contract.rpm_max).mean() > 0.01  # clipped at ±1


def test_a_wrong_c_controller_is_caught_and_nothing_is_written(tmp_path: Path, vehicle, monkeypatch) -> None:
    """The export's own parity check can fail: a heading rotation with the wrong sign."""

    def wrong(*args):
        files = render_c(*args)
        files[SOURCE_NAME] = files[SOURCE_NAME].replace("out[1] = -s * v[0]", "out[1] = s * v[0]")
        return files

    monkeypatch.setattr(writer, "render_c", wrong)
    with pytest.raises(ExportError, match="differs from the policy"):
        export_policy(load_policy("paper"), "shipped", vehicle, 30, "c", tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_c_memory_resets(vehicle, tmp_path: Path, synthetic_policy) -> None:
    controller = compiled(synthetic_policy("heading", memory=True), vehicle, tmp_path)
    states, targets = random_inputs(np.random.default_rng(1), 50)
    controller.reset(50)
    first = controller(states, targets)
    assert not np.allclose(controller(states, targets), first)  # the memory changed the answer
    controller.reset(50)
    np.testing.assert_array_equal(controller(states, targets), first)


def test_c_compiles_strict_c99_with_only_the_allowed_libm(tmp_path: Path, vehicle, synthetic_policy) -> None:
    policy = synthetic_policy("heading", memory=True)
    for name, text in render_c(policy, contract_for(policy, vehicle, 30), "test").items():
        (tmp_path / name).write_text(text)
        assert text.isascii()
    obj = tmp_path / "policy.o"
    subprocess.run([c_compiler(), *CFLAGS, "-c", str(tmp_path / SOURCE_NAME), "-o", str(obj)], check=True)
    symbols = subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True, check=True).stdout.split()
    undefined = {s for s in symbols if s != "U"}
    assert undefined <= ALLOWED_LIBM, undefined - ALLOWED_LIBM
    source = (tmp_path / SOURCE_NAME).read_text()
    assert "malloc" not in source and "static const float W0[" in source


def test_onnx_file_names_its_inputs_and_states_its_contract(tmp_path: Path, vehicle, synthetic_policy) -> None:
    policy = synthetic_policy("heading", memory=True)
    manifest = export_policy(policy, "synthetic", vehicle, 30, "onnx", tmp_path / "out")
    model = onnx.load(tmp_path / "out" / ONNX_NAME)
    assert [i.name for i in model.graph.input] == ["state", "target", "memory"]
    assert [o.name for o in model.graph.output] == ["rpm", "memory_out"]
    meta = {p.key: p.value for p in model.metadata_props}
    assert meta["control_hz"] == "30" and "front-right" in meta["motor_order"] and "22 floats" in meta["memory"]
    assert manifest["parity"]["inputs"] == 10_000 and manifest["parity"]["max_relative_rpm_error"] < 1e-4
    multiply_adds = sum(w.size for w in policy.weights)  # 24·32 + 32·32 + 32·4: heading 13, integral 4, action 4, disturbance 3
    assert json.loads((tmp_path / "out" / "export.json").read_text())["contract"]["multiply_adds"] == multiply_adds == 1920


def test_an_existing_export_is_replaced_only_when_asked(tmp_path: Path, vehicle) -> None:
    policy, out = load_policy("paper"), tmp_path / "out"
    export_policy(policy, "shipped", vehicle, 30, "c", out, verify=False)
    with pytest.raises(ConfigError, match="overwrite=true"):
        export_policy(policy, "shipped", vehicle, 30, "onnx", out)
    assert (out / HEADER_NAME).exists()
    export_policy(policy, "shipped", vehicle, 30, "onnx", out, overwrite=True)
    assert (out / ONNX_NAME).exists() and not (out / HEADER_NAME).exists()
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(ConfigError, match="not an earlier export"):
        export_policy(policy, "shipped", vehicle, 30, "c", mine, overwrite=True)
    assert (mine / "notes.txt").read_text() == "keep"


def test_a_policy_at_another_rate_is_refused(vehicle, synthetic_policy) -> None:
    with pytest.raises(PolicyLoadError, match="30 Hz"):
        contract_for(synthetic_policy("heading", memory=True), vehicle, 50)


def cli(tmp_path: Path, command: str, *overrides: str) -> subprocess.CompletedProcess:
    """``quadcurr <command> <overrides>`` run in ``tmp_path``."""
    return subprocess.run(
        [sys.executable, "-m", "quadcurr.cli", command, *overrides], capture_output=True, text=True, timeout=300, cwd=tmp_path
    )


def test_bad_policy_files_are_one_line(tmp_path: Path) -> None:
    (tmp_path / "corrupt.npz").write_bytes(b"not a zip")
    shipped = load_policy("paper")
    wrong = tmp_path / "wrong.npz"
    LearnedPolicy(shipped.weights, shipped.biases, shipped.header).save(wrong)
    with np.load(wrong) as data:
        arrays = dict(data)
    arrays["w1"] = arrays["w1"][:, :10]  # the second layer no longer takes the first's 64 outputs
    np.savez(wrong, **arrays)
    for name, message in (("corrupt.npz", "not a quadcurr policy file"), ("wrong.npz", "layer shapes do not chain")):
        result = cli(tmp_path, "export", f"policy={name}", "out=x")
        assert result.returncode == 2 and message in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
        assert not (tmp_path / "x").exists()
    result = cli(tmp_path, "export", "format=tflite", "out=x")
    assert result.returncode == 2 and "invalid config 'format'" in result.stderr


def test_cli_exports_the_shipped_policy_and_evaluate_flies_it_trial_by_trial(tmp_path: Path) -> None:
    """The round trip: the compiled C in closed loop gives the NumPy policy's results (the
    default policy: integral, four past actions and the motor correction, on cf21)."""
    result = cli(tmp_path, "export", "format=c", "out=exported")
    assert result.returncode == 0, result.stderr
    shipped = load_policy()
    weight_bytes = 4 * sum(w.size + b.size for w, b in zip(shipped.weights, shipped.biases))
    multiply_adds = sum(w.size for w in shipped.weights)
    assert f"{weight_bytes} bytes of float32 weights, {multiply_adds} multiply-adds per step at 30 Hz" in result.stdout
    results = {}
    for name, overrides in {"ppo": [], "exported": ["controller=exported", "policy=exported"]}.items():  # robust, PyBullet
        run = cli(
            tmp_path,
            "evaluate",
            "progress=false",
            "mlflow.enabled=false",
            "scenario.trials=12",
            f"hydra.run.dir={name}",
            *overrides,
        )
        assert run.returncode == 0, run.stderr
        results[name] = pd.read_csv(tmp_path / name / "trials.csv")
    ppo, exported = results["ppo"], results["exported"]
    assert (ppo.success == exported.success).all()
    assert (ppo.settling_time_s - exported.settling_time_s).abs().max() <= 1 / 30 + 1e-9


def test_exported_controller_needs_an_export_directory(tmp_path: Path) -> None:
    with pytest.raises(PolicyLoadError, match="no exported C controller"):
        load_exported(tmp_path)


def test_cli_exports_a_policy_with_a_motor_correction_and_it_flies_as_evaluate_observers(tmp_path: Path) -> None:
    """``observers=`` exports what ``evaluate observers=`` flies: with 10 % less thrust
    (where the paper's policy alone meets the spec in no trial) the compiled C gives the same
    trials, and the manifest states the correction. 60 trials: 12 could not tell a policy at
    90 % from one at 83 % (the paper's policy: 91–93 % over 60, 100 and 300 trials)."""
    result = cli(tmp_path, "export", "policy=paper", "format=c", "out=exported", "observers={horizontal_stiffness:8}")
    assert result.returncode == 0, result.stderr
    manifest = json.loads((tmp_path / "exported" / "export.json").read_text())
    assert manifest["contract"]["observers"]["horizontal_stiffness"] == 8
    assert manifest["contract"]["rpm_min"] == 0 and "observers" in manifest["contract"]["memory"]
    common = ["progress=false", "mlflow.enabled=false", "scenario.trials=60", "sim.backend=vector", "dynamics=weak_motors"]
    results = {}
    for name, overrides in {
        "observed": ["policy=paper", "observers={horizontal_stiffness: 8}"],
        "exported": ["controller=exported", "policy=exported"],
    }.items():
        run = cli(tmp_path, "evaluate", *common, f"hydra.run.dir={name}", *overrides)
        assert run.returncode == 0, run.stderr
        results[name] = pd.read_csv(tmp_path / name / "trials.csv")
    observed, exported = results["observed"], results["exported"]
    assert observed.success.mean() >= 0.9
    assert (observed.success == exported.success).all()
    assert (observed.settling_time_s - exported.settling_time_s).abs().max() <= 1 / 30 + 1e-9


def test_a_correction_is_not_added_to_a_policy_that_has_one(tmp_path: Path) -> None:
    corrected = load_policy("paper").with_correction(ObserverSettings(), load_vehicle(), 1 / 30)
    corrected.save(tmp_path / "corrected.npz")
    result = cli(tmp_path, "export", "policy=corrected.npz", "observers={}", "out=x")
    assert (
        result.returncode == 2 and "invalid config 'observers'" in result.stderr and "corrects its RPMs itself" in result.stderr
    )
    assert not (tmp_path / "x").exists()


def test_a_correction_is_exported_only_for_the_vehicle_it_models(vehicle) -> None:
    corrected = load_policy("paper").with_correction(ObserverSettings(), vehicle, 1 / 30)
    other = dataclasses.replace(vehicle, inertia=tuple(1.1 * i for i in vehicle.inertia))  # same hover RPM
    with pytest.raises(PolicyLoadError, match="models its own vehicle"):
        contract_for(corrected, other, 30)
    assert contract_for(corrected, vehicle, 30).observers == dataclasses.asdict(ObserverSettings())


def test_the_onnx_correction_memory_is_the_contracts_part() -> None:
    from quadcurr.export.contract import MEMORY_PARTS
    from quadcurr.export.onnx_model import CORRECTION_MEMORY

    assert sum(width for _, width in CORRECTION_MEMORY) == MEMORY_PARTS["observers"][0]
