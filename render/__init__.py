"""Each robot's 99 x 72 grayscale view of the arena, raycast in numba for all robots at once.

Plain arrays in, images out: poses (n, 3), discs (m, 4 or 5), walls (k, 4).

render_views (views.py) checks its input and calls the kernel (raycast.py),
which reads a Camera and a Shading as NamedTuples of numbers (kernel_args.py)
and is built from rays.py (the camera frame), walls.py and discs.py (what a
ray meets), spans.py (painting a ray's spans), pixels.py (a view's pixels),
fixed_point.py (exact edges and gray levels), texture.py and noise.py.
render_scenes renders many independent scenes (a batch of trials stepped in
lockstep) in one kernel call, each view the bits render_views gives of its scene.
"""

from render._target import configure as _configure

_configure()  # the kernels' CPU target, before any kernel module is imported

from render.camera import Camera
from render.hashing import as_key
from render.views import Scenes, render_scenes, render_views
from render.shading import ROBOT_GRAY, ROBOT_HEIGHT_M, Shading
from render.texture import TEXTURES
from render.topdown import topdown, topdown_pixels

__all__ = ["Camera", "Scenes", "Shading", "TEXTURES", "as_key", "render_scenes", "render_views",
           "topdown", "topdown_pixels", "ROBOT_GRAY", "ROBOT_HEIGHT_M"]
