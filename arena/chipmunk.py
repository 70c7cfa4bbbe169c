"""The frame loop's reads and writes of the pymunk bodies, through Chipmunk's
C API.

They use the same cffi handles pymunk's ``Body`` properties wrap: each
property is one such call plus a Python wrapper and a ``Vec2d``, 3-5x the
cost. tests/test_arena_world.py checks that both agree, so a pymunk release
that changed the handles fails there.
"""

import math

from pymunk._chipmunk_cffi import lib as _lib

__all__ = ["handles", "pending", "read_state", "run_substeps"]


def handles(bodies):
    """The Chipmunk handles of pymunk bodies, in order."""
    return [body._body for body in bodies]


def read_state(bodies, out):
    """Fill ``out`` (n, 6) with ``x, y, angle, vx, vy, omega`` of the bodies
    (handles); the angle is not wrapped."""
    # body by body: for a few robots faster than pymunk.batch, whose row
    # order and buffer layout are not part of its stable API
    get_p, get_v = _lib.cpBodyGetPosition, _lib.cpBodyGetVelocity
    get_a, get_w = _lib.cpBodyGetAngle, _lib.cpBodyGetAngularVelocity
    rows = []
    for body in bodies:
        p, v = get_p(body), get_v(body)
        rows.append((p.x, p.y, get_a(body), v.x, v.y, get_w(body)))
    out[:] = rows


def run_substeps(space, drive, substeps, every, dt):
    """Step ``space`` ``substeps`` times by ``dt``, driving each robot's
    control body from ``drive``: (body, control, speed, omega) handles and
    Python floats per robot.

    The control turns at ``omega``; every ``every`` substeps its velocity
    is re-aimed along the body's heading half an interval ahead, so a
    turning robot follows its arc to second order.
    """
    set_w = _lib.cpBodySetAngularVelocity
    for _, control, _, omega in drive:
        set_w(control, omega)
    if pending(space):  # pymunk's own step does what is pending (the first frame)
        _steer_and_step(drive, substeps, every, dt, lambda _, dt: space.step(dt), None)
        return
    space._locked = True  # as pymunk's step has it while Chipmunk runs the callbacks
    try:
        _steer_and_step(drive, substeps, every, dt, _lib.cpSpaceStep, space._space)
    finally:
        space._locked = False


def _steer_and_step(drive, substeps, every, dt, step, handle):
    set_v, get_a = _lib.cpBodySetVelocity, _lib.cpBodyGetAngle
    ahead = 0.5 * every * dt
    cos, sin = math.cos, math.sin
    for k in range(substeps):
        if k % every == 0:
            for body, control, speed, omega in drive:
                heading = get_a(body) + omega * ahead
                set_v(control, (speed * cos(heading), speed * sin(heading)))
        step(handle, dt)


def pending(space):
    """Whether pymunk's Space.step has work of its own around Chipmunk's step:
    bodies to check, shapes to add or remove, post-step callbacks. Without any,
    that step is cpSpaceStep and some 2 us of Python, which the loop skips."""
    return bool(space._bodies_to_check or space._add_later or space._remove_later
                or space._post_step_callbacks)
