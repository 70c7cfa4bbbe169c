"""``synvis openloop`` and ``synvis angular``: files, determinism, errors, and the
paper's qualitative open-loop findings (Section IV.A) on the rendered scenes."""

import csv

import numpy as np
import pytest

from runs.experiments import openloop

NEURONS = ["LGMD1", "LGMD2", "DSN-R", "DSN-L"]


def _main(argv) -> int:
    from runs.cli import main

    return main(argv)


def _rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


# ---------------------------------------------------------------- end to end


def test_openloop_single_writes_its_files(tmp_path):
    out = tmp_path / "right"
    argv = ["openloop", "--pattern", "right", "--speed", "15", "--repeats", "2", "--seed", "3"]
    assert _main([*argv, "--out", str(out)]) == 0
    course = _rows(out / "course.csv")
    assert list(course[0])[:10] == ["frame", *NEURONS, *(f"spikes_{n}" for n in NEURONS),
                                    "pattern"]
    assert len(course) > 20 and [int(r["frame"]) for r in course] == list(range(len(course)))
    spikes = _rows(out / "spikes.csv")
    assert list(spikes[0]) == ["repeat", *NEURONS] and len(spikes) == 2
    # the per-frame spikes of repeat 0 add up to its row in spikes.csv
    for name in NEURONS:
        assert sum(int(r[f"spikes_{name}"]) for r in course) == int(spikes[0][name])
    for png in ("course.png", "spikes.png"):
        assert (out / png).stat().st_size > 10_000
    # same arguments, same files, bit for bit
    again = tmp_path / "again"
    assert _main([*argv, "--out", str(again)]) == 0
    for name in ("course.csv", "spikes.csv"):
        assert (out / name).read_bytes() == (again / name).read_bytes()


def test_openloop_all_writes_the_grid(tmp_path):
    assert _main(["openloop", "--all", "--repeats", "2", "--out", str(tmp_path)]) == 0
    rows = _rows(tmp_path / "spikes.csv")
    assert list(rows[0]) == ["pattern", "speed_cm_s", "repeat", *NEURONS]
    speeds = sorted({float(r["speed_cm_s"]) for r in rows})
    assert len(rows) == 4 * len(speeds) * 2
    assert {r["pattern"] for r in rows} == set(openloop.PATTERNS)
    assert len(speeds) >= 4 and speeds[0] == 3.0 and speeds[-1] >= 15.0
    assert (tmp_path / "fig5.png").stat().st_size > 20_000
    assert (tmp_path / "fig4.png").stat().st_size > 20_000


def test_openloop_grid_on_workers_is_the_grid_of_one_process(tmp_path):
    from runs.execution.parallel import executor

    here = openloop.openloop_grid(speeds=(6.0, 15.0), repeats=2)
    with executor(workers=2) as pool:
        pooled = openloop.openloop_grid(speeds=(6.0, 15.0), repeats=2, pool=pool)
    assert list(pooled) == list(here)
    for key in here:
        assert np.array_equal(pooled[key].counts, here[key].counts)
        assert np.array_equal(pooled[key].potentials, here[key].potentials)
    assert sum(c.counts.sum() for c in here.values()) > 0
    assert _main(["openloop", "--all", "--repeats", "1", "--workers", "1",
                  "--out", str(tmp_path)]) == 0


def test_angular_writes_its_files(tmp_path):
    assert _main(["angular", "--repeats", "2", "--speed", "15", "--out", str(tmp_path)]) == 0
    rows = _rows(tmp_path / "angular.csv")
    assert list(rows[0]) == ["angle_deg", "repeat", *NEURONS]
    assert sorted({int(r["angle_deg"]) for r in rows}) == list(range(-60, 61, 15))
    assert len(rows) == 9 * 2
    assert (tmp_path / "angular.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv, named", [
    (["openloop", "--pattern", "zigzag", "--speed", "10"], "zigzag"),
    (["openloop", "--pattern", "looming", "--speed", "0"], "0"),
    (["openloop", "--pattern", "looming", "--speed", "-2.5"], "-2.5"),
    (["openloop", "--pattern", "looming", "--repeats", "0"], "0"),
    (["openloop", "--pattern", "looming", "--model", "lgmd3"], "lgmd3"),
    (["openloop", "--pattern", "looming", "--seed", "-1"], "-1"),
    (["openloop", "--all", "--pattern", "left"], "--pattern"),
    (["openloop", "--all", "--speed", "12"], "12"),
    (["openloop"], "--all"),
    (["openloop", "--all", "--workers", "0"], "0"),
    (["openloop", "--all", "--scheduler", "nowhere"], "nowhere"),
    (["openloop", "--pattern", "looming", "--workers", "2"], "--all"),
    (["angular", "--speed", "0"], "0"),
    (["angular", "--repeats", "0"], "0"),
    (["angular", "--model", "lgmd3"], "lgmd3"),
])
def test_bad_input_is_a_one_line_error(tmp_path, capsys, argv, named):
    out = tmp_path / "never"
    assert _main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and named in err, err
    assert not out.exists()  # checked before any work


def test_library_rejects_bad_values():
    with pytest.raises(ValueError, match="zigzag"):
        openloop.run_course("zigzag", 10.0)
    with pytest.raises(ValueError, match="0"):
        openloop.run_course("looming", 0.0)
    with pytest.raises(ValueError, match="repeats"):
        openloop.angular_sweep(repeats=0)
    with pytest.raises(ValueError, match="lgmd3"):
        openloop.run_course("left", 10.0, model="lgmd3")


# ---------------------------------------------------------------- determinism and paths


def test_same_seed_same_course_and_repeats_are_prefixes():
    a = openloop.run_course("left", 20.0, repeats=3, seed=7)
    b = openloop.run_course("left", 20.0, repeats=3, seed=7)
    for name in ("stimulus_xy", "frames", "potentials", "spikes", "pattern"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    # repeat r does not depend on how many repeats run
    c = openloop.run_course("left", 20.0, repeats=1, seed=7)
    np.testing.assert_array_equal(c.potentials[0, :c.frames[0]], a.potentials[0, :c.frames[0]])
    # another seed: other noise and jitter
    d = openloop.run_course("left", 20.0, repeats=3, seed=8)
    assert not np.array_equal(d.stimulus_xy, a.stimulus_xy)


def test_paths_follow_the_script():
    scene = openloop.Scene()
    loom = openloop.run_course("looming", 30.0, repeats=3)
    for r in range(3):
        gap = loom.gap_m[r, :loom.frames[r]]
        assert np.all(np.diff(gap) < 0) and gap[-1] == pytest.approx(scene.near_gap_m)
        assert abs(gap[0] - scene.far_gap_m) <= scene.start_jitter_m + 1e-9
    step = np.linalg.norm(np.diff(loom.stimulus_xy[0, :loom.frames[0] - 1], axis=0), axis=1)
    np.testing.assert_allclose(step, 0.30 / scene.fps)  # constant speed
    right = openloop.run_course("right", 30.0, repeats=3)
    y = right.stimulus_xy[..., 1]
    assert np.all(y[:, 0] > scene.observer_y_m) and np.all(y[:, -1] < scene.observer_y_m)
    ahead = right.stimulus_xy[:, 0, 0] - scene.observer_x_m
    assert np.all(np.abs(ahead - scene.crossing_m) <= scene.crossing_jitter_m + 1e-9)
    sweep = openloop.angular_sweep((-30, 30), speed_cm_s=30.0, repeats=1)
    # the observer turns by -angle, so +30 comes from its left (counter-clockwise)
    assert sweep[30].observer_pose[2] == pytest.approx(-np.radians(30))


# ---------------------------------------------------------------- the paper's findings

FAST = 15.0  # cm/s, the fastest speed of the Fig. 5 grid
SLOW = 3.0  # cm/s, the paper's 'very slow' looming


@pytest.fixture(scope="module")
def counts():
    """Mean spikes a course, (pattern, speed) -> (4,), over 2 repeats."""
    runs = [("looming", FAST), ("looming", SLOW), ("recession", FAST), ("right", FAST),
            ("left", FAST)]
    return {key: openloop.run_course(*key, repeats=2, seed=0).counts.mean(axis=0)
            for key in runs}


def test_lgmd2_quiet_for_recession_while_lgmd1_is_not(counts):
    lgmd1, lgmd2 = counts[("recession", FAST)][:2]
    assert lgmd2 == 0 and lgmd1 > 5, counts[("recession", FAST)]


def test_lgmd2_spikes_more_for_looming_than_for_recession(counts):
    assert counts[("looming", FAST)][1] > counts[("recession", FAST)][1] + 5


def test_dsns_dominate_their_translation(counts):
    right, left = counts[("right", FAST)], counts[("left", FAST)]
    assert right[2] > right[3] + 20 and left[3] > left[2] + 20, (right, left)
    assert right[2] > max(right[:2]) and left[3] > max(left[:2])  # DSNs beat the LGMDs


def test_lgmds_spike_more_for_fast_than_for_very_slow_looming(counts):
    fast, slow = counts[("looming", FAST)], counts[("looming", SLOW)]
    assert fast[0] > slow[0] and fast[1] > slow[1], (fast, slow)


def test_very_slow_looming_does_not_trigger_the_lgmds(counts):
    assert max(counts[("looming", SLOW)][:2]) <= 2, counts[("looming", SLOW)]
