"""The exported controller on the Crazyflie's processor: cross-compiled for the STM32F405's
Cortex-M4F with the firmware's flags and run in QEMU's STM32F405 machine (``make test-mcu``,
which installs the toolchain), for both shipped policies: the paper's and the default, the
largest network a preset trains (the integral, past actions and rates, the lift and torque
observers). Against ``load_policy`` and against the host's build, on 10 000
random inputs, on inputs at every branch's edge, and on 100 closed-loop flights of 150 steps
replayed with the memory carried; the Crazyflie app's conversions too.

Tolerances, relative RPM: against ``load_policy`` (float64) the export's own 1e-3 (float32
through the network; measured 2e-7 to 3e-6). Against the host build, both float32, only libm's
``tanhf``/``atan2f``/``sincosf`` and the FPU's rounding differ, a few ulps carried through two
layers: 1e-4. A flipped branch (the ±π seam, a clip, the integral zone, a saturated motor) moves
an RPM by far more than either, and the maximum, not a mean, is what is bounded.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from domains import OMEGA3
from test_crazyflie_app import THRUST_MAX, build_app, firmware_view, random_flight_state

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.controllers.loading import load_policy
from quadcurr.errors import ExportError
from quadcurr.evaluation.rollout import fly
from quadcurr.export import mcu
from quadcurr.export.c_source import render_c
from quadcurr.export.compiled import CompiledPolicy, compile_library
from quadcurr.export.contract import contract_for
from quadcurr.export.parity import random_inputs, relative_rpm_error
from quadcurr.export.writer import PARITY_TOLERANCE, export_policy
from quadcurr.sim import SimSettings, make_simulator

pytestmark = pytest.mark.mcu

REPO = Path(__file__).resolve().parent.parent
CONVERT = REPO / "deploy" / "crazyflie" / "src" / "quadcurr_convert.c"
AGAINST_POLICY = PARITY_TOLERANCE["c"]
AGAINST_HOST = 1e-4
RANDOM_INPUTS, SEQUENCES, SEQUENCE_STEPS = 10_000, 100, 150


@pytest.fixture(scope="module")
def toolchain() -> mcu.Toolchain:
    return mcu.Toolchain.required()


def export_c(policy: LearnedPolicy, folder: Path) -> Path:
    folder.mkdir(parents=True)
    for name, text in render_c(policy, contract_for(policy, policy.vehicle, 30), "test").items():
        (folder / name).write_text(text)
    return folder


def edge_inputs(policy: LearnedPolicy) -> tuple[np.ndarray, np.ndarray]:
    """States on both sides of every branch: the yaw error at ±π ± δ, the position error at
    the clip radius and the integral zone ± δ (four rows per δ, in that order), and far starts
    that saturate the motors."""
    observation = policy.header.observation
    deltas = np.array([-1e-2, -1e-4, -1e-5, 1e-5, 1e-4, 1e-2])
    rows = []
    for d in deltas:
        for yaw_error in (np.pi + d, -np.pi + d):
            rows.append([0.01, -0.02, 1.0, 0.02, -0.01, yaw_error, 0, 0, 0, 0, 0, 0])
        for radius in (observation.clip_position, observation.integral_zone or 0.1):
            rows.append([(radius + d) * 0.6, (radius + d) * 0.8, 1.0, 0, 0, 0.3, 0.1, 0, 0, 0, 0, 0])
    rows += [[3.0, -3.0, 0.2, 1.2, -1.2, 3.0, 3, -3, 3, 10, -10, 10], [-3, 3, 3, -1.2, 1.2, -3, -3, 3, -3, -10, 10, -10]]
    states = np.array(rows, float)
    return states, np.tile([0.0, 0.0, 1.0, 0.0], (len(states), 1))


def closed_loop_sequences(policy: LearnedPolicy, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(SEQUENCES, SEQUENCE_STEPS, 12) states of the policy's own flights from Ω3 starts on its
    vehicle, and their targets (yaws across ±π)."""
    rng = np.random.default_rng(seed)
    starts = OMEGA3.sample(rng, SEQUENCES)
    targets = np.column_stack([rng.uniform(-0.5, 0.5, (SEQUENCES, 2)), np.ones(SEQUENCES), rng.uniform(-np.pi, np.pi, SEQUENCES)])
    sim = make_simulator(policy.vehicle, SimSettings(backend="vector"), SEQUENCES)
    return fly(sim, policy, starts, targets, SEQUENCE_STEPS - 1).states, targets


def replay(step, reset, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Each sequence from a reset, its memory carried step to step: (sequences, steps, 4)."""
    out = np.zeros((*states.shape[:2], 4))
    for i in range(len(states)):
        reset(1)
        for k in range(states.shape[1]):
            out[i, k] = step(states[i, k][None], targets[i][None])[0]
    return out


@pytest.fixture(scope="module", params=["paper", "crazyflie"])
def on_mcu(request, toolchain, tmp_path_factory) -> dict:
    """One emulator run per policy: the random inputs (each after a reset), the edge inputs,
    then the closed-loop sequences; with the host build and load_policy beside it."""
    policy = load_policy(request.param)
    work = tmp_path_factory.mktemp(request.param)
    export = export_c(policy, work / "export")
    build = mcu.build_image(export, work / "mcu", toolchain, CONVERT)
    states, targets = random_inputs(np.random.default_rng(0), RANDOM_INPUTS)
    edge_states, edge_targets = edge_inputs(policy)
    sequences, sequence_targets = closed_loop_sequences(policy)
    program = mcu.Program()
    for state, target in zip(np.concatenate([states, edge_states]), np.concatenate([targets, edge_targets]), strict=True):
        program.reset()
        program.step(state, target)
    for i in range(SEQUENCES):
        program.reset()
        for k in range(SEQUENCE_STEPS):
            program.step(sequences[i, k], sequence_targets[i])
    answers = mcu.run_program(toolchain, build, program, work / "mcu")
    host = CompiledPolicy(compile_library(export, work))
    expected, on_host = {}, {}
    for name, controller in (("policy", policy), ("host", host)):
        singles = replay(
            controller, controller.reset, np.concatenate([states, edge_states])[:, None], np.concatenate([targets, edge_targets])
        )
        flights = replay(controller, controller.reset, sequences, sequence_targets)
        (expected if name == "policy" else on_host).update(singles=singles[:, 0], flights=flights.reshape(-1, 4))
    n = RANDOM_INPUTS + len(edge_states)
    return {
        "policy": policy,
        "build": build,
        "answers": answers,
        "mcu": {"singles": answers.rpm[:n], "flights": answers.rpm[n:]},
        "expected": expected,
        "host": on_host,
        "edges": slice(RANDOM_INPUTS, n),
    }


def test_the_mcu_agrees_with_load_policy_and_the_host_build(on_mcu) -> None:
    hover = on_mcu["policy"].header.hover_rpm
    report = {}
    for part in ("singles", "flights"):
        report[part] = {
            "mcu_vs_policy": relative_rpm_error(on_mcu["mcu"][part], on_mcu["expected"][part], hover),
            "host_vs_policy": relative_rpm_error(on_mcu["host"][part], on_mcu["expected"][part], hover),
            "mcu_vs_host": relative_rpm_error(on_mcu["mcu"][part], on_mcu["host"][part], hover),
        }
        assert report[part]["mcu_vs_policy"] < AGAINST_POLICY, report
        assert report[part]["host_vs_policy"] < AGAINST_POLICY, report
        assert report[part]["mcu_vs_host"] < AGAINST_HOST, report
    edges = on_mcu["edges"]
    assert relative_rpm_error(on_mcu["mcu"]["singles"][edges], on_mcu["host"]["singles"][edges], hover) < AGAINST_HOST
    assert len(on_mcu["mcu"]["flights"]) == SEQUENCES * SEQUENCE_STEPS
    print(report)


def test_the_mcu_thrust_is_the_vehicles_curve(on_mcu) -> None:
    answers, policy = on_mcu["answers"], on_mcu["policy"]
    np.testing.assert_allclose(answers.thrust, policy.vehicle.thrust.thrust(answers.rpm), rtol=1e-5, atol=1e-7)


def test_the_cost_on_the_mcu_is_measured_and_fits_the_stabilizer_tick(on_mcu, toolchain) -> None:
    cost = mcu.cost(toolchain, on_mcu["build"], on_mcu["answers"])
    print(cost)
    assert 0 < cost["flash_bytes"] < 1024 * 1024 and 0 <= cost["ram_bytes"] < 192 * 1024
    assert cost["memory_struct_bytes"] > 0 and cost["stack_bytes_measured"] >= cost["stack_bytes_step_frame"] > 0
    multiply_adds = contract_for(on_mcu["policy"], on_mcu["policy"].vehicle, 30).multiply_adds
    assert cost["instructions_per_step_mean"] > 2 * multiply_adds  # two loads and a multiply-add each, at least
    assert cost["step_us_at_168mhz"] == pytest.approx(cost["instructions_per_step_max"] * 2 / 168, rel=1e-3)
    assert cost["stabilizer_period_share"] < 1.0


def test_the_app_conversions_agree_with_the_host(toolchain, tmp_path: Path) -> None:
    policy = load_policy("paper")
    build = mcu.build_image(export_c(policy, tmp_path / "export"), tmp_path / "mcu", toolchain, CONVERT)
    app = build_app(policy, policy.vehicle, tmp_path / "host")
    rng = np.random.default_rng(3)
    program, views, thrusts = mcu.Program(), [], rng.uniform(-0.02, 0.15, 200)
    for _ in range(500):
        views.append(firmware_view(random_flight_state(rng)))
        program.convert(*views[-1])
    for thrust in thrusts:
        program.force(thrust, THRUST_MAX)
    answers = mcu.run_program(toolchain, build, program, tmp_path / "mcu")
    host_states = np.zeros((len(views), 12), np.float32)
    for i, view in enumerate(views):
        app.quadcurr_state_from_estimate(*view, host_states[i])
    np.testing.assert_allclose(answers.states, host_states, rtol=1e-5, atol=1e-6)
    host_forces = np.array([app.quadcurr_normalized_force(float(t), THRUST_MAX) for t in thrusts], np.float32)
    np.testing.assert_allclose(answers.forces, host_forces, rtol=1e-6)
    assert answers.forces.min() == 0.0 and answers.forces.max() == 1.0  # both clamps reached


def test_a_soft_float_build_and_a_wrong_sign_are_caught(toolchain, tmp_path: Path) -> None:
    """What the check must not let through: an image that does not use the FPU's calling
    convention, and a controller with one flipped sign."""
    policy = load_policy("paper")
    export = export_c(policy, tmp_path / "export")
    soft = [flag for flag in mcu.FIRMWARE_FLAGS if not flag.startswith(("-mfloat-abi", "-mfpu"))] + ["-mfloat-abi=soft"]
    soft_build = mcu.build_image(export, tmp_path / "soft", toolchain, flags=tuple(soft))
    assert not mcu.hard_float(toolchain, soft_build.elf)
    assert mcu.hard_float(toolchain, mcu.build_image(export, tmp_path / "hard", toolchain).elf)

    source = export / "quadcurr_policy.c"
    text = source.read_text()
    planted, count = re.subn(
        r"const float yaw_error = wrapf\(yaw - goal\[3\]\);", "const float yaw_error = wrapf(goal[3] - yaw);", text
    )
    assert count == 1
    source.write_text(planted)
    wrong = mcu.build_image(export, tmp_path / "wrong", toolchain)
    states, targets = random_inputs(np.random.default_rng(1), 200)
    program = mcu.Program()
    for state, target in zip(states, targets, strict=True):
        program.reset()
        program.step(state, target)
    answers = mcu.run_program(toolchain, wrong, program, tmp_path / "wrong")
    expected = replay(policy, policy.reset, states[:, None], targets)[:, 0]
    assert relative_rpm_error(answers.rpm, expected, policy.header.hover_rpm) > 10 * AGAINST_POLICY


def test_export_writes_the_mcu_cost_and_refuses_one_that_does_not_fit(toolchain, tmp_path: Path) -> None:
    policy = load_policy("paper")
    manifest = export_policy(policy, "shipped", policy.vehicle, 30, "c", tmp_path / "fits")
    figures = manifest["mcu"]
    assert figures["flash_bytes"] > 0 and figures["step_us_at_168mhz"] > 0
    assert figures["stabilizer_period_share"] <= manifest["mcu_limit_share"]
    with pytest.raises(ExportError, match="µs per step on the STM32F405"):
        export_policy(policy, "shipped", policy.vehicle, 30, "c", tmp_path / "too_slow", mcu_share=0.01)
    assert not (tmp_path / "too_slow").exists()
