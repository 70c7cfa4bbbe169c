"""Property tests of the settings checks: every value in range passes, every value
outside it (or of the wrong type) is a one-line error naming it."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runs.cli import checks
from runs.errors import UserError
from runs.experiments.trial import TrialConfig

FAST = settings(max_examples=60, deadline=None)


@FAST
@given(st.integers(1, 64))
def test_robot_counts_in_range_pass(n):
    assert TrialConfig(robots=n).robots == n
    assert checks.integers("robot_counts", [n], 1, 64) == (n,)


@FAST
@given(st.one_of(st.integers(max_value=0), st.integers(min_value=65),
                 st.floats(allow_nan=True), st.booleans(), st.text(max_size=3)))
def test_robot_counts_out_of_range_or_type_fail(value):
    with pytest.raises(ValueError, match="robots"):
        TrialConfig(robots=value)
    with pytest.raises(UserError, match="robot_counts") as error:
        checks.integers("robot_counts", [value], 1, 64)
    assert "\n" not in str(error.value)


@FAST
@given(st.floats(0.0, 35.0))
def test_speeds_in_range_pass(v):
    assert checks.numbers("speeds", [v], 0, 35) == (v,)
    assert TrialConfig(speed_cm_s=v).speed_cm_s == v


@FAST
@given(st.one_of(st.floats(max_value=-1e-9), st.floats(min_value=35.000001),
                 st.just(math.nan), st.just(math.inf), st.text(max_size=3)))
def test_speeds_out_of_range_fail(v):
    with pytest.raises(UserError, match="speeds"):
        checks.numbers("speeds", [v], 0, 35)


@FAST
@given(st.floats(10.0, 170.0))
def test_the_field_of_view_in_range_reaches_the_camera(fov):
    assert TrialConfig(field_of_view_deg=fov).camera().fov_deg == fov
