"""How the arena looks: wall texture, heights and gray levels, anti-aliasing."""

import functools
import math
from dataclasses import dataclass

import numpy as np

from render._fields import check_fields, choice, integer, number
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

    texture: str = choice("stripes", tuple(TEXTURES))
    """"stripes", "checkers" or "random" (seeded gray bands)."""
    texture_period_m: float = number(0.04, 0, low_open=True)
    """One dark + one light band (or checker pair) along the wall."""
    texture_seed: int = integer(0)  # seed of the "random" texture
    wall_height_m: float = number(0.10, 0, low_open=True)
    wall_dark: float = number(0.45, 0, 1)
    """Texture gray levels (with ``wall_light``); "random" draws uniformly between them."""
    wall_light: float = number(0.88, 0, 1)
    floor_gray: float = number(0.55, 0, 1)
    background_gray: float = number(0.80, 0, 1)  # above the walls
    robot_height_m: float = number(ROBOT_HEIGHT_M, 0, low_open=True)
    """Used when discs has no height column."""
    antialias: bool = True  # supersampled columns and fractional coverage at span edges
    rays_per_column: int = integer(4, 1, 64)  # used when antialias is True

    def __post_init__(self):
        check_fields(self, "Shading.")
        if not isinstance(self.antialias, (bool, np.bool_)):
            raise ValueError(f"Shading.antialias must be a bool, got {self.antialias!r}")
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
