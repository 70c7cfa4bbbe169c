"""One validator per package, and every package's takes the same values: an int
field a Python or NumPy integer, a number field a finite Python or NumPy real;
never a bool, NaN, an infinity or a string. NumPy scalars are stored as the
Python value, so that a config's JSON and key do not depend on where a value
came from."""

import dataclasses
import math
import pathlib

import numpy as np
import pytest

import arena
import neural
import render
from runs.cli import checks
from runs.errors import UserError
from runs.experiments.stage import Scene
from runs.experiments.trial import TrialConfig
from runs.fidelity.bank import BankSpec

ROOT = pathlib.Path(__file__).resolve().parents[1]

CONFIGS = {  # class -> the prefix its errors name a field with
    TrialConfig: "", Scene: "", BankSpec: "",
    arena.ArenaConfig: "ArenaConfig.", arena.BehaviourParams: "BehaviourParams.",
    arena.EventRules: "EventRules.",
    render.Camera: "Camera.", render.Shading: "Shading.",
    neural.RetinaParams: "retina.", neural.LaminaParams: "lamina.",
    neural.MedullaParams: "medulla.", neural.LgmdParams: "lgmd.", neural.DsnParams: "dsn.",
    neural.RecognitionParams: "recognition.", neural.VisionParams: "",
}
#: Fields that are not scalars of a declared range (a bool, a table of overrides, a layer).
UNDECLARED = {(TrialConfig, "vision"), (render.Shading, "antialias"),
              *((BankSpec, spec.name) for spec in dataclasses.fields(BankSpec)
                if spec.name != "repeats")}  # the courses' lists, and the bank's seed

#: Rejected by every int and number field of every package.
NEVER = [True, False, np.bool_(True), float("nan"), float("inf"), -float("inf"),
         np.float64("nan"), np.float32("inf"), "3", None]


def _scalar_fields():
    for cls, prefix in CONFIGS.items():
        for spec in dataclasses.fields(cls):
            if (cls, spec.name) in UNDECLARED or dataclasses.is_dataclass(spec.default_factory):
                continue
            if spec.metadata.get("kind") in (int, float):
                yield pytest.param(cls, prefix, spec, id=f"{cls.__name__}.{spec.name}")


SCALARS = list(_scalar_fields())


def _outcome(cls, name, value):
    """The made config's stored value, or the error's message."""
    try:
        return "ok", getattr(cls(**{name: value}), name)
    except ValueError as error:
        return "error", str(error)


def test_every_scalar_field_declares_its_kind_and_range():
    missing = [f"{cls.__name__}.{spec.name}" for cls in CONFIGS
               for spec in dataclasses.fields(cls)
               if (cls, spec.name) not in UNDECLARED and "kind" not in spec.metadata]
    assert not missing, missing


@pytest.mark.parametrize("cls, prefix, spec", SCALARS)
def test_no_field_takes_a_bool_nan_infinity_or_string(cls, prefix, spec):
    for value in NEVER:
        kind, message = _outcome(cls, spec.name, value)
        assert kind == "error", (value, message)
        assert message.startswith(f"{prefix}{spec.name} must be "), message


@pytest.mark.parametrize("cls, prefix, spec", SCALARS)
def test_a_numpy_scalar_is_taken_as_its_python_value(cls, prefix, spec):
    default = spec.default
    odd = [np.int64(3), np.int32(1), np.float32(0.5), np.float64(0.25)]
    odd += [np.int64(default)] if spec.metadata["kind"] is int else [np.float64(default)]
    for value in odd:
        plain = value.item()
        got, want = _outcome(cls, spec.name, value), _outcome(cls, spec.name, plain)
        if spec.metadata["kind"] is int and isinstance(plain, float):
            assert got[0] == want[0] == "error", (value, got)  # 0.5 is no count
        else:
            assert got[0] == want[0], (value, got, want)
        if got[0] == "ok":
            assert got[1] == plain and type(got[1]) is type(plain), (value, got)


@pytest.mark.parametrize("cls, prefix, spec", SCALARS)
def test_an_int_field_takes_no_float(cls, prefix, spec):
    if spec.metadata["kind"] is int:
        for value in (float(spec.default), np.float64(spec.default)):
            assert _outcome(cls, spec.name, value)[0] == "error", value


def test_the_issue_s_example_agrees_everywhere():
    # np.int64 passed ArenaConfig and failed TrialConfig
    assert TrialConfig(robots=np.int64(3)).arena_config().n_robots == 3
    assert arena.ArenaConfig(n_robots=np.int64(3)).n_robots == 3
    assert neural.RetinaParams(persistence_frames=np.int64(3)).persistence_frames == 3
    assert render.Camera(width=np.int64(99)).width == 99
    config = TrialConfig(speed_cm_s=np.float32(0.5), seed=np.int64(7),
                         vision=(("lgmd1.k_sig", np.float32(0.5)),))
    assert config.key == TrialConfig(speed_cm_s=0.5, seed=7, vision=(("lgmd1.k_sig", 0.5),)).key
    for make in (lambda: arena.EventRules(horizon_s=math.inf),
                 lambda: arena.EventRules(view_range_m=math.inf)):
        with pytest.raises(ValueError, match="must be a finite number > 0"):
            make()


def _code(path):
    """A module's text after its docstring."""
    text = path.read_text()
    return text[text.index("from __future__"):]


def test_the_open_loop_stage_takes_what_a_trial_takes():
    for name in ("fps", "camera_noise", "texture_period_m", "wall_dark", "robot_gray"):
        meta = {f.name: f for f in dataclasses.fields(Scene)}[name].metadata
        assert meta == {f.name: f for f in dataclasses.fields(TrialConfig)}[name].metadata
    with pytest.raises(ValueError, match=r"^wall_dark must be a number in \[0, 1\], got 2"):
        Scene(wall_dark=2)  # the trial's range, which the stage did not check
    from runs.experiments import openloop

    assert openloop.check_seed(np.int64(5)) == 5 and type(openloop.check_seed(np.int64(5))) is int
    assert BankSpec(repeats=np.int64(2)).repeats == 2


def test_the_packages_copies_of_the_check_are_one_check():
    # render and arena do not import each other: each keeps a copy; runs uses arena's
    copies = [ROOT / "arena" / "_fields.py", ROOT / "render" / "_fields.py"]
    assert len({_code(path) for path in copies}) == 1
    import arena._fields
    import runs.experiments.fields as runs_fields

    for name in runs_fields.__all__:
        assert getattr(runs_fields, name) is getattr(arena._fields, name)


def _one_line(call):
    with pytest.raises(UserError) as error:
        call()
    assert "\n" not in str(error.value)
    return str(error.value)


def test_the_command_line_reads_its_ranges_from_the_config():
    robots = dataclasses.fields(TrialConfig)[1].metadata
    assert checks.field_range(TrialConfig, "robots") == robots["range"] == (1, 64)
    assert _one_line(lambda: checks.listed("--robot-counts", [65], TrialConfig, "robots")) \
        == "--robot-counts must be a list of ints in [1, 64], got [65]"
    assert _one_line(lambda: checks.listed("--speeds", [99.0], TrialConfig, "speed_cm_s")) \
        == "--speeds must be a list of numbers in [0, 35] (cm/s), got [99.0]"
    assert checks.listed("--speeds", [np.float32(0.5), 10], TrialConfig, "speed_cm_s") \
        == (0.5, 10.0)
    for value in NEVER:
        _one_line(lambda: checks.listed("--robot-counts", [value], TrialConfig, "robots"))
        _one_line(lambda: checks.field("--seed", value, TrialConfig, "seed"))


def test_a_table_may_start_at_the_last_seed():
    from runs.cli.trials import _table_grid

    last = checks.field_range(TrialConfig, "seed")[1]
    grid = _table_grid({}, {"seeds": 1, "first_seed": last}, {})
    assert grid["first_seed"] == last
    message = _one_line(lambda: _table_grid({}, {"seeds": 2, "first_seed": last},
                                            {"first_seed": "--first-seed"}))
    assert message.startswith(f"--first-seed must be an int in [0, {last - 1}], got {last}")


def test_the_stop_gap_takes_what_the_stage_takes():
    from runs.cli.openloop import _check_stop_gap

    top = 100 * min(Scene().far_gap_m, Scene().angular_gap_m)
    Scene(near_gap_m=0.42)
    _check_stop_gap(42.0)  # the stage takes it: so does the flag
    with pytest.raises(ValueError, match=rf"^--stop-gap must be in \[0, {top:g}\) cm, got 45"):
        _check_stop_gap(45.0)
