"""The Crazyflie firmware app (deploy/crazyflie), compiled on the host against the firmware's
types and flown in quadcurr's simulator: the firmware's view of a state becomes the policy's
state, RPMs become the firmware's normalized motor forces, and the app flies like the policy."""

from __future__ import annotations

import ctypes
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from quadcurr.controllers.loading import load_policy
from quadcurr.evaluation.rollout import draw_mismatch, fly
from quadcurr.export.c_source import render_c
from quadcurr.export.compiled import c_compiler, compile_c
from quadcurr.export.contract import contract_for
from quadcurr.sim import make_simulator
from quadcurr.sim.base import SimSettings
from quadcurr.sim.rotations import euler_to_matrix, euler_to_quat, wrap_angle
from quadcurr.task.dynamics import load_dynamics
from quadcurr.task.observers import ObserverSettings
from quadcurr.vehicle import Vehicle, load_vehicle

REPO = Path(__file__).resolve().parent.parent
APP = REPO / "deploy" / "crazyflie" / "src"
STUB = Path(__file__).resolve().parent / "crazyflie"
THRUST_MAX = 0.12  # N per motor, the firmware's platform_defaults_cf2.h
CONTROL_HZ = 30


def app_sources(policy, vehicle, folder: Path, shim: str) -> list[Path]:
    """The app's sources, ``policy`` exported into ``folder/policy`` (where the app includes
    it from) and a test shim."""
    (folder / "policy").mkdir(parents=True)
    for name, text in render_c(policy, contract_for(policy, vehicle, CONTROL_HZ), "test").items():
        (folder / "policy" / name).write_text(text)
    return [APP / "quadcurr_controller.c", APP / "quadcurr_convert.c", folder / "policy" / "quadcurr_policy.c", STUB / shim]


def build_app(policy, vehicle, folder: Path) -> ctypes.CDLL:
    """The app, the exported policy and the test shim as one host library."""
    sources = app_sources(policy, vehicle, folder, "sil_shim.c")
    library = folder / "libapp.so"
    compile_c(sources, library, STUB / "firmware_stub", ("-shared", "-fPIC", "-I", str(folder)))
    lib = ctypes.CDLL(str(library))
    floats = np.ctypeslib.ndpointer(np.float32, flags="C_CONTIGUOUS")
    lib.sil_step.argtypes = [floats, floats, floats, floats, floats, ctypes.c_int, ctypes.c_uint32, floats]
    convert = lib.quadcurr_state_from_estimate
    convert.argtypes = [floats, floats, floats, floats, floats]
    lib.quadcurr_normalized_force.argtypes = [ctypes.c_float, ctypes.c_float]
    lib.quadcurr_normalized_force.restype = ctypes.c_float
    return lib


def firmware_view(state: np.ndarray) -> tuple[np.ndarray, ...]:
    """What the firmware's estimator reports for a true state: the body-to-world quaternion
    (x, y, z, w), position and velocity in the world frame, the gyro's body rates in deg/s."""
    rotation = euler_to_matrix(state[3:6])
    gyro = np.degrees(rotation.T @ state[9:12])
    return tuple(np.asarray(v, np.float32) for v in (euler_to_quat(state[3:6]), state[0:3], state[6:9], gyro))


class AppController:
    """The app as a quadcurr controller for one drone: each call is the stabilizer step at
    which a new control period begins, so the app runs its policy exactly once per call."""

    name = "crazyflie-app"

    def __init__(self, lib: ctypes.CDLL, vehicle: Vehicle) -> None:
        self.lib, self.vehicle, self.calls = lib, vehicle, 0

    def reset(self, n: int) -> None:
        assert n == 1, "the app flies one drone"
        self.lib.sil_init()
        self.calls = 0

    def __call__(self, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
        step = math.ceil(self.calls * 1000 / CONTROL_HZ)
        self.calls += 1
        forces = np.zeros(4, np.float32)
        setpoint = np.array([*targets[0, :3], np.degrees(targets[0, 3])], np.float32)
        self.lib.sil_step(*firmware_view(states[0]), setpoint, 1, step, forces)
        assert np.all(forces >= 0), "the app must command normalized forces"
        return self.vehicle.thrust.rpm(forces.astype(np.float64) * THRUST_MAX)[None]


@pytest.fixture
def app(vehicle, tmp_path: Path) -> ctypes.CDLL:
    return build_app(load_policy("paper"), vehicle, tmp_path)


def random_flight_state(rng: np.random.Generator) -> np.ndarray:
    """A state anywhere a flight can be: positions, tilts to 80°, any yaw, fast rates."""
    return np.concatenate(
        [
            rng.uniform(-3, 3, 3),
            rng.uniform(-1.4, 1.4, 2),
            rng.uniform(-np.pi, np.pi, 1),
            rng.uniform(-3, 3, 3),
            rng.uniform(-10, 10, 3),
        ]
    )


def test_the_estimate_converts_back_to_the_policy_state(app) -> None:
    rng = np.random.default_rng(0)
    for _ in range(500):
        state = random_flight_state(rng)
        converted = np.zeros(12, np.float32)
        app.quadcurr_state_from_estimate(*firmware_view(state), converted)
        error = converted - state
        error[3:6] = wrap_angle(error[3:6])
        assert np.max(np.abs(error[:9])) < 2e-5 and np.max(np.abs(error[9:])) < 1e-4 * (1 + np.abs(state[9:]).max())


def test_thrust_becomes_the_normalized_force(app, vehicle) -> None:
    hover = app.quadcurr_normalized_force(vehicle.weight_per_motor, THRUST_MAX)
    assert hover == pytest.approx(vehicle.mass * vehicle.gravity / 4 / THRUST_MAX, rel=1e-6)  # a quarter of the weight
    assert app.quadcurr_normalized_force(1.0, THRUST_MAX) == 1.0
    assert app.quadcurr_normalized_force(-0.01, THRUST_MAX) == 0.0


def test_the_app_runs_its_policy_once_per_control_period_and_resets_between_flights(
    vehicle, tmp_path: Path, synthetic_policy
) -> None:
    policy = synthetic_policy("heading", memory=True)
    lib = build_app(policy, vehicle, tmp_path)
    state = np.array([0.05, -0.02, 0.97, 0.02, -0.01, 0.3, 0.1, 0.0, -0.1, 0.2, 0.1, -0.3])
    target = np.array([0.0, 0.0, 1.0, 0.0], np.float32)
    lib.sil_init()
    forces = [np.zeros(4, np.float32) for _ in range(4)]
    lib.sil_step(*firmware_view(state), target, 1, 0, forces[0])
    lib.sil_step(*firmware_view(state), target, 1, 20, forces[1])  # same 33 ms period: held
    lib.sil_step(*firmware_view(state), target, 1, 34, forces[2])  # the next period: the memory moved on
    np.testing.assert_array_equal(forces[0], forces[1])
    assert not np.allclose(forces[0], forces[2])
    off = np.zeros(4, np.float32)
    lib.sil_step(*firmware_view(state), target, 0, 40, off)  # no position setpoint: motors off …
    np.testing.assert_array_equal(off, 0.0)
    lib.sil_step(*firmware_view(state), target, 1, 67, forces[3])  # … and a fresh start after it
    np.testing.assert_allclose(forces[3], forces[0], rtol=1e-6)
    policy.reset(1)
    expected = policy(state, target.astype(np.float64))
    np.testing.assert_allclose(vehicle.thrust.rpm(forces[0] * THRUST_MAX), expected, rtol=1e-4)


def test_the_app_flies_like_the_policy(app, vehicle) -> None:
    """Closed loop in the simulator through the firmware's conventions: the app's trajectory
    is the NumPy policy's to within float32 rounding."""
    settings = SimSettings(backend="vector")
    starts = np.array([[0.8, -0.6, 1.5, 0.2, -0.15, 2.0, 0.5, -0.3, 0.2, 1.0, -1.0, 0.5]])
    target = np.array([[0.0, 0.0, 1.0, -2.5]])  # a yaw across the ±π seam from the start
    steps = 5 * CONTROL_HZ
    ours = fly(make_simulator(vehicle, settings, 1), AppController(app, vehicle), starts, target, steps)
    reference = fly(make_simulator(vehicle, settings, 1), load_policy("paper"), starts, target, steps)
    assert np.max(np.abs(ours.states[0, :, :3] - reference.states[0, :, :3])) < 1e-3
    final = ours.states[0, -1]
    assert np.linalg.norm(final[:3] - target[0, :3]) < 0.025 and abs(wrap_angle(final[5] - target[0, 3])) < np.radians(2)


def test_the_app_with_a_motor_correction_flies_like_the_observed_policy_on_weak_motors(vehicle, tmp_path: Path, composer) -> None:
    """An export with the observers' correction (``quadcurr export observers=...``) holds
    10 % less thrust on the vehicle as the policy it came from does."""
    settings = SimSettings(backend="vector")
    corrected = load_policy("paper").with_correction(ObserverSettings(horizontal_stiffness=8.0), vehicle, 1 / CONTROL_HZ)
    app = build_app(corrected, vehicle, tmp_path)
    starts = np.array([[0.8, -0.6, 1.5, 0.2, -0.15, 2.0, 0.5, -0.3, 0.2, 1.0, -1.0, 0.5]])
    target = np.array([[0.0, 0.0, 1.0, -2.5]])
    steps = 5 * CONTROL_HZ
    weak = draw_mismatch(
        load_dynamics(composer("evaluate", ["dynamics=weak_motors"]).dynamics, "dynamics"), 1, 0, steps, load_vehicle()
    )
    ours = fly(make_simulator(vehicle, settings, 1), AppController(app, vehicle), starts, target, steps, mismatch=weak)
    reference = fly(make_simulator(vehicle, settings, 1), corrected, starts, target, steps, mismatch=weak)
    assert np.max(np.abs(ours.states[0, :, :3] - reference.states[0, :, :3])) < 1e-3
    assert np.linalg.norm(ours.states[0, -1, :3] - target[0, :3]) < 0.025


FIRMWARE = os.environ.get("CRAZYFLIE_FIRMWARE")
FIRMWARE_INCLUDES = [
    "src/modules/interface",
    "src/modules/interface/controller",
    "src/hal/interface",
    "src/utils/interface",
    "src/utils/interface/lighthouse",
    "src/platform/interface",
    "src/config",
    "src/drivers/interface",
]


@pytest.mark.skipif(not FIRMWARE, reason="set CRAZYFLIE_FIRMWARE to a crazyflie-firmware checkout")
def test_the_app_drives_the_firmwares_own_power_distribution(vehicle, tmp_path: Path) -> None:
    """The real headers and power_distribution_quadrotor.c: each motor's thrust command is the
    policy's thrust curve at its RPMs (the firmware's FreeRTOS is the one stand-in left, with a minimal
    autoconf.h for a Crazyflie 2.1+ with battery-compensated thrust)."""
    base = Path(FIRMWARE)
    (tmp_path / "autoconf.h").write_text(
        "#define CONFIG_PLATFORM_CF2 1\n#define CONFIG_CRAZYFLIE_21_PLUS 1\n#define CONFIG_ENABLE_THRUST_BAT_COMPENSATED 1\n#define CONFIG_CONTROLLER_OOT 1\n"
    )
    policy = load_policy("paper")
    sources = app_sources(policy, vehicle, tmp_path, "firmware_shim.c")
    includes = [f"-I{base / d}" for d in FIRMWARE_INCLUDES] + [
        f"-I{tmp_path}",
        f"-I{STUB / 'firmware_stub'}",
        "-include",
        "autoconf.h",
    ]
    firmware_object = tmp_path / "power_distribution.o"  # the firmware's code, with its own warnings
    subprocess.run(
        [
            c_compiler(),
            "-std=gnu11",
            "-O2",
            "-fPIC",
            "-c",
            *includes,
            str(base / "src/modules/src/power_distribution_quadrotor.c"),
            "-o",
            str(firmware_object),
        ],
        check=True,
    )
    library = tmp_path / "libfirmware.so"
    compile_c([*sources, firmware_object], library, tmp_path, ("-shared", "-fPIC", "-std=gnu11", *includes))
    lib = ctypes.CDLL(str(library))
    floats = np.ctypeslib.ndpointer(np.float32, flags="C_CONTIGUOUS")
    lib.firmware_step.argtypes = [floats, floats, floats, floats, floats, ctypes.c_uint32, np.ctypeslib.ndpointer(np.int32)]
    state = np.array([0.3, -0.2, 1.1, 0.05, -0.04, 1.0, 0.2, 0.1, -0.1, 0.3, -0.2, 0.1])
    thrust = np.zeros(4, np.int32)
    lib.firmware_step(*firmware_view(state), np.array([0, 0, 1, 0], np.float32), 0, thrust)
    policy.reset(1)
    expected_force = vehicle.thrust.thrust(policy(state, np.array([0.0, 0.0, 1.0, 0.0])))
    np.testing.assert_allclose(thrust / 65535 * 0.12, expected_force, rtol=1e-3)
