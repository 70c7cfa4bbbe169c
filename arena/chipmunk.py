"""The frame loop's reads and writes of the pymunk bodies, and its steps of
a space, from Python.

Directly, they are calls of Chipmunk's C API on the cffi handles pymunk's
``Body`` properties wrap: each property is one such call plus a Python
wrapper and a ``Vec2d``, 3-5x the cost. The handles, pymunk's cffi module
and the ``Space`` attributes used here are private to pymunk, so a release
may lack any of them; the loop then goes through the properties and
``Space.step`` instead, which make the same Chipmunk calls with the same
doubles: slower, with the same results. tests/test_arena_world.py checks
that the ways agree, and tests/test_arena_fallback.py that a pymunk
without the private names takes the public way.
"""

import math
import operator
from typing import Callable, NamedTuple

__all__ = ["Robots", "pending", "reach", "read_state", "run_substeps"]

class _Calls(NamedTuple):
    """How a body is read and driven: Chipmunk's functions or pymunk's properties."""

    position: Callable
    velocity: Callable
    angle: Callable
    angular_velocity: Callable
    set_velocity: Callable
    set_angular_velocity: Callable


def _set_velocity(body, velocity):
    body.velocity = velocity


def _set_angular_velocity(body, omega):
    body.angular_velocity = omega


_PROPERTIES = _Calls(operator.attrgetter("position"), operator.attrgetter("velocity"),
                     operator.attrgetter("angle"), operator.attrgetter("angular_velocity"),
                     _set_velocity, _set_angular_velocity)


class Robots(NamedTuple):
    """One space's robots as the frame loop reaches them: ``bodies`` and
    ``controls`` are Chipmunk handles and ``lib`` pymunk's cffi library, or
    (``lib`` None) the pymunk bodies themselves, read through their properties."""

    bodies: list
    controls: list
    calls: _Calls
    lib: object


def reach(bodies, controls):
    """-> :class:`Robots` of pymunk ``bodies`` and their ``controls``: by
    their handles where this pymunk has them, else by the bodies."""
    try:
        from pymunk._chipmunk_cffi import lib

        calls = _Calls(lib.cpBodyGetPosition, lib.cpBodyGetVelocity, lib.cpBodyGetAngle,
                       lib.cpBodyGetAngularVelocity, lib.cpBodySetVelocity,
                       lib.cpBodySetAngularVelocity)
        handles = [body._body for body in bodies], [control._body for control in controls]
    except (ImportError, AttributeError):
        return Robots(list(bodies), list(controls), _PROPERTIES, None)
    return Robots(*handles, calls, lib)


def read_state(robots, out):
    """Fill ``out`` (n, 6) with ``x, y, angle, vx, vy, omega`` of the bodies
    of ``robots`` (:class:`Robots`); the angle is not wrapped."""
    # body by body: for a few robots faster than pymunk.batch, whose row
    # order and buffer layout are not part of its stable API
    calls = robots.calls
    get_p, get_v, get_a, get_w = (calls.position, calls.velocity, calls.angle,
                                  calls.angular_velocity)
    rows = []
    for body in robots.bodies:
        p, v = get_p(body), get_v(body)
        rows.append((p.x, p.y, get_a(body), v.x, v.y, get_w(body)))
    out[:] = rows


def run_substeps(space, robots, speeds, omegas, substeps, every, dt):
    """Step ``space`` ``substeps`` times by ``dt``, driving each robot's
    control body (``robots``, a :class:`Robots`) at ``speeds`` and ``omegas``
    (Python floats, a robot each).

    The control turns at ``omega``; every ``every`` substeps its velocity
    is re-aimed along the body's heading half an interval ahead, so a
    turning robot follows its arc to second order.
    """
    calls = robots.calls
    for control, omega in zip(robots.controls, omegas):
        calls.set_angular_velocity(control, omega)
    drive = list(zip(robots.bodies, robots.controls, speeds, omegas))
    if robots.lib is None or pending(space):  # pymunk's own step does what is pending
        _steer_and_step(drive, calls, substeps, every, dt, lambda _, dt: space.step(dt), None)
        return
    space._locked = True  # as pymunk's step has it while Chipmunk runs the callbacks
    try:
        _steer_and_step(drive, calls, substeps, every, dt, robots.lib.cpSpaceStep, space._space)
    finally:
        space._locked = False


def _steer_and_step(drive, calls, substeps, every, dt, step, handle):
    set_v, get_a = calls.set_velocity, calls.angle
    ahead = 0.5 * every * dt
    cos, sin = math.cos, math.sin
    for k in range(substeps):
        if k % every == 0:
            for body, control, speed, omega in drive:
                heading = get_a(body) + omega * ahead
                set_v(control, (speed * cos(heading), speed * sin(heading)))
        step(handle, dt)


def pending(space):
    """Whether ``space`` must be stepped by pymunk's ``Space.step``: it has
    work of its own around Chipmunk's step (bodies to check, shapes to add or
    remove, post-step callbacks), or this pymunk lacks the attributes that
    tell, or those a direct step sets and passes (``_locked``, ``_space``).
    Without any, that step is ``cpSpaceStep`` and some 2 us of Python, which
    the loop skips."""
    try:
        space._locked, space._space  # a direct step sets the one and passes the other
        return bool(space._bodies_to_check or space._add_later or space._remove_later
                    or space._post_step_callbacks)
    except AttributeError:
        return True
