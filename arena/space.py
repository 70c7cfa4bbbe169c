"""The pymunk space of the arena: thick static walls and Colias robots
dragged by wheel traction.

The walls are the inner faces of thick static segments, so a fast robot
cannot tunnel through a zero-width line.

Each robot is a dynamic disc dragged by a kinematic control body through a
pivot joint and a gear joint with ``max_bias = 0`` and finite ``max_force``
(pymunk's tank example): the joints act as wheel traction of bounded force
and torque, so contacts always win and a robot pushing a wall or another
robot stalls instead of sinking in. Robot body velocities are never written;
:func:`arena.chipmunk.run_substeps` drives the control bodies.
"""

import math

import pymunk

__all__ = ["build_space", "watch_contacts"]

_ROBOT_TYPE = 1
_WALL_TYPE = 2


def build_space(cfg, walls, poses):
    """-> (space, bodies, controls, robot_of, wall_of) for the wall faces
    ``walls`` (4, 4) and robot poses (n, 3); ``robot_of`` and ``wall_of``
    map ``id(shape)`` to the robot's or the wall's index."""
    space = pymunk.Space()
    space.collision_slop = cfg.collision_slop_m
    wall_of = _add_walls(space, cfg, walls)
    bodies, controls, robot_of = _add_robots(space, cfg, poses)
    return space, bodies, controls, robot_of, wall_of


def watch_contacts(space, begin, separate):
    """Call ``begin`` / ``separate`` for robot-robot and robot-wall contacts."""
    for other in (_ROBOT_TYPE, _WALL_TYPE):
        space.on_collision(_ROBOT_TYPE, other, begin=begin, separate=separate)


def _add_walls(space, cfg, walls):
    half = 0.5 * cfg.wall_thickness_m
    wall_of = {}
    for index, (x0, y0, x1, y1) in enumerate(walls):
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


def _add_robots(space, cfg, poses):
    bodies, robot_of = [], {}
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
    controls = [_add_traction(space, cfg, body) for body in bodies]
    return bodies, controls, robot_of


def _add_traction(space, cfg, body):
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
    return control
