"""The renderer against closed-form pinhole geometry and against the slow reference."""

import math

import numpy as np
import pytest

import render
from reference_render import reference_views

CAM = render.Camera()
ORIGIN = np.array([[0.0, 0.0, 0.0]])  # one observer at the origin looking along +x
NO_WALLS = np.zeros((0, 4))
NO_DISCS = np.zeros((0, 4))
ROBOT = 0.15


def gray(level):
    """Pixel value of a fully covered pixel of gray ``level`` (to 1/64 level, half up)."""
    return math.floor(math.floor(level * 255 * 64 + 0.5) / 64 + 0.5)


FLOOR = gray(0.55)
BACKGROUND = gray(0.80)
SHARP = render.Shading(antialias=False)  # each pixel shows the surface at its centre
# one gray wall, sharp
PLAIN_WALL = render.Shading(texture="stripes", wall_dark=0.3, wall_light=0.3, antialias=False)


def view(discs=NO_DISCS, walls=NO_WALLS, poses=ORIGIN, cam=CAM, **keywords):
    return render.render_views(
        cam, poses, np.asarray(discs, float), np.asarray(walls, float), **keywords
    )[0]


def disc_ahead(depth, radius, gray=ROBOT, height=None):
    """A disc whose centre is ``depth`` ahead of the default camera."""
    row = [CAM.forward_offset_m + depth, 0.0, radius, gray]
    return np.array([row + ([] if height is None else [height])])


def robot_level(level=ROBOT):
    return gray(level)


# --- closed-form geometry -----------------------------------------------------------------


@pytest.mark.parametrize("depth, radius", [(0.1, 0.02), (0.2, 0.02), (0.35, 0.05), (0.6, 0.02)])
def test_disc_ahead_covers_its_angle_centred(depth, radius):
    image = view(disc_ahead(depth, radius), shading=SHARP)
    columns = np.flatnonzero(image[37] == robot_level())
    half_angle = math.asin(radius / depth)
    expected = np.abs(CAM.column_angles_rad) < half_angle
    assert abs(len(columns) - expected.sum()) <= 1
    assert abs(len(columns) - 2 * CAM.focal_px * math.tan(half_angle)) <= 1.0
    assert columns[0] + columns[-1] == CAM.width - 1  # centred on the heading
    assert (np.diff(columns) == 1).all()


@pytest.mark.parametrize("depth, height", [(0.08, 0.03), (0.2, 0.03), (0.3, 0.06), (0.15, 0.02)])
def test_disc_span_follows_the_pinhole(depth, height):
    radius = 0.02
    image = view(disc_ahead(depth, radius, height=height), shading=SHARP)
    rows = np.flatnonzero(image[:, 49] == robot_level())
    z = depth - radius  # the centre ray meets the disc's nearest point
    top = CAM.cy - CAM.focal_px * (height - CAM.mount_height_m) / z
    bottom = CAM.cy + CAM.focal_px * CAM.mount_height_m / z
    assert abs(rows[0] - max(top, 0)) <= 1 and abs(rows[-1] + 1 - min(bottom, CAM.height)) <= 1
    assert (np.diff(rows) == 1).all()


def test_anti_aliased_span_has_the_exact_height():
    depth, radius, z = 0.25, 0.02, 0.23
    image = view(disc_ahead(depth, radius)).astype(float)
    column = image[:, 49]
    # fraction of each pixel the robot covers, against background above and floor below the horizon
    beside = np.where(np.arange(CAM.height) < CAM.cy, BACKGROUND, FLOOR)
    covered = (beside - column) / (beside - gray(ROBOT))
    span = CAM.focal_px * render.ROBOT_HEIGHT_M / z
    assert covered.sum() == pytest.approx(span, abs=0.05)  # 4 rays a column see nearly equal depths


def wall_across(depth, half_width=2.0):
    x = CAM.forward_offset_m + depth
    return np.array([[x, half_width, x, -half_width]])


@pytest.mark.parametrize("depth", [0.1, 0.25, 0.5])
def test_wall_ahead_has_a_straight_top_on_the_formula(depth):
    image = view(walls=wall_across(depth), shading=PLAIN_WALL)
    wall_level = gray(0.3)
    top_rows = np.array([np.flatnonzero(image[:, c] == wall_level)[0] for c in range(CAM.width)])
    top = CAM.cy - CAM.focal_px * (0.10 - CAM.mount_height_m) / depth
    assert (top_rows == top_rows[0]).all()  # forward depth, not distance: a straight edge
    assert abs(top_rows[0] - max(top, 0)) <= 1


@pytest.mark.parametrize("depth, period", [(0.3, 0.04), (0.5, 0.05), (0.2, 0.02)])
def test_wall_texture_shows_its_periods(depth, period):
    image = view(
        walls=wall_across(depth),
        shading=render.Shading(texture_period_m=period, antialias=False),
    )
    row = image[int(CAM.cy) - 1]
    changes = np.count_nonzero(np.diff(row.astype(int)))
    periods = 2 * depth * math.tan(math.radians(CAM.fov_deg / 2)) / period
    assert abs(changes / 2 - periods) <= 1


def test_checkers_alternate_up_the_wall():
    depth, period = 0.12, 0.04  # 2 cm cells: 5 rows of cells on the 10 cm wall
    checkers = render.Shading(texture="checkers", texture_period_m=period, antialias=False)
    image = view(walls=wall_across(depth), shading=checkers)
    column = image[:, 49].astype(int)
    cells = [r for r in range(1, CAM.height) if column[r] != column[r - 1]]
    heights = [0.02, 0.04, 0.06]  # cell edges up from the floor that fall inside the view
    expected = [CAM.cy - CAM.focal_px * (h - CAM.mount_height_m) / depth for h in heights]
    for y in expected:
        assert min(abs(r - y) for r in cells) <= 1


# --- occlusion, visibility, symmetry -------------------------------------------------------


def test_nearer_robot_hides_a_farther_one():
    near = disc_ahead(0.15, 0.02)
    far = disc_ahead(0.3, 0.03, gray=0.5)  # narrower and lower in the view than the near one
    assert np.array_equal(view(np.vstack([near, far])), view(near))
    assert np.array_equal(view(np.vstack([far, near])), view(near))
    assert not np.array_equal(view(far), view())


def test_of_two_coincident_robots_the_first_is_drawn():
    # the kernel tries each ray's discs nearest first: a tie goes to the lower index all the same
    first, second = disc_ahead(0.2, 0.02, gray=0.1), disc_ahead(0.2, 0.02, gray=0.9)
    assert np.array_equal(view(np.vstack([first, second])), view(first))
    assert np.array_equal(view(np.vstack([second, first])), view(second))
    assert not np.array_equal(view(first), view(second))


def test_robot_lower_than_the_wall_shows_the_wall_above_it():
    walls = wall_across(0.3)
    image = view(disc_ahead(0.15, 0.02), walls, shading=PLAIN_WALL)
    disc_top = CAM.cy - CAM.focal_px * (0.03 - CAM.mount_height_m) / 0.13
    wall_top = CAM.cy - CAM.focal_px * (0.10 - CAM.mount_height_m) / 0.3
    column = image[:, 49]
    assert (column[math.ceil(wall_top) + 1 : math.floor(disc_top) - 1] == gray(0.3)).all()
    assert (column[math.ceil(disc_top) + 1 : 40] == robot_level()).all()


def test_left_is_column_zero_and_up_is_row_zero():
    image = view(np.array([[0.25, 0.08, 0.02, ROBOT]]), shading=SHARP)
    columns = np.flatnonzero((image == robot_level()).any(axis=0))
    assert columns.max() < 49  # +y is to the robot's left
    rows = np.flatnonzero((image == robot_level()).any(axis=1))
    assert rows.max() > CAM.cy  # the floor contact lies below the horizon


def mirror(discs):
    out = np.array(discs, float)
    out[:, 1] *= -1
    return out


def test_mirrored_scene_gives_the_mirrored_image():
    discs = np.array([[0.2, 0.05, 0.02, 0.15], [0.35, -0.1, 0.03, 0.4], [0.12, 0.09, 0.02, 0.6]])
    walls = np.array([[0.5, 0.4, 0.55, -0.3], [0.55, -0.3, 0.1, -0.35], [0.1, 0.3, 0.5, 0.4]])
    mirrored_walls = walls.copy()
    mirrored_walls[:, [1, 3]] *= -1
    for shading in (render.Shading(), SHARP, render.Shading(texture="checkers")):
        image = view(discs, walls, shading=shading)
        flipped = view(mirror(discs), mirrored_walls, shading=shading)
        assert np.array_equal(flipped, image[:, ::-1])


@pytest.mark.parametrize(
    "centre",
    [
        (-0.2, 0.0),
        (-0.05, 0.03),
        (0.2 * math.cos(math.radians(45)), 0.2 * math.sin(math.radians(45))),
        (0.0, -0.1),
    ],
)
def test_objects_behind_or_outside_the_view_are_invisible(centre):
    # 45 degrees off the heading at 0.2 m, a 2 cm disc spans 45 +- 5.7 degrees: outside +-35
    discs = np.array([[*centre, 0.02, ROBOT]])
    assert np.array_equal(view(discs), view())
    behind = np.array([[-0.3, 2.0, -0.3, -2.0]])
    assert np.array_equal(view(walls=behind), view())


def test_object_just_inside_the_view_is_visible():
    angle = math.radians(30)
    discs = np.array([[0.2 * math.cos(angle), 0.2 * math.sin(angle), 0.02, ROBOT]])
    assert (view(discs) == robot_level()).any()


def test_the_observer_never_sees_itself():
    cam = render.Camera(forward_offset_m=-0.06)  # a camera behind the body would see it
    body = np.array([[0.0, 0.0, 0.02, ROBOT], [0.3, 0.1, 0.02, 0.5]])
    other = body[1:]
    seen = view(body, cam=cam)
    assert (seen == robot_level()).any()
    assert np.array_equal(view(body, cam=cam, own=np.array([0])), view(other, cam=cam))
    # the default camera sits inside the shell: the body holding it is never drawn
    assert np.array_equal(view(body), view(other))


def test_batch_renders_each_observer_as_alone():
    rng = np.random.default_rng(1)
    discs = np.column_stack(
        [
            rng.uniform(0.05, 0.65, 6),
            rng.uniform(0.05, 0.5, 6),
            np.full(6, 0.02),
            rng.uniform(0, 0.5, 6),
        ]
    )
    poses = np.column_stack([discs[:, :2], rng.uniform(-np.pi, np.pi, 6)])
    walls = arena_walls()
    own = np.arange(6)
    views = render.render_views(CAM, poses, discs, walls, own)
    for i in range(6):
        alone = render.render_views(CAM, poses[i : i + 1], discs, walls, own[i : i + 1])
        assert np.array_equal(views[i], alone[0])


# --- anti-aliasing --------------------------------------------------------------------------


def frame_jumps(images):
    """Largest pixel change from each frame to the next."""
    return np.abs(np.diff(np.array(images).astype(int), axis=0)).max(axis=(1, 2))


EDGE_CONTRAST = BACKGROUND - gray(
    ROBOT
)  # the strongest edge of a robot: its top against the background


def test_slow_approach_changes_pixels_smoothly():
    steps = np.linspace(0.3, 0.29, 11)  # 1 mm steps, as a 3 cm/s approach at 30 fps
    smooth = frame_jumps([view(disc_ahead(d, 0.02)) for d in steps])
    sharp = frame_jumps([view(disc_ahead(d, 0.02), shading=SHARP) for d in steps])
    # span edges move by fractions of a pixel; a side edge crosses a quarter-column ray now and then
    assert np.median(smooth) <= 4 and smooth.max() <= EDGE_CONTRAST / 4 + 2
    assert sharp.max() >= FLOOR - gray(ROBOT)  # without anti-aliasing whole pixels flip


def test_slow_sideways_motion_changes_pixels_in_small_steps():
    images = [
        view(np.array([[0.25, y, 0.02, ROBOT]])) for y in np.linspace(0.0, 0.004, 21)
    ]  # ~0.06 px steps
    assert (
        frame_jumps(images).max() <= EDGE_CONTRAST / 4 + 2
    )  # 4 rays a column: a quarter of an edge at most


# --- the reference renderer ------------------------------------------------------------------


def arena_walls(width=0.70, depth=0.55):
    return np.array(
        [[0, 0, width, 0], [width, 0, width, depth], [width, depth, 0, depth], [0, depth, 0, 0]],
        float,
    )


def random_scene(seed, n=4, m=7, heights=False):
    rng = np.random.default_rng(seed)
    discs = np.column_stack(
        [
            rng.uniform(0.03, 0.67, m),
            rng.uniform(0.03, 0.52, m),
            rng.uniform(0.015, 0.04, m),
            rng.uniform(0, 1, m),
        ]
    )
    if heights:
        discs = np.column_stack([discs, rng.uniform(0.01, 0.15, m)])
    poses = np.column_stack([discs[:n, :2], rng.uniform(-np.pi, np.pi, n)])
    walls = np.vstack([arena_walls(), [[0.2, 0.2, 0.45, 0.3]]])  # and one free-standing wall
    return poses, discs, walls, np.arange(n)


@pytest.mark.parametrize(
    "seed, keywords",
    [
        (0, {}),
        (1, {"antialias": False}),
        (2, {"texture": "checkers", "texture_period_m": 0.03}),
        (3, {"texture": "random", "texture_seed": 11}),
        (4, {"rays_per_column": 3}),  # not a power of two: the kernel's float rounding path
        (5, {"wall_height_m": 0.02, "robot_height_m": 0.05}),  # walls lower than the camera
        (6, {"floor_gray": 0.1, "background_gray": 0.95, "wall_dark": 0.0, "wall_light": 1.0}),
    ],
)
def test_kernel_matches_the_reference_pixel_for_pixel(seed, keywords):
    poses, discs, walls, own = random_scene(seed, heights=seed == 2)
    fast = render.render_views(CAM, poses, discs, walls, own, shading=render.Shading(**keywords))
    slow = reference_views(CAM, poses, discs, walls, own, **keywords)
    assert np.array_equal(fast, slow)


def test_kernel_matches_the_reference_with_noise_and_another_camera():
    cam = render.Camera(width=64, height=48, fov_deg=90.0, mount_height_m=0.04, noise_std=5.0)
    poses, discs, walls, own = random_scene(7, n=3)
    fast = render.render_views(cam, poses, discs, walls, own, noise_key=123)
    slow = reference_views(cam, poses, discs, walls, own, noise_key=123)
    assert np.array_equal(fast, slow)


def test_crowded_scene_matches_the_reference():
    # robots behind robots: each ray's discs are tried nearest first, the result must not move
    cam = render.Camera(width=32, height=24)
    poses, discs, walls, own = random_scene(11, n=3, m=40)
    discs[:, 2] = np.linspace(0.015, 0.05, len(discs))
    fast = render.render_views(cam, poses, discs, walls, own)
    assert np.array_equal(fast, reference_views(cam, poses, discs, walls, own))


def test_same_input_same_bits():
    poses, discs, walls, own = random_scene(8)
    random_walls = render.Shading(texture="random")
    first = render.render_views(CAM, poses, discs, walls, own, shading=random_walls)
    assert np.array_equal(
        first, render.render_views(CAM, poses, discs, walls, own, shading=random_walls)
    )


# --- sensor noise ---------------------------------------------------------------------------


def test_noise_is_keyed_and_batch_independent():
    cam = render.Camera(noise_std=4.0)
    poses, discs, walls, own = random_scene(9)
    a = render.render_views(cam, poses, discs, walls, own, noise_key=1)
    assert np.array_equal(a, render.render_views(cam, poses, discs, walls, own, noise_key=1))
    b = render.render_views(cam, poses, discs, walls, own, noise_key=2)
    assert (a != b).mean() > 0.5
    moved = poses.copy()
    moved[1:] += [0.01, -0.01, 0.3]
    c = render.render_views(cam, moved, discs, walls, own, noise_key=1)
    assert np.array_equal(a[0], c[0]) and not np.array_equal(a[1], c[1])
    clean = render.render_views(render.Camera(), poses, discs, walls, own)
    assert not np.array_equal(a, clean)


def test_noise_has_the_asked_spread():
    cam = render.Camera(noise_std=4.0)
    image = view(cam=cam, noise_key=5).astype(float)
    # noise is added before rounding, so the mean is the exact floor level, not FLOOR
    floor = image[40:] - 0.55 * 255
    assert abs(floor.mean()) < 0.2 and floor.std() == pytest.approx(4.0, rel=0.08)


def test_noise_is_uncorrelated_in_space_and_across_frames():
    # what the neurons would read as structure: neighbours, the DSN's offsets
    # (2, 4, 6 px) between consecutive frames, and the same pixel a frame later
    cam = render.Camera(noise_std=4.0)
    poses, discs, walls, own = random_scene(9)
    clean = render.render_views(render.Camera(), poses, discs, walls, own).astype(float)
    a, b = (render.render_views(cam, poses, discs, walls, own, noise_key=k).astype(float) - clean
            for k in (7, 8))

    def corr(u, v):
        return np.corrcoef(u.ravel(), v.ravel())[0, 1]

    pairs = [(a[:, :, 1:], a[:, :, :-1]), (a[:, 1:], a[:, :-1]), (a, b)]
    pairs += [(b[:, :, s:], a[:, :, :-s]) for s in (2, 4, 6)]
    for u, v in pairs:
        assert abs(corr(u, v)) < 0.05

