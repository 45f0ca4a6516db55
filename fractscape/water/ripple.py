"""The ripple frames of eq. (11) on the site grid, from the water stage's bodies."""

from __future__ import annotations

import math

import numpy as np

from ..kernels.ripple import ripple_body_frame

__all__ = ["frame_count", "ripple_frame_on_grid"]


def ripple_frame_on_grid(bodies: list, shape: tuple[int, int], time_s: float) -> np.ndarray:
    """The ripple height (m above each body's level) at ``time_s`` on the whole grid, 0 off the water.

    Parameters
    ----------
    bodies : list of dict
        The water stage's bodies (``ctx.objects["water"]["bodies"]``): each with ``mask``, its
        (rows, cols) bool array of water cells, and ``ripple``, a dict holding ``block`` (the body's
        bounding box as (row slice, column slice)), ``b_h`` and ``phase`` (float64 arrays on that
        block) and the body's ``amplitude_m`` (m) and ``frequency_hz`` (Hz).
    shape : (int, int)
        (rows, cols) of the site grid.
    time_s : float
        Time t of the frame in seconds.

    Returns
    -------
    (rows, cols) float64 array
        W(x, y, t) in metres above each body's level on its water cells, 0 elsewhere.

    Notes
    -----
    Eq. (11) (paper II.D): W(x, y, t) = A · sin(2π f t + φ(x, y)) · B_H(x, y), per body
    (:func:`fractscape.kernels.ripple.ripple_body_frame`). Each body's B_H and φ are kept on its
    bounding box (the water stage's ``ripple`` record), so the frame is computed block by block and
    writes nothing beyond the water.
    """
    frame = np.zeros(shape)
    for body in bodies:
        ripple = body["ripple"]
        block = ripple["block"]
        ripple_body_frame(ripple["b_h"], ripple["phase"], body["mask"][block], ripple["amplitude_m"],
                          ripple["frequency_hz"], time_s, frame[block])
    return frame


def frame_count(config) -> int:
    """Frames of the ripple sequence: t = 0, 1/fps, … below duration_s (at least one).

    Parameters
    ----------
    config : WaterConfig
        Its ``duration_s`` (s) and ``fps`` are read.

    Returns
    -------
    int
        max(1, ⌊duration_s · fps⌋).
    """
    return max(1, int(math.floor(config.duration_s * config.fps + 1e-9)))
