"""Bad configuration values fail before anything runs, naming the key."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from quadcurr.config import load_domain, load_environment
from quadcurr.errors import ConfigError
from quadcurr.training.curriculum import load_plan


def test_packaged_configs_compose_and_validate(composer) -> None:
    cfg = composer("bench")
    vehicle, sim, task = load_environment(cfg)
    assert vehicle.hover_rpm == pytest.approx(14468.4, abs=0.1)
    assert sim.substeps == 8 and task.episode_s == 5.0
    assert load_domain(cfg.domain, "domain").position.radius == 2.0


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("domain.position.radius=-1", "domain.position.radius"),
        ("domain.roll_deg=[10,-10]", "domain.roll_deg"),
        ("domain.position.shape=sphere", "domain.position.shape"),
        ("sim.backend=gpu", "sim.backend"),
        ("sim.control_hz=7", "sim.control_hz"),
        ("vehicle.mass=0", "vehicle.mass"),
        ("task.reward.delta_p=-0.1", "task.reward.delta_p"),
        ("task.reward.action_rate_weight=-1", "task.reward.action_rate_weight"),
        ("+task.bogus=1", "task.bogus"),
        ("task.episode_s=fast", "task.episode_s"),
        ("task.observation.kind=pixels", "task.observation.kind"),
        ("task.action.observers={motor_tau:-0.1}", "task.action.observers.motor_tau"),
        ("task.action.observers={speed:1}", "task.action.observers.speed"),
        ("task.action.observers={lift_tau:null,horizontal_stiffness:8}", "task.action.observers.horizontal_stiffness"),
    ],
)
def test_bad_values_name_their_key(composer, override: str, key: str) -> None:
    cfg = composer("bench", [override])
    with pytest.raises(ConfigError) as info:
        load_environment(cfg)
        load_domain(cfg.domain, "domain")
    assert info.value.key == key
    assert key in str(info.value)


def test_the_vehicle_config_is_the_one_source_of_its_parameters(composer) -> None:
    """No value is repeated as a code default: a Vehicle needs every one from the config, and
    ``load_vehicle`` (outside Hydra) is what ``vehicle=cf2x`` composes."""
    from quadcurr.vehicle import Vehicle, load_vehicle

    with pytest.raises(TypeError):
        Vehicle()  # type: ignore[call-arg]
    composed, _, _ = load_environment(composer("bench"))
    assert load_vehicle("cf2x") == composed
    cfg = composer("bench", ["+vehicle.arm=0.04"])
    with pytest.raises(ConfigError, match=r"vehicle\.arm"):
        load_environment(cfg)


def test_bench_rejects_unknown_top_level_keys() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "quadcurr.cli", "bench", "+foo=1"], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 2 and "invalid config 'foo': unknown key" in result.stderr


def test_bench_needs_a_timed_rollout_and_says_so_before_measuring() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "quadcurr.cli", "bench", "ppo_rollouts=0"], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 2 and "invalid config 'ppo_rollouts'" in result.stderr
    assert result.stdout == ""  # nothing was measured


def test_wrong_number_of_motors(composer) -> None:
    cfg = composer("bench", ["vehicle.motors=[{x: 0.03, y: 0.0, spin: 1}, {x: -0.03, y: 0.0, spin: -1}]"])
    with pytest.raises(ConfigError, match=r"vehicle\.motors.*4 motors"):
        load_environment(cfg)


def test_annulus_needs_inner_below_outer(composer) -> None:
    cfg = composer("bench", ["domain.position.shape=annulus", "+domain.position.inner_radius=3.0"])
    with pytest.raises(ConfigError, match=r"domain\.position\.inner_radius"):
        load_domain(cfg.domain, "domain")


def test_cli_reports_bad_config_in_one_line_and_exits_2() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "quadcurr.cli", "bench", "sim.backend=gpu"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "invalid config 'sim.backend'" in result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout == ""


@pytest.mark.parametrize("folder", ["crazyflie", "paper"])
def test_each_shipped_policy_was_trained_by_todays_config(composer, folder: str) -> None:
    """`quadcurr train` with the overrides its provenance records (the paper's: `quadcurr
    train`'s default, seed 0) composes the very config each shipped policy was trained with, and that
    config validates: the shipped files cannot drift from the code."""
    import json
    from pathlib import Path

    from omegaconf import OmegaConf

    from quadcurr.training.curriculum import load_plan

    here = Path(__file__).parent.parent / "quadcurr" / "pretrained" / folder
    shipped = OmegaConf.load(here / "config.yaml")
    load_plan(shipped)
    overrides = json.loads((here / "provenance.json").read_text())["overrides"]
    composed = OmegaConf.to_container(composer("train", overrides), resolve=True)
    assert composed == OmegaConf.to_container(shipped, resolve=True)


def test_bench_reports_the_ppo_loop_against_its_update_ceiling(tmp_path: Path) -> None:
    out = tmp_path / "bench.json"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "quadcurr.cli",
            "bench",
            f"out={out}",
            "min_seconds=0.1",
            "vector_n_envs=[64]",
            "ppo_rollouts=1",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    report = json.loads(out.read_text())
    for preset in ("paper", "tuned"):
        row = report["ppo"][preset]
        assert row["samples_per_s"] > 0 and row["update_ceiling_samples_per_s"] > 0
        assert row["fraction_of_ceiling"] == pytest.approx(row["samples_per_s"] / row["update_ceiling_samples_per_s"])
        assert 0 < row["collection_share"] < 1
    assert report["machine"]["cores"] >= 1 and report["machine"]["torch"].startswith("2.")


SEARCHED_STEP = (9.627577997559938e-4, 0.1257, 2.671044162657764e-3)  # learning rate, clip, entropy
PAPER_STEP = (3.0e-4, 0.2, 0.0)


@pytest.mark.parametrize(
    "overrides, step, rollout",
    [
        ([], SEARCHED_STEP, (512, 32)),  # make train
        (["ppo=paper"], PAPER_STEP, (4, 2048)),
        (["curriculum=sim2real"], PAPER_STEP, (256, 64)),  # kept as it was measured
    ],
)
def test_ppo_fast_takes_the_searched_step_and_wide_rollouts_and_the_measured_curricula_keep_theirs(
    composer, overrides, step, rollout
) -> None:
    stages = load_plan(composer("train", overrides)).stages
    steps = {(s.ppo.learning_rate, s.ppo.clip_range, s.ppo.ent_coef) for s in stages if s.name != "lag_memory"}
    assert steps == {step}
    assert {(s.ppo.n_envs, s.ppo.n_steps) for s in stages} == {rollout}  # drones × steps per rollout


@pytest.mark.parametrize("config_name", ["train", "evaluate", "compare"])
def test_runs_started_within_the_same_second_get_folders_of_their_own(composer, config_name) -> None:
    """Output folders are named to the microsecond: two evaluations launched together (a script,
    a shell loop) once wrote into one folder, each overwriting the other's trials."""
    from hydra import compose
    from omegaconf import OmegaConf

    folders = [OmegaConf.select(compose(config_name, return_hydra_config=True), "hydra.run.dir") for _ in range(2)]
    assert folders[0] != folders[1], folders


def test_the_older_out_flag_becomes_the_out_override() -> None:
    from quadcurr.cli import _flags_to_overrides

    assert _flags_to_overrides(["--out", "a.json", "seed=1"], ("out",)) == ["out=a.json", "seed=1"]
    assert _flags_to_overrides(["--out=b.json"], ("out",)) == ["out=b.json"]


@pytest.mark.parametrize(
    ("command", "old", "new", "node"),
    [("train", "ppo=fast", "ppo=tuned", "ppo"), ("evaluate", "controller=pid_robust", "controller=pid_observers", "controller")],
)
def test_an_old_option_name_warns_and_composes_what_the_new_one_does(composer, command, old, new, node) -> None:
    from omegaconf import OmegaConf

    from quadcurr.renamed import pop_renamed_options

    renamed = composer(command, [old])
    with pytest.warns(FutureWarning, match=f"{old} is now {new}"):
        pop_renamed_options(renamed)
    assert OmegaConf.to_container(renamed[node]) == OmegaConf.to_container(composer(command, [new])[node])
