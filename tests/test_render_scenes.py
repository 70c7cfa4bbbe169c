"""render_scenes: K independent scenes in one call, each view bit for bit the view
render_views gives of its scene alone."""

import dataclasses

import numpy as np
import pytest

import render
from reference_render import reference_views

CAM = render.Camera()
NOISY = render.Camera(noise_std=4.0)
NO_WALLS = np.zeros((0, 4))


def arena_walls(width=0.70, depth=0.55):
    return np.array(
        [[0, 0, width, 0], [width, 0, width, depth], [width, depth, 0, depth], [0, depth, 0, 0]],
        float,
    )


WALLS = np.vstack([arena_walls(), [[0.2, 0.2, 0.45, 0.3]]])


def batch(seed, observers, discs_per_scene, heights=False):
    """K scenes of robots at random in the arena: observer i of a scene is its disc i
    (own = i) when the scene has one, else a free camera (own = -1)."""
    rng = np.random.default_rng(seed)
    poses, discs, own = [], [], []
    for n, m in zip(observers, discs_per_scene):
        columns = [rng.uniform(0.03, 0.67, m), rng.uniform(0.03, 0.52, m),
                   rng.uniform(0.015, 0.04, m), rng.uniform(0, 1, m)]  # fmt: skip
        if heights:
            columns.append(rng.uniform(0.01, 0.15, m))
        scene_discs = np.column_stack(columns).reshape(m, len(columns))
        xy = np.column_stack([rng.uniform(0.03, 0.67, n), rng.uniform(0.03, 0.52, n)])
        mine = np.array([i if i < m else -1 for i in range(n)], dtype=np.int64)
        xy[mine >= 0] = scene_discs[mine[mine >= 0], :2]
        poses.append(np.column_stack([xy, rng.uniform(-np.pi, np.pi, n)]).reshape(n, 3))
        discs.append(scene_discs)
        own.append(mine)
    view_starts = np.concatenate([[0], np.cumsum(observers)])
    disc_starts = np.concatenate([[0], np.cumsum(discs_per_scene)])
    return np.vstack(poses), np.vstack(discs), np.concatenate(own), view_starts, disc_starts


def one_by_one(cam, poses, discs, walls, own, view_starts, disc_starts, shading, noise_keys,
               texture_seeds):  # fmt: skip
    """The contract: each scene through render_views alone."""
    out = []
    for s in range(len(view_starts) - 1):
        a, b = view_starts[s], view_starts[s + 1]
        c, d = disc_starts[s], disc_starts[s + 1]
        look = dataclasses.replace(shading, texture_seed=int(texture_seeds[s]))
        out.append(render.render_views(cam, poses[a:b], discs[c:d], walls, own[a:b],
                                       shading=look, noise_key=int(noise_keys[s])))  # fmt: skip
    return np.concatenate(out) if out else np.zeros((0, cam.height, cam.width), np.uint8)


# scenes of 3, 1, 0, 4 and 2 observers among 5, 2, 3, 0 and 6 discs: a scene without
# observers, one without discs, one with more observers than discs (free cameras)
OBSERVERS = [3, 1, 0, 4, 2]
DISCS = [5, 2, 3, 0, 6]


@pytest.mark.parametrize(
    "seed, cam, keywords",
    [
        (0, CAM, {}),
        (1, NOISY, {}),
        (2, NOISY, {"texture": "random"}),
        (3, NOISY, {"texture": "checkers", "texture_period_m": 0.03}),
        (4, CAM, {"texture": "random", "antialias": False}),
        (5, render.Camera(width=40, height=30, fov_deg=90.0, noise_std=2.5),
         {"rays_per_column": 3}),
    ],
)
def test_each_scene_is_rendered_as_alone_bit_for_bit(seed, cam, keywords):
    poses, discs, own, view_starts, disc_starts = batch(seed, OBSERVERS, DISCS, heights=seed == 3)
    shading = render.Shading(**keywords)
    noise_keys = [7, -3, 2**64 - 1, 0, 123456789]
    texture_seeds = [0, 11, 2**70, -5, 3]
    batched = render.render_scenes(cam, poses, discs, WALLS, own, view_starts, disc_starts,
                                   shading=shading, noise_keys=noise_keys,
                                   texture_seeds=texture_seeds)  # fmt: skip
    alone = one_by_one(cam, poses, discs, WALLS, own, view_starts, disc_starts, shading,
                       noise_keys, texture_seeds)  # fmt: skip
    assert batched.shape == (len(poses), cam.height, cam.width) and batched.dtype == np.uint8
    assert np.array_equal(batched, alone)


def test_scenes_match_the_reference_with_noise_and_random_walls():
    cam = render.Camera(width=32, height=24, noise_std=3.0)
    poses, discs, own, view_starts, disc_starts = batch(6, [2, 1], [3, 2])
    batched = render.render_scenes(cam, poses, discs, WALLS, own, view_starts, disc_starts,
                                   shading=render.Shading(texture="random"),
                                   noise_keys=[5, 9], texture_seeds=[1, 2])  # fmt: skip
    for s, (key, seed) in enumerate([(5, 1), (9, 2)]):
        a, b = view_starts[s : s + 2]
        c, d = disc_starts[s : s + 2]
        slow = reference_views(cam, poses[a:b], discs[c:d], WALLS, own[a:b], texture="random",
                               texture_seed=seed, noise_key=key)  # fmt: skip
        assert np.array_equal(batched[a:b], slow)


def test_an_observer_sees_only_its_own_scene():
    # scene 1's disc sits right in front of scene 0's observer, and the other way round
    poses = np.array([[0.1, 0.1, 0.0], [0.1, 0.1, 0.0]])
    discs = np.array([[0.5, 0.4, 0.02, 0.1], [0.2, 0.1, 0.02, 0.1]])
    views = render.render_scenes(CAM, poses, discs, NO_WALLS, [-1, -1], [0, 1, 2], [0, 1, 2],
                                 noise_keys=[0, 0])  # fmt: skip
    empty = render.render_views(CAM, poses[:1], np.zeros((0, 4)), NO_WALLS)[0]
    near = render.render_views(CAM, poses[:1], discs[1:], NO_WALLS)[0]
    assert np.array_equal(views[0], empty) and np.array_equal(views[1], near)
    assert not np.array_equal(views[0], views[1])


def test_noise_is_keyed_by_the_index_within_the_scene():
    poses, discs, own, view_starts, disc_starts = batch(7, [2, 2], [2, 2])
    same = np.vstack([poses[:2], poses[:2]])
    views = render.render_scenes(NOISY, same, np.vstack([discs[:2], discs[:2]]), WALLS,
                                 np.tile(own[:2], 2), view_starts, disc_starts,
                                 noise_keys=[4, 4])  # fmt: skip
    assert np.array_equal(views[:2], views[2:])  # same scene, same key: same bits
    keyed = render.render_scenes(NOISY, same, np.vstack([discs[:2], discs[:2]]), WALLS,
                                 np.tile(own[:2], 2), view_starts, disc_starts,
                                 noise_keys=[4, 5])  # fmt: skip
    assert np.array_equal(keyed[:2], views[:2]) and (keyed[2:] != views[2:]).mean() > 0.5


def test_one_scene_is_render_views_and_no_texture_seeds_is_the_shadings():
    poses, discs, own, _, _ = batch(8, [4], [6])
    shading = render.Shading(texture="random", texture_seed=21)
    single = render.render_views(NOISY, poses, discs, WALLS, own, shading=shading, noise_key=3)
    batched = render.render_scenes(NOISY, poses, discs, WALLS, own, [0, 4], [0, 6],
                                   shading=shading, noise_keys=np.array([3]))  # fmt: skip
    assert np.array_equal(single, batched)
    seeded = render.render_scenes(NOISY, poses, discs, WALLS, own, [0, 4], [0, 6],
                                  shading=shading, noise_keys=[3], texture_seeds=[22])
    assert not np.array_equal(seeded, batched)


def test_no_scenes_and_no_own():
    assert render.render_scenes(CAM, np.zeros((0, 3)), np.zeros((0, 4)), WALLS, None, [0], [0],
                                noise_keys=[]).shape == (0, 72, 99)  # fmt: skip
    poses, discs, _, view_starts, disc_starts = batch(9, [1, 2], [2, 3])
    free = render.render_scenes(CAM, poses, discs, WALLS, None, view_starts, disc_starts,
                                noise_keys=np.zeros(2, np.uint64))  # fmt: skip
    alone = one_by_one(CAM, poses, discs, WALLS, np.full(3, -1), view_starts, disc_starts,
                       render.Shading(), [0, 0], [0, 0])  # fmt: skip
    assert np.array_equal(free, alone)


def test_render_scenes_is_exported():
    assert "render_scenes" in render.__all__


# --- bad input ------------------------------------------------------------------------------

POSES = np.zeros((3, 3))
DISCS3 = np.column_stack([np.full(3, 0.5), np.full(3, 0.3), np.full(3, 0.02), np.full(3, 0.5)])
GOOD = dict(own=[0, -1, 0], view_starts=[0, 2, 3], disc_starts=[0, 1, 3], noise_keys=[1, 2])


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"view_starts": [0, 2, 3, 3]},
         r"view_starts and disc_starts must have the same length \(scenes \+ 1\), got 4 and 3"),
        ({"view_starts": [[0, 3]]}, r"view_starts must have shape \(scenes \+ 1,\), got \(1, 2\)"),
        ({"disc_starts": []}, r"disc_starts must have shape \(scenes \+ 1,\), got \(0,\)"),
        ({"view_starts": [0.0, 2.0, 3.0]}, "view_starts must hold integers, got dtype float64"),
        ({"view_starts": [1, 2, 3]}, r"view_starts\[0\] must be 0, got 1"),
        ({"view_starts": [0, 1, 2]},
         r"view_starts\[2\] \(the last\) must be the number of poses, 3, got 2"),
        ({"view_starts": [0, 4, 3]},
         r"view_starts\[2\] = 3 is below view_starts\[1\] = 4: starts must not decrease"),
        ({"disc_starts": [0, 1, 4]},
         r"disc_starts\[2\] \(the last\) must be the number of discs, 3, got 4"),
        ({"own": [0, 1, 0]},
         r"own\[1\] = 1 is not -1 or a disc index below 1 \(observer 1 is in scene 0\)"),
        ({"own": [0, -1, 2]},
         r"own\[2\] = 2 is not -1 or a disc index below 2 \(observer 2 is in scene 1\)"),
        ({"own": [0, -2, 0]}, r"own\[1\] = -2 is not -1"),
        ({"own": [0, 0]}, r"own must have shape \(3,\) to match poses, got \(2,\)"),
        ({"noise_keys": [1]}, r"noise_keys must have shape \(2,\), one per scene, got \(1,\)"),
        ({"noise_keys": [1.0, 2.0]}, "noise_keys must hold integers, got float"),
        ({"noise_keys": [True, False]}, "noise_keys must hold integers, got bool"),
        ({"noise_keys": None}, "noise_keys must have shape"),
        ({"texture_seeds": [1, 2, 3]}, r"texture_seeds must have shape \(2,\), one per scene"),
        ({"texture_seeds": [1, "a"]}, "texture_seeds must hold integers"),
        ({"poses": np.zeros((3, 2))}, r"poses must have shape \(n, 3\), got \(3, 2\)"),
        ({"discs": DISCS3[:, :3]}, r"discs must have shape \(m, 4\) or \(m, 5\)"),
        ({"shading": "flat"}, "shading must be a render.Shading, got str"),
    ],
)
def test_bad_batch_raises_a_value_error_naming_it(changes, message):
    arguments = dict(poses=POSES, discs=DISCS3, walls=WALLS, **GOOD) | changes
    with pytest.raises(ValueError, match=message):
        render.render_scenes(CAM, **arguments)


def test_the_good_batch_of_the_bad_input_tests_renders():
    views = render.render_scenes(CAM, POSES, DISCS3, WALLS, **GOOD)
    assert views.shape == (3, 72, 99)
    with pytest.raises(TypeError):
        render.render_scenes(CAM, POSES, DISCS3, WALLS, GOOD["own"], [0, 2, 3], [0, 1, 3])


# --- prepared scenes --------------------------------------------------------------------------


def test_prepared_scenes_render_what_render_scenes_does_frame_after_frame():
    poses, discs, own, view_starts, disc_starts = batch(7, [3, 2, 4], [3, 1, 5])
    shading = render.Shading(texture="random")
    seeds = np.array([5, 6, 7], np.uint64)
    scenes = render.Scenes(NOISY, WALLS, own, view_starts, disc_starts, shading=shading,
                           texture_seeds=seeds)
    rng = np.random.default_rng(0)
    for frame in range(4):
        moved = poses + rng.normal(0.0, 0.01, poses.shape)
        keys = np.array([frame, frame + 1, 2**63 + frame], np.uint64)
        expected = render.render_scenes(NOISY, moved, discs, WALLS, own, view_starts,
                                        disc_starts, shading=shading, noise_keys=keys,
                                        texture_seeds=seeds)
        assert np.array_equal(scenes.render(moved, discs, keys), expected)
        assert np.array_equal(scenes.render(moved, discs, keys.tolist()), expected)


@pytest.mark.parametrize("poses, discs, keys, message", [
    (np.full((3, 3), np.nan), DISCS3, [1, 2], r"poses\[0, 0\] is not finite"),
    (POSES, DISCS3 * [1, 1, -1, 1], [1, 2], r"discs\[0, 2\] \(radius\) must be > 0"),
    (POSES[:2], DISCS3, [1, 2], r"view_starts\[2\] \(the last\) must be the number of poses"),
    (POSES, DISCS3, [1], r"noise_keys must have shape \(2,\), one per scene"),
])
def test_prepared_scenes_check_each_frame_s_poses_discs_and_keys(poses, discs, keys, message):
    scenes = render.Scenes(CAM, WALLS, GOOD["own"], GOOD["view_starts"], GOOD["disc_starts"])
    with pytest.raises(ValueError, match=message):
        scenes.render(poses, discs, keys)


def test_prepared_scenes_check_their_layout_once():
    with pytest.raises(ValueError, match=r"view_starts\[0\] must be 0, got 1"):
        render.Scenes(CAM, WALLS, GOOD["own"], [1, 2, 3], GOOD["disc_starts"])
    with pytest.raises(ValueError, match=r"own\[1\] = -2 is not -1"):
        render.Scenes(CAM, WALLS, [0, -2, 0], GOOD["view_starts"], GOOD["disc_starts"])
