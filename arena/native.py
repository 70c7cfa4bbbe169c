"""A frame of Chipmunk for many spaces in one compiled call.

The frame loop's work on the pymunk bodies is a few dozen C calls a world
(steer every control body, step the space, read every robot back), and
made one by one from Python each costs a cffi wrapper, a tuple and a
conversion: more than Chipmunk's own work. Here numba makes the same calls
with the same doubles in the same order, straight into the Chipmunk that
pymunk loaded (its ``_chipmunk`` extension exports the C API); the
collision callbacks run in Python, through pymunk.

Chipmunk passes and returns ``cpVect`` (two doubles) by value. The
declarations below give LLVM the shapes a C compiler gives it for that
(two double arguments; a ``{double, double}`` result), which match the C
convention of 64-bit x86-64 System V and ARM64 on Linux and macOS.
:func:`available` checks the platform first, then the compiled calls
against pymunk's own on a scratch body; anywhere else, or where they
disagree, or where numba, llvmlite or pymunk lack what is used
here, the frame loop keeps the Python path of :mod:`arena.chipmunk`, with
the same results.
"""

import ctypes
import functools
import logging
import math
import platform
import sys

import numba
import numpy as np
from numba import njit, types
from numba.extending import intrinsic

__all__ = ["Spaces", "available", "spaces_of", "step_spaces"]

_log = logging.getLogger(__name__)

# the names the compiled code calls Chipmunk's functions by (see _register)
_PREFIX = "synvis_chipmunk_"
_FUNCTIONS = ("cpSpaceStep", "cpBodyGetAngle", "cpBodyGetAngularVelocity", "cpBodyGetPosition",
              "cpBodyGetVelocity", "cpBodySetAngularVelocity", "cpBodySetVelocity")

# (sys.platform, machine) whose C convention passes cpVect as declared here
_CONVENTIONS = {("linux", "x86_64"), ("linux", "aarch64"), ("darwin", "x86_64"),
                ("darwin", "aarch64")}

# what a numba, llvmlite or pymunk that changed what is used here raises: an
# import or an attribute that is gone, a library that does not load, numba's
# error for code it cannot compile (any error, where numba does not name it)
_CHANGED = (ImportError, AttributeError, OSError, getattr(numba, "NumbaError", Exception))


def _llvm():
    """-> (llvmlite.ir, numba's get_or_insert_function), imported here rather
    than with the module: both are numba internals whose API moves between
    releases, and one that moved must cost the compiled calls, never
    ``import arena``."""
    from llvmlite import ir
    from numba.core import cgutils

    return ir, cgutils.get_or_insert_function


def _declared(builder, name, result, arguments):
    """Chipmunk's ``name`` in the module ``builder`` builds; types by name:
    "void", "double", "pointer", "vector" (``cpVect``, ``{double, double}``)."""
    ir, declare = _llvm()
    double = ir.DoubleType()
    kinds = {"void": ir.VoidType(), "double": double, "pointer": ir.IntType(8).as_pointer(),
             "vector": ir.LiteralStructType([double, double])}
    signature = ir.FunctionType(kinds[result], [kinds[kind] for kind in arguments])
    return declare(builder.module, signature, _PREFIX + name)


def _pointer(builder, address):
    ir, _ = _llvm()
    return builder.inttoptr(address, ir.IntType(8).as_pointer())


@intrinsic
def _space_step(typingctx, space, dt):
    def codegen(context, builder, signature, args):
        function = _declared(builder, "cpSpaceStep", "void", ["pointer", "double"])
        builder.call(function, [_pointer(builder, args[0]), args[1]])
        return context.get_dummy_value()

    return types.none(types.uint64, types.float64), codegen


def _scalar_getter(name):
    @intrinsic
    def getter(typingctx, body):
        def codegen(context, builder, signature, args):
            function = _declared(builder, name, "double", ["pointer"])
            return builder.call(function, [_pointer(builder, args[0])])

        return types.float64(types.uint64), codegen

    return getter


def _vector_getter(name):
    @intrinsic
    def getter(typingctx, body):
        pair = types.UniTuple(types.float64, 2)

        def codegen(context, builder, signature, args):
            function = _declared(builder, name, "vector", ["pointer"])
            result = builder.call(function, [_pointer(builder, args[0])])
            return context.make_tuple(builder, pair, [builder.extract_value(result, 0),
                                                      builder.extract_value(result, 1)])

        return pair(types.uint64), codegen

    return getter


@intrinsic
def _set_velocity(typingctx, body, vx, vy):
    def codegen(context, builder, signature, args):
        function = _declared(builder, "cpBodySetVelocity", "void",
                             ["pointer", "double", "double"])
        builder.call(function, [_pointer(builder, args[0]), args[1], args[2]])
        return context.get_dummy_value()

    return types.none(types.uint64, types.float64, types.float64), codegen


@intrinsic
def _set_angular_velocity(typingctx, body, omega):
    def codegen(context, builder, signature, args):
        function = _declared(builder, "cpBodySetAngularVelocity", "void", ["pointer", "double"])
        builder.call(function, [_pointer(builder, args[0]), args[1]])
        return context.get_dummy_value()

    return types.none(types.uint64, types.float64), codegen


_get_angle = _scalar_getter("cpBodyGetAngle")
_get_angular_velocity = _scalar_getter("cpBodyGetAngularVelocity")
_get_position = _vector_getter("cpBodyGetPosition")
_get_velocity = _vector_getter("cpBodyGetVelocity")


@njit(cache=True)
def _read(bodies, state):
    # as arena.chipmunk.read_state: x, y, angle, vx, vy, omega
    for i in range(bodies.shape[0]):
        body = bodies[i]
        x, y = _get_position(body)
        vx, vy = _get_velocity(body)
        state[i, 0] = x
        state[i, 1] = y
        state[i, 2] = _get_angle(body)
        state[i, 3] = vx
        state[i, 4] = vy
        state[i, 5] = _get_angular_velocity(body)


@njit(cache=True)
def _step_spaces(spaces, starts, bodies, controls, speeds, omegas, substeps, every, dt, state):
    # arena.chipmunk.run_substeps for each space in turn, then read_state: the
    # same C calls with the same doubles, in the same order (no fastmath here:
    # each product and sum rounds as Python's does)
    ahead = 0.5 * every * dt
    for s in range(spaces.shape[0]):
        first, stop = starts[s], starts[s + 1]
        for i in range(first, stop):
            _set_angular_velocity(controls[i], omegas[i])
        for k in range(substeps):
            if k % every == 0:
                for i in range(first, stop):
                    heading = _get_angle(bodies[i]) + omegas[i] * ahead
                    _set_velocity(controls[i], speeds[i] * math.cos(heading),
                                  speeds[i] * math.sin(heading))
            _space_step(spaces[s], dt)
    _read(bodies, state)


def _addresses(handles):
    """(n,) uint64 addresses of cffi Chipmunk handles."""
    from pymunk._chipmunk_cffi import ffi

    return np.array([int(ffi.cast("uintptr_t", h)) for h in handles], dtype=np.uint64)


class Spaces:
    """pymunk spaces and their robots as :func:`step_spaces` takes them: space
    s drives robots ``starts[s]:starts[s + 1]`` of ``bodies`` and ``controls``
    (Chipmunk handles, arena.chipmunk.reach, the spaces' robots in order)."""

    def __init__(self, spaces, bodies, controls, starts):
        self.spaces = list(spaces)
        self._spaces = _addresses([space._space for space in self.spaces])
        self._bodies = _addresses(bodies)
        self._controls = _addresses(controls)
        self._starts = np.ascontiguousarray(starts, dtype=np.int64)


def spaces_of(spaces, bodies, controls, starts):
    """:class:`Spaces` of them, or None where this pymunk does not give what
    the compiled calls take (its cffi module, a space's ``_space``)."""
    try:
        return Spaces(spaces, bodies, controls, starts)
    except (ImportError, AttributeError):
        return None


def step_spaces(spaces, speeds, omegas, substeps, every, dt, state):
    """Step each of ``spaces`` (a :class:`Spaces`) ``substeps`` times by ``dt``
    as :func:`arena.chipmunk.run_substeps` does, its robots at ``speeds`` and
    ``omegas`` ((n,) float64 each), then fill ``state`` (n, 6) as
    :func:`arena.chipmunk.read_state`. Only where :func:`available` and no
    space is :func:`arena.chipmunk.pending`; the spaces are locked as pymunk
    locks a space it steps."""
    for space in spaces.spaces:
        space._locked = True
    try:
        _step_spaces(spaces._spaces, spaces._starts, spaces._bodies, spaces._controls, speeds,
                     omegas, int(substeps), int(every), float(dt), state)
    finally:
        for space in spaces.spaces:
            space._locked = False


def _convention():
    """(platform, machine) of this process, machine in the names of Linux."""
    machine = platform.machine().lower()
    machine = {"amd64": "x86_64", "x64": "x86_64", "arm64": "aarch64"}.get(machine, machine)
    system = "linux" if sys.platform.startswith("linux") else sys.platform
    return system, machine


def _register():
    """Give the compiled code the addresses of pymunk's Chipmunk functions."""
    import llvmlite.binding as llvm
    from pymunk import _chipmunk

    library = ctypes.CDLL(_chipmunk.__file__)
    for name in _FUNCTIONS:
        llvm.add_symbol(_PREFIX + name, ctypes.cast(getattr(library, name), ctypes.c_void_p).value)


@functools.cache
def available() -> bool:
    """Whether :func:`step_spaces` may be used in this process: a 64-bit
    process on a platform whose C convention passes ``cpVect`` as declared
    (checked before any compiled call is made, which on another convention
    could crash the process), and the compiled calls read and write a
    scratch body exactly as pymunk's do. Where not, one debug-level log
    record says why."""
    bits = 64 if sys.maxsize > 2**32 else 32
    if bits != 64 or _convention() not in _CONVENTIONS:
        _log.debug("arena.native: not for %s on %s (%d-bit): Chipmunk is stepped from Python",
                   sys.platform, platform.machine(), bits)
        return False
    try:
        _llvm()
        _register()
        agrees = _agrees()
    except _CHANGED as error:
        _log.debug("arena.native: the compiled calls are out of reach (%s: %s): Chipmunk is "
                   "stepped from Python", type(error).__name__, error)
        return False
    if not agrees:
        _log.debug("arena.native: the compiled calls disagree with pymunk's on a scratch body: "
                   "Chipmunk is stepped from Python")
    return agrees


def _agrees():
    import pymunk
    from pymunk._chipmunk_cffi import lib

    space = pymunk.Space()
    body = pymunk.Body(1.0, 1.0)
    control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    body.position, body.velocity, body.angle = (0.125, -3.5), (1.25, 0.0625), 0.75
    body.angular_velocity = -2.5
    space.add(body, control)
    state = np.zeros((1, 6))
    _read(_addresses([body._body]), state)
    if state[0].tolist() != [0.125, -3.5, 0.75, 1.25, 0.0625, -2.5]:
        return False
    # a step of 0 s: Chipmunk moves nothing, the control is aimed along the heading
    step_spaces(Spaces([space], [body._body], [control._body], [0, 1]), np.array([0.5]),
                np.array([1.5]), 1, 1, 0.0, state)
    heading = lib.cpBodyGetAngle(body._body)
    velocity = lib.cpBodyGetVelocity(control._body)
    return (velocity.x, velocity.y) == (0.5 * math.cos(heading), 0.5 * math.sin(heading)) \
        and lib.cpBodyGetAngularVelocity(control._body) == 1.5
