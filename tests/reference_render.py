"""A slow, obvious reference of render.render_views (plain Python and NumPy).

Same model, none of the kernel's tricks: rays are cast in world coordinates
against every disc and wall (no culling, no per-column buckets, no camera
frame), and each ray's column is written out as the visible surface of every
1/EDGE_UNITS of a row, then summed pixel by pixel (no difference arrays).
"""

import math

import numpy as np

from render.fixed_point import EDGE_UNITS, LEVEL_UNITS

__all__ = ["reference_views"]

MASK64 = (1 << 64) - 1


def reference_views(
    cam,
    poses,
    discs,
    walls,
    own=None,
    *,
    texture="stripes",
    texture_period_m=0.04,
    texture_seed=0,
    wall_height_m=0.10,
    wall_dark=0.45,
    wall_light=0.88,
    floor_gray=0.55,
    background_gray=0.80,
    robot_height_m=0.03,
    antialias=True,
    rays_per_column=4,
    noise_key=0,
):
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    discs = np.asarray(discs, dtype=float)
    discs = discs.reshape(-1, discs.shape[-1] if discs.size else 4)
    walls = np.asarray(walls, dtype=float).reshape(-1, 4)
    own = np.full(len(poses), -1) if own is None else np.asarray(own)
    heights = discs[:, 4] if discs.shape[1] == 5 else np.full(len(discs), robot_height_m)
    rays = rays_per_column if antialias else 1
    look = dict(
        texture=texture, half=0.5 * texture_period_m, seed=texture_seed, wall_h=wall_height_m,
        dark=wall_dark, light=wall_light, floor=level(floor_gray), bg=level(background_gray),
    )  # fmt: skip
    units = rays * EDGE_UNITS * LEVEL_UNITS
    views = np.empty((len(poses), cam.height, cam.width), dtype=np.uint8)
    for i, (x, y, heading) in enumerate(poses):
        forward = np.array([math.cos(heading), math.sin(heading)])
        left = np.array([-math.sin(heading), math.cos(heading)])
        camera = np.array([x, y]) + cam.forward_offset_m * forward
        for col in range(cam.width):
            total = np.zeros(cam.height, dtype=np.int64)
            for q in range(rays):
                x_image = col + (q + 0.5) / rays
                direction = (
                    forward + (cam.cx - x_image) / cam.focal_px * left
                )  # forward part 1: t is depth
                total += ray_column(
                    cam, camera, direction, discs, heights, walls, own[i], look, antialias
                )
            for row in range(cam.height):
                value = total[row] * (1.0 / units)
                if cam.noise_std > 0:
                    value += cam.noise_std * pixel_noise(noise_key, i, row, col)
                views[i, row, col] = math.floor(min(max(value, 0.0), 255.0) + 0.5)
    return views


def ray_column(cam, camera, direction, discs, heights, walls, own_index, look, coverage):
    """Integrated level of each pixel row along one ray (units: level x edge units)."""
    t_disc, disc = math.inf, -1
    for j, (px, py, radius, _) in enumerate(discs[:, :4]):
        t = ray_disc(camera, direction, np.array([px, py]), radius)
        if j != own_index and t < t_disc:
            t_disc, disc = t, j
    t_wall, wall, u_m = math.inf, -1, 0.0
    for j, segment in enumerate(walls):
        t, u = ray_segment(camera, direction, segment[:2], segment[2:])
        if t < t_wall:
            t_wall, wall, u_m = t, j, u * math.hypot(*(segment[2:] - segment[:2]))
    k = np.arange(cam.height * EDGE_UNITS)  # the 1/EDGE_UNITS slices of the column, top down
    surface = np.where(k < edge(cam.cy, cam, coverage), look["bg"], look["floor"])
    if wall >= 0:
        top = edge(row_of(cam, look["wall_h"], t_wall), cam, coverage)
        bottom = edge(row_of(cam, 0.0, t_wall), cam, coverage)
        inside = (k >= top) & (k < bottom)
        cell_u = math.floor(u_m / look["half"])
        if look["texture"] == "checkers":
            rows = math.ceil(look["wall_h"] / look["half"])
            edges = [
                edge(row_of(cam, (m + 1) * look["half"], t_wall), cam, coverage)
                for m in range(rows - 1)
            ]
            cell_h = (
                sum((np.asarray(e) > k).astype(int) for e in edges) if edges else np.zeros_like(k)
            )
            grays = np.where((cell_u + cell_h) % 2 == 0, level(look["dark"]), level(look["light"]))
        else:
            grays = level(wall_gray(look, wall, cell_u))
        surface = np.where(inside, grays, surface)
    if disc >= 0 and t_disc < t_wall:
        top = edge(row_of(cam, heights[disc], t_disc), cam, coverage)
        bottom = edge(row_of(cam, 0.0, t_disc), cam, coverage)
        surface = np.where((k >= top) & (k < bottom), level(discs[disc, 3]), surface)
    return surface.reshape(cam.height, EDGE_UNITS).sum(axis=1)


def ray_disc(origin, direction, centre, radius):
    """Depth where the ray first enters the disc (inf if never, or if the camera is in it)."""
    offset = origin - centre
    a = direction @ direction
    b = direction @ offset
    c = offset @ offset - radius * radius
    if c <= 0:
        return math.inf
    disc = b * b - a * c
    if disc < 0:
        return math.inf
    t = (-b - math.sqrt(disc)) / a
    return t if t > 0 else math.inf


def ray_segment(origin, direction, p0, p1):
    """(depth, fraction along the segment) of the ray's crossing, (inf, 0) if none."""
    e = p1 - p0
    denom = cross(direction, e)
    if denom == 0:
        return math.inf, 0.0
    t = cross(p0 - origin, e) / denom
    u = cross(p0 - origin, direction) / denom
    if t > 0 and 0 <= u <= 1:
        return t, u
    return math.inf, 0.0


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def row_of(cam, height_m, depth_m):
    return cam.cy - cam.focal_px * (height_m - cam.mount_height_m) / depth_m


def edge(y, cam, coverage):
    """A row in edge units, clipped to the image; without coverage at whole rows."""
    if coverage:
        units = math.floor(y * EDGE_UNITS + 0.5) if math.isfinite(y) else (0 if y < 0 else math.inf)
    else:
        units = EDGE_UNITS * math.ceil(min(max(y, 0.0), cam.height) - 0.5)
    return int(min(max(units, 0), cam.height * EDGE_UNITS))


def level(gray):
    return math.floor(gray * (255.0 * LEVEL_UNITS) + 0.5)


def wall_gray(look, wall, cell_u):
    if look["texture"] == "stripes":
        return look["dark"] if cell_u % 2 == 0 else look["light"]
    u = (hash3(look["seed"], wall, cell_u) >> 11) * (1.0 / 9007199254740992.0)
    return look["dark"] + (look["light"] - look["dark"]) * u


def splitmix(z):
    z = (z + 0x9E3779B97F4A7C15) & MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return z ^ (z >> 31)


def hash3(a, b, c):
    return splitmix(splitmix(splitmix(a & MASK64) ^ (b & MASK64)) ^ (c & MASK64))


def pixel_noise(key, view, row, col):
    """render.noise, entry by entry: row's run of the table starts at a keyed offset;
    entry j is the Irwin-Hall(4) variate of the bytes of splitmix(seed ^ j), in 1/32 steps."""
    view_key = splitmix(splitmix(key & MASK64) ^ (view & MASK64))
    j = (splitmix(view_key ^ row) >> (64 - 18)) + col
    h = splitmix(0x5EED5EED5EED5EED ^ j)
    total = sum((h >> (8 * b)) & 0xFF for b in range(4))
    z = (total - 510.0) / math.sqrt(4.0 * (256.0**2 - 1.0) / 12.0)
    return math.floor(32 * z + 0.5) / 32
