"""The ripple frames of eq. (11) on the site grid, from the water stage's bodies."""

from __future__ import annotations

import numpy as np

from ..kernels.ripple import ripple_body_frame

__all__ = ["ripple_frame_on_grid"]


def ripple_frame_on_grid(bodies: list, shape: tuple[int, int], time_s: float) -> np.ndarray:
    """The ripple height (m above each body's level) at ``time_s`` on the whole grid, 0 off the water.

    Each body's B_H and φ are kept on its bounding box (the water stage's ``ripple`` record), so the
    frame is computed block by block and writes nothing beyond the water (eq. (11), paper II.D).
    """
    frame = np.zeros(shape)
    for body in bodies:
        ripple = body["ripple"]
        block = ripple["block"]
        ripple_body_frame(ripple["b_h"], ripple["phase"], body["mask"][block], ripple["amplitude_m"],
                          ripple["frequency_hz"], time_s, frame[block])
    return frame
