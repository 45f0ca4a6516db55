"""The materials' palette: the splat channel order and each material's linear-light albedo.

Read by the materials stage (weights, albedo map) and by the writers (splat.png's channel names,
albedo.png's record of the colours), so it lives apart from the stage.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ALBEDO_LINEAR", "MATERIALS"]

MATERIALS = ("grass", "soil", "stone", "sand")          # splat channel order: R, G, B, A
#: linear-light albedo of each material (approximate field measurements of turf, bare soil,
#: weathered concrete/stone and dry sand)
ALBEDO_LINEAR = np.array([
    [0.070, 0.140, 0.035],
    [0.140, 0.095, 0.060],
    [0.300, 0.290, 0.270],
    [0.520, 0.430, 0.280],
])
