"""The walled arena, its Colias robots, and their contact episodes (pymunk).

Units are metres, seconds and radians; headings are CCW from +x. The arena
is the rectangle ``[0, width_m] x [0, height_m]``; its four walls, indexed
0 bottom (y = 0), 1 right (x = width), 2 top (y = height), 3 left (x = 0),
run counter-clockwise and are the inner faces of thick static pymunk
segments, so a fast robot cannot tunnel through a zero-width line.

Each robot is a dynamic disc dragged by a kinematic control body through a
pivot joint and a gear joint with ``max_bias = 0`` and finite ``max_force``
(pymunk's tank example): the joints act as wheel traction of bounded force
and torque, so contacts always win and a robot pushing a wall or another
robot stalls instead of sinking in. Robot body velocities are never written.
Every ``steer_every`` physics substeps the control body's velocity is
pointed along the robot's current heading (advanced by half the interval's
commanded turn).

Contacts come from pymunk ``begin`` / ``separate`` callbacks, per substep,
and are grouped into episodes: one per pair that starts touching, closed
when the pair has stayed apart for ``contact_merge_frames`` frames (a
shorter gap, such as a robot grazing along a wall, continues the episode).
Frame ``f`` is the state after ``f`` calls of :meth:`World.step`; an
episode's ``start_frame`` is the first frame whose step had the pair
touching and its ``end_frame`` the first frame whose step ended apart
(``-1`` while it is still open).
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pymunk
from pymunk._chipmunk_cffi import lib as _chipmunk


__all__ = ["ArenaConfig", "ContactEpisode", "World", "arena_walls"]

_ROBOT_TYPE = 1
_WALL_TYPE = 2
_PLACEMENT_TRIES = 10_000


def _check(cls, name, value, ok, what):
    if not ok:
        raise ValueError(f"{cls}.{name} must be {what}, got {value!r}")


def _is_int(value):
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


@dataclass(frozen=True)
class ArenaConfig:
    """The arena, the robots and the physics.

    Defaults follow the paper (Section III): a 70 x 55 cm walled arena, Colias
    robots of 4 cm diameter, 35 cm/s top speed, a 30 fps camera of 70 degree
    field of view. The rest are our choices:

    - ``wheel_base_m`` 3.5 cm: the wheels sit just inside the 4 cm shell.
    - ``substeps`` 10 physics steps per frame (300 Hz). Contacts are found
      after the shapes overlap, so the first step of a contact can overlap
      by one step's relative travel: at most 0.7 m/s / 300 Hz = 2.3 mm for
      two robots closing head-on at top speed (1.2 mm into a wall).
    - ``steer_every`` 5: the control bodies' velocities are re-aimed along
      the robots' headings every 5 physics steps (60 Hz), the Python part
      of a step; each aims along the heading half an interval ahead, so a
      turning robot follows its arc to second order.
    - ``robot_mass_kg`` 50 g; the moment of inertia is a uniform disc's.
    - ``traction_force_n`` 2 N: the pivot joint's force limit (wheel grip);
      the robot reaches top speed in about one substep. The gear joint's
      torque limit is this force times half the wheel base.
    - ``friction`` 0.3 and ``elasticity`` 0 (plastic shells, no bounce) for
      robot-robot and robot-wall contacts.
    - ``collision_slop_m`` 0.1 mm: pymunk's default slop assumes pixels.
    - ``wall_thickness_m`` 1 cm of static segment behind each wall face.
    - ``placement_gap_m`` 1 cm: initial robots are at least this far from
      each other and from the walls.
    - ``stuck_after_s`` 1 s: :meth:`World.stuck` is true for a robot that has
      touched something without a break for longer than this.
    - ``contact_merge_frames`` 3 (0.1 s): see the module docstring.
    """

    width_m: float = 0.70
    height_m: float = 0.55
    n_robots: int = 4
    robot_radius_m: float = 0.02
    wheel_base_m: float = 0.035
    max_speed_m_s: float = 0.35
    fps: float = 30.0
    substeps: int = 10
    steer_every: int = 5
    field_of_view_deg: float = 70.0
    robot_mass_kg: float = 0.05
    traction_force_n: float = 2.0
    friction: float = 0.3
    elasticity: float = 0.0
    collision_slop_m: float = 1e-4
    wall_thickness_m: float = 0.01
    placement_gap_m: float = 0.01
    stuck_after_s: float = 1.0
    contact_merge_frames: int = 3

    def __post_init__(self):
        c = "ArenaConfig"
        for name in (
            "width_m",
            "height_m",
            "robot_radius_m",
            "wheel_base_m",
            "max_speed_m_s",
            "fps",
            "robot_mass_kg",
            "traction_force_n",
            "collision_slop_m",
            "wall_thickness_m",
            "stuck_after_s",
        ):
            value = getattr(self, name)
            _check(c, name, value, _finite_positive(value), "a finite number > 0")
        for name in ("friction", "placement_gap_m"):
            value = getattr(self, name)
            ok = _finite_positive(value) or value == 0
            _check(c, name, value, ok, "a finite number >= 0")
        e = self.elasticity
        _check(c, "elasticity", e, _finite_positive(e) and e <= 1 or e == 0, "in [0, 1]")
        n = self.n_robots
        _check(c, "n_robots", n, _is_int(n) and n >= 1, "an integer >= 1")
        s = self.substeps
        _check(c, "substeps", s, _is_int(s) and s >= 1, "an integer >= 1")
        e = self.steer_every
        _check(c, "steer_every", e, _is_int(e) and e >= 1 and s % e == 0,
               f"an integer >= 1 dividing substeps={s}")
        m = self.contact_merge_frames
        _check(c, "contact_merge_frames", m, _is_int(m) and m >= 0, "an integer >= 0")
        f = self.field_of_view_deg
        _check(c, "field_of_view_deg", f, _finite_positive(f) and f < 360, "in (0, 360)")
        d = 2 * self.robot_radius_m
        _check(c, "robot_radius_m", self.robot_radius_m, d < min(self.width_m, self.height_m),
               "smaller than half the arena's shorter side")
        _check(c, "wheel_base_m", self.wheel_base_m, self.wheel_base_m <= d,
               f"<= the robot diameter {d}")

    @property
    def frame_dt_s(self):
        return 1.0 / self.fps

    @property
    def substep_dt_s(self):
        return 1.0 / (self.fps * self.substeps)

    @property
    def robot_diameter_m(self):
        return 2.0 * self.robot_radius_m

    @property
    def max_speed_cm_s(self):
        return 100.0 * self.max_speed_m_s

    @property
    def half_fov_rad(self):
        return 0.5 * math.radians(self.field_of_view_deg)

    @property
    def robot_moment(self):
        return 0.5 * self.robot_mass_kg * self.robot_radius_m**2

    @property
    def traction_torque_n_m(self):
        return self.traction_force_n * 0.5 * self.wheel_base_m

    @property
    def stuck_after_frames(self):
        return self.stuck_after_s * self.fps


def _finite_positive(value):
    numeric = isinstance(value, (int, float, np.floating, np.integer))
    numeric = numeric and not isinstance(value, bool)
    return numeric and math.isfinite(value) and value > 0


class ContactEpisode(NamedTuple):
    """One contact: robot ``robot`` with robot ``other_robot`` (``robot <
    other_robot``, ``wall == -1``) or with wall ``wall`` (``other_robot ==
    -1``); frames as in the module docstring."""

    start_frame: int
    end_frame: int
    robot: int
    other_robot: int
    wall: int


def arena_walls(width_m, height_m):
    """(4, 4) float64 wall faces ``x0, y0, x1, y1``, counter-clockwise."""
    w, h = float(width_m), float(height_m)
    return np.array(
        [[0.0, 0.0, w, 0.0], [w, 0.0, w, h], [w, h, 0.0, h], [0.0, h, 0.0, 0.0]]
    )


class _ContactLog:
    """Contact bookkeeping fed by the pymunk callbacks.

    Kept apart from :class:`World` and free of references to the space, so
    the space's handlers do not form a cycle with the world and the
    ``separate`` calls pymunk makes while freeing the space stay harmless.
    """

    def __init__(self, n_robots, robot_of, wall_of, merge_frames):
        self.robot_of = robot_of  # id(shape) -> robot index
        self.wall_of = wall_of  # id(shape) -> wall index
        self.merge_frames = merge_frames
        self.episodes = []
        self.open = {}  # (robot, other_robot, wall) -> index into episodes
        self.pending = {}  # open key -> frame it separated
        self.touch_count = np.zeros(n_robots, dtype=np.int64)
        self.touched = np.zeros(n_robots, dtype=bool)
        self.touch_total = 0
        self.touched_any = False
        self.frame = 1  # the frame the running step produces

    def _key(self, arbiter):
        a, b = arbiter.shapes
        i = self.robot_of[id(a)]
        j = self.robot_of.get(id(b))
        if j is None:
            return (i, -1, self.wall_of[id(b)]), (i,)
        return (min(i, j), max(i, j), -1), (i, j)

    def begin(self, arbiter, space, data):
        key, robots = self._key(arbiter)
        for r in robots:
            self.touch_count[r] += 1
            self.touched[r] = True
        self.touch_total += 1
        self.touched_any = True
        if self.pending.pop(key, None) is None and key not in self.open:
            self.open[key] = len(self.episodes)
            self.episodes.append(ContactEpisode(self.frame, -1, *key))

    def separate(self, arbiter, space, data):
        key, robots = self._key(arbiter)
        for r in robots:
            self.touch_count[r] -= 1
        self.touch_total -= 1
        if key in self.open:
            self.pending[key] = self.frame

    def close_due(self, frame):
        """Close the episodes that have stayed apart for the merge gap."""
        due = [k for k, f in self.pending.items() if frame - f >= self.merge_frames]
        for key in due:
            index = self.open.pop(key)
            end = self.pending.pop(key)
            self.episodes[index] = self.episodes[index]._replace(end_frame=end)


class World:
    """The pymunk arena with ``config.n_robots`` Colias robots.

    ``poses`` (optional, (n, 3) x, y, heading) places the robots; otherwise
    they get random non-overlapping poses from ``numpy.random.default_rng(seed)``.
    """

    def __init__(self, config=None, seed=0, poses=None):
        self.config = cfg = ArenaConfig() if config is None else config
        if not isinstance(cfg, ArenaConfig):
            raise ValueError(f"config must be an ArenaConfig, got {type(cfg).__name__}")
        n = self.n_robots = cfg.n_robots
        if poses is None:
            poses = _random_poses(cfg, np.random.default_rng(seed))
        else:
            poses = _checked_poses(cfg, poses)
        self.walls = arena_walls(cfg.width_m, cfg.height_m)
        self.walls.flags.writeable = False
        self.frame = 0
        self._space = space = pymunk.Space()
        space.collision_slop = cfg.collision_slop_m
        wall_of = self._add_walls()
        self._bodies, self._controls, robot_of = self._add_robots(poses)
        # The frame loop reads and drives the bodies through Chipmunk's C API,
        # on the same cffi handles pymunk's Body properties wrap (each property
        # is one such call plus a Python wrapper and a Vec2d: 3-5x the cost).
        # tests/test_arena_world.py checks the two agree.
        self._body_c = [body._body for body in self._bodies]
        self._control_c = [control._body for control in self._controls]
        self._log = log = _ContactLog(n, robot_of, wall_of, cfg.contact_merge_frames)
        for other in (_ROBOT_TYPE, _WALL_TYPE):
            space.on_collision(_ROBOT_TYPE, other, begin=log.begin, separate=log.separate)
        self._speed = [0.0] * n
        self._omega = [0.0] * n
        self._contact_frames = np.zeros(n, dtype=np.int64)
        self._clock_running = False
        self._state = np.empty((n, 6))
        self._read_state()
        self._previous = self._state.copy()

    # construction ---------------------------------------------------------
    def _add_walls(self):
        cfg, space = self.config, self._space
        half = 0.5 * cfg.wall_thickness_m
        wall_of = {}
        for index, (x0, y0, x1, y1) in enumerate(self.walls):
            length = math.hypot(x1 - x0, y1 - y0)
            ux, uy = (x1 - x0) / length, (y1 - y0) / length
            ox, oy = uy * half, -ux * half  # outward, the walls run CCW
            a = (x0 + ox - ux * half, y0 + oy - uy * half)
            b = (x1 + ox + ux * half, y1 + oy + uy * half)
            seg = pymunk.Segment(space.static_body, a, b, half)
            seg.friction = cfg.friction
            seg.elasticity = cfg.elasticity
            seg.collision_type = _WALL_TYPE
            space.add(seg)
            wall_of[id(seg)] = index
        return wall_of

    def _add_robots(self, poses):
        cfg, space = self.config, self._space
        bodies, controls, robot_of = [], [], {}
        for index, (x, y, heading) in enumerate(poses):
            body = pymunk.Body(cfg.robot_mass_kg, cfg.robot_moment)
            body.position = (float(x), float(y))
            body.angle = float(heading)
            shape = pymunk.Circle(body, cfg.robot_radius_m)
            shape.friction = cfg.friction
            shape.elasticity = cfg.elasticity
            shape.collision_type = _ROBOT_TYPE
            space.add(body, shape)
            bodies.append(body)
            robot_of[id(shape)] = index  # the space keeps the shape, and its id, alive
        for body in bodies:
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = body.position
            control.angle = body.angle
            pivot = pymunk.PivotJoint(control, body, (0, 0), (0, 0))
            pivot.max_bias = 0.0
            pivot.max_force = cfg.traction_force_n
            gear = pymunk.GearJoint(control, body, 0.0, 1.0)
            gear.max_bias = 0.0
            gear.max_force = cfg.traction_torque_n_m
            space.add(control, pivot, gear)
            controls.append(control)
        return bodies, controls, robot_of

    # state ----------------------------------------------------------------
    def _read_state(self):
        # Body by body: for a few robots this is faster than pymunk.batch, whose
        # row order and buffer layout are not part of its stable API.
        get_p, get_v = _chipmunk.cpBodyGetPosition, _chipmunk.cpBodyGetVelocity
        get_a, get_w = _chipmunk.cpBodyGetAngle, _chipmunk.cpBodyGetAngularVelocity
        rows = []
        for body in self._body_c:
            p, v = get_p(body), get_v(body)
            rows.append((p.x, p.y, get_a(body), v.x, v.y, get_w(body)))
        self._state[:] = rows

    def poses(self):
        """(n, 3) float64 ``x, y, heading``; heading wrapped to [-pi, pi)."""
        return _poses_of(self._state)

    def previous_poses(self):
        """:meth:`poses` of the frame before (at frame 0, of frame 0)."""
        return _poses_of(self._previous)

    def velocities(self):
        """(n, 3) float64 ``vx, vy`` (m/s) and ``omega`` (rad/s, CCW)."""
        return self._state[:, 3:6].copy()

    def previous_velocities(self):
        """:meth:`velocities` of the frame before (at frame 0, of frame 0)."""
        return self._previous[:, 3:6].copy()

    @property
    def time_s(self):
        return self.frame / self.config.fps

    # contacts -------------------------------------------------------------
    @property
    def contacts(self):
        """All contact episodes so far, in order of start (a live list: read,
        do not modify)."""
        return self._log.episodes

    def in_contact(self):
        """(n,) bool: the robot touches a robot or a wall now."""
        return self._log.touch_count > 0

    def contact_time(self):
        """(n,) float64 seconds each robot has touched something without a
        frame's break (0 when free)."""
        return self._contact_frames / self.config.fps

    def stuck(self):
        """(n,) bool: touching for longer than ``config.stuck_after_s``."""
        return self._contact_frames > self.config.stuck_after_frames

    # driving ---------------------------------------------------------------
    def set_wheels(self, left_m_s, right_m_s):
        """Command the wheel speeds (m/s, (n,) each), saturated to the
        maximum speed; they hold until the next call."""
        n = self.n_robots
        left = np.asarray(left_m_s, dtype=np.float64)
        right = np.asarray(right_m_s, dtype=np.float64)
        if left.shape != (n,) or right.shape != (n,):
            raise ValueError(
                f"wheel speeds must have shape ({n},), got {left.shape} and {right.shape}"
            )
        # pymunk takes Python floats body by body, so convert once here
        top, base = self.config.max_speed_m_s, self.config.wheel_base_m
        speed, omega = [], []
        for lw, rw in zip(left.tolist(), right.tolist()):
            if not (-math.inf < lw < math.inf and -math.inf < rw < math.inf):
                raise ValueError(f"wheel speeds must be finite, got {left!r} and {right!r}")
            lw, rw = min(max(lw, -top), top), min(max(rw, -top), top)
            speed.append(0.5 * (lw + rw))
            omega.append((rw - lw) / base)
        self._speed, self._omega = speed, omega

    def step(self):
        """Advance one frame (``config.substeps`` physics steps)."""
        cfg, log = self.config, self._log
        dt, every = cfg.substep_dt_s, cfg.steer_every
        ahead = 0.5 * every * dt
        log.frame = self.frame + 1
        drive = list(zip(self._body_c, self._control_c, self._speed, self._omega))
        set_w, set_v, get_a = (_chipmunk.cpBodySetAngularVelocity, _chipmunk.cpBodySetVelocity,
                               _chipmunk.cpBodyGetAngle)
        for _, control, _, omega in drive:
            set_w(control, omega)
        cos, sin, space_step = math.cos, math.sin, self._space.step
        for k in range(cfg.substeps):
            if k % every == 0:
                for body, control, speed, omega in drive:
                    heading = get_a(body) + omega * ahead
                    set_v(control, (speed * cos(heading), speed * sin(heading)))
            space_step(dt)
        self.frame += 1
        self._previous, self._state = self._state, self._previous
        self._read_state()
        self._tick_contact_clock()
        if log.pending:
            log.close_due(self.frame)

    def _tick_contact_clock(self):
        log, frames = self._log, self._contact_frames
        if log.touch_total or log.touched_any:
            hit = log.touch_count > 0
            hit |= log.touched
            frames += 1
            frames *= hit
            log.touched[:] = False
            log.touched_any = False
            self._clock_running = True
        elif self._clock_running:
            frames[:] = 0
            self._clock_running = False


def _poses_of(state):
    poses = state[:, 0:3].copy()
    poses[:, 2] = np.mod(poses[:, 2] + math.pi, 2 * math.pi) - math.pi
    return poses


def _random_poses(cfg, rng):
    """Uniform non-overlapping poses, one robot at a time by rejection."""
    r, gap = cfg.robot_radius_m, cfg.placement_gap_m
    low = r + gap
    high_x, high_y = cfg.width_m - low, cfg.height_m - low
    if high_x <= low or high_y <= low:
        raise ValueError(f"robots of radius {r} m do not fit in the arena")
    min_dist_sq = (2 * r + gap) ** 2
    poses = np.empty((cfg.n_robots, 3))
    for i in range(cfg.n_robots):
        for _ in range(_PLACEMENT_TRIES):
            x, y = rng.uniform(low, high_x), rng.uniform(low, high_y)
            d = (poses[:i, 0] - x) ** 2 + (poses[:i, 1] - y) ** 2
            if not (d < min_dist_sq).any():
                break
        else:
            raise ValueError(f"n_robots={cfg.n_robots} do not fit in the arena without overlap")
        poses[i] = x, y, rng.uniform(-math.pi, math.pi)
    return poses


def _checked_poses(cfg, poses):
    poses = np.array(poses, dtype=np.float64)
    n, r = cfg.n_robots, cfg.robot_radius_m
    if poses.shape != (n, 3) or not np.isfinite(poses).all():
        raise ValueError(f"poses must be a finite ({n}, 3) array, got shape {poses.shape}")
    x, y = poses[:, 0], poses[:, 1]
    if ((x < r) | (x > cfg.width_m - r) | (y < r) | (y > cfg.height_m - r)).any():
        raise ValueError(f"poses must keep the robots inside the arena, got {poses.tolist()}")
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    np.fill_diagonal(d, np.inf)
    if (d < 2 * r).any():
        raise ValueError(f"poses must not overlap robots, got {poses.tolist()}")
    return poses
