"""The arena's, the robots' and the physics' constants, validated.

Units are metres, seconds and radians. ``field_of_view_deg`` is the one
field of view of the arena: the ground truth's "in view" (``arena.view``)
reads it from here, and trials hand the same value to the camera.
"""

import math
from dataclasses import dataclass

from arena._fields import check_fields, integer, number

__all__ = ["ArenaConfig"]


def _positive(default):
    return number(default, 0, low_open=True)


@dataclass(frozen=True)
class ArenaConfig:
    """The arena, the robots and the physics.

    Defaults follow the paper (Section III): the walled arena's size, Colias
    robots of 4 cm diameter, their 35 cm/s top speed, the camera's 30 fps and
    its horizontal ``field_of_view_deg``. The rest are our choices:

    - ``wheel_base_m`` 3.5 cm: the wheels sit just inside the 4 cm shell.
    - ``substeps`` 8 physics steps per frame (240 Hz): the fewest that keep
      the guarantees tests/test_arena_world.py checks. Contacts are found
      after the shapes overlap, so the first step of a contact can overlap
      by one step's relative travel: at most 0.7 m/s / 240 Hz = 2.9 mm for
      two robots closing head-on at top speed (measured 2.75 mm; 1.3 mm
      into a wall), within the 3 mm we allow; 6 substeps reach 3.9 mm. The
      contact episodes of the scripted scenes are those of 10 substeps.
    - ``steer_every`` 4: the control bodies' velocities are re-aimed along
      the robots' headings every 4 physics steps (60 Hz), the Python part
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
    - ``contact_merge_frames`` 3 (0.1 s): see ``arena.contacts``.
    """

    width_m: float = _positive(0.70)
    height_m: float = _positive(0.55)
    n_robots: int = integer(4, 1)
    robot_radius_m: float = _positive(0.02)
    wheel_base_m: float = _positive(0.035)
    max_speed_m_s: float = _positive(0.35)
    fps: float = _positive(30.0)
    substeps: int = integer(8, 1)
    steer_every: int = integer(4, 1)
    field_of_view_deg: float = number(70.0, 0, 360, low_open=True, high_open=True)
    robot_mass_kg: float = _positive(0.05)
    traction_force_n: float = _positive(2.0)
    friction: float = number(0.3, 0)
    elasticity: float = number(0.0, 0, 1)
    collision_slop_m: float = _positive(1e-4)
    wall_thickness_m: float = _positive(0.01)
    placement_gap_m: float = number(0.01, 0)
    stuck_after_s: float = _positive(1.0)
    contact_merge_frames: int = integer(3, 0)

    def __post_init__(self):
        check_fields(self, "ArenaConfig.")
        _check_relations(self)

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


def _check(name, value, ok, what):
    if not ok:
        raise ValueError(f"ArenaConfig.{name} must be {what}, got {value!r}")


def _check_relations(cfg):
    """What one field's range cannot say: the bounds that depend on another field."""
    s, e = cfg.substeps, cfg.steer_every
    _check("steer_every", e, s % e == 0, f"an int >= 1 dividing substeps={s}")
    d = 2 * cfg.robot_radius_m
    _check("robot_radius_m", cfg.robot_radius_m, d < min(cfg.width_m, cfg.height_m),
           "smaller than half the arena's shorter side")
    _check("wheel_base_m", cfg.wheel_base_m, cfg.wheel_base_m <= d,
           f"<= the robot diameter {d}")
