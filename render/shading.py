"""How the arena looks: wall texture, heights and gray levels, anti-aliasing."""

import functools
import math
from dataclasses import dataclass

import numpy as np

from render.hashing import as_key
from render.kernel_args import ShadingNumbers
from render.texture import TEXTURES

__all__ = ["Shading", "ROBOT_GRAY", "ROBOT_HEIGHT_M"]

ROBOT_GRAY = 0.15  # default robot shell: darker than the floor, walls and background
ROBOT_HEIGHT_M = 0.03  # Colias is 3 cm tall


@dataclass(frozen=True)
class Shading:
    """Appearance parameters: ``render_views(..., shading=Shading(...))``; checked here, once.

    Gray levels are in [0, 1] (0 black, 1 white; scaled by 255 in the image).
    """

    texture: str = "stripes"  # "stripes", "checkers" or "random" (seeded gray bands)
    texture_period_m: float = 0.04  # one dark + one light band (or checker pair) along the wall
    texture_seed: int = 0  # seed of the "random" texture
    wall_height_m: float = 0.10
    wall_dark: float = 0.45  # texture gray levels; "random" draws uniformly between them
    wall_light: float = 0.88
    floor_gray: float = 0.55
    background_gray: float = 0.80  # above the walls
    robot_height_m: float = ROBOT_HEIGHT_M  # used when discs has no height column
    antialias: bool = True  # supersampled columns and fractional coverage at span edges
    rays_per_column: int = 4  # used when antialias is True

    def __post_init__(self):
        if self.texture not in TEXTURES:
            raise ValueError(f"texture must be one of {sorted(TEXTURES)}, got {self.texture!r}")
        for name in ("texture_seed", "rays_per_column"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise ValueError(f"{name} must be an int, got {value!r}")
        if not 1 <= self.rays_per_column <= 64:
            raise ValueError(f"rays_per_column must be in [1, 64], got {self.rays_per_column!r}")
        if not isinstance(self.antialias, (bool, np.bool_)):
            raise ValueError(f"antialias must be a bool, got {self.antialias!r}")
        for name in ("texture_period_m", "wall_height_m", "robot_height_m"):
            value = getattr(self, name)
            if not _finite(value) or value <= 0.0:
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        for name in ("wall_dark", "wall_light", "floor_gray", "background_gray"):
            value = getattr(self, name)
            if not _finite(value) or not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must be a gray level in [0, 1], got {value!r}")
        if self.texture == "checkers" and self.checker_rows > 1000:
            raise ValueError(
                f"texture_period_m={self.texture_period_m!r} gives {self.checker_rows} checker"
                f" rows on a {self.wall_height_m} m wall (at most 1000)"
            )

    @property
    def texture_code(self) -> int:
        return TEXTURES[self.texture]

    @property
    def checker_rows(self) -> int:
        """Rows of checker cells up the wall (0 unless the texture is checkers)."""
        if self.texture != "checkers":
            return 0
        return int(math.ceil(self.wall_height_m / (0.5 * self.texture_period_m)))

    @property
    def rays(self) -> int:
        """Rays actually cast per column."""
        return int(self.rays_per_column) if self.antialias else 1

    @functools.cached_property
    def kernel_numbers(self) -> ShadingNumbers:
        """What the raycaster reads of this shading, built on first use and kept."""
        return ShadingNumbers(
            texture_code=self.texture_code,
            cell_m=float(0.5 * self.texture_period_m),
            texture_seed=as_key(self.texture_seed),
            wall_dark=float(self.wall_dark),
            wall_light=float(self.wall_light),
            wall_height_m=float(self.wall_height_m),
            floor_gray=float(self.floor_gray),
            background_gray=float(self.background_gray),
            robot_height_m=float(self.robot_height_m),
            rays=self.rays,
            coverage=bool(self.antialias),
            checker_rows=self.checker_rows,
        )


def _finite(value) -> bool:
    return (
        isinstance(value, (int, float, np.integer, np.floating))
        and not isinstance(value, bool)
        and math.isfinite(value)
    )
