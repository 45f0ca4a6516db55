"""Reference implementations a user would write, for `fractscape bench` to compare against.

These are deliberately the ordinary approaches, not strawmen: the NumPy escape time keeps
only the still-active points each iteration (so escaped points cost nothing), and the
diamond-square loop is the thesis appendix's pure-Python double loop.
"""

from __future__ import annotations

import numpy as np

from ..kernels.escape_time import pixel_to_complex

__all__ = ["complex_grid", "numpy_escape_counts", "python_diamond_square", "python_lsystem_plant"]


def complex_grid(shape, centre, width):
    """The cell-centre complex coordinates of the site grid (same mapping as the kernel).

    Parameters
    ----------
    shape : (int, int)
        The grid (rows, cols).
    centre : (float, float)
        The window's centre (real, imaginary).
    width : float
        The window's span along the real axis.

    Returns
    -------
    x, y : (rows, cols) float64 arrays
        The real and imaginary parts at each cell centre.

    Notes
    -----
    :func:`fractscape.kernels.escape_time.pixel_to_complex`: with step = width / cols,
    x = centre_re + (col + 0.5 − cols / 2)·step and y = centre_im + (rows / 2 − row − 0.5)·step
    (row 0 the north edge).
    """
    rows, cols = shape
    r, c = np.mgrid[0:rows, 0:cols].astype(np.float64)
    x, y = pixel_to_complex(r, c, rows, cols, float(centre[0]), float(centre[1]), float(width))
    return x, y


def numpy_escape_counts(shape, *, centre, width, n_max, cardioid=False):
    """Integer escape counts (|z|² > 4) with NumPy, compacting the active set every iteration.

    Parameters
    ----------
    shape : (int, int)
        The grid (rows, cols).
    centre : (float, float)
        The window's centre (real, imaginary), as for :func:`complex_grid`.
    width : float
        The window's span along the real axis.
    n_max : int
        The most iterations.
    cardioid : bool, optional
        Skip the points in the main cardioid or the period-2 bulb (they count ``n_max``).

    Returns
    -------
    (rows, cols) float64 array
        The first n at which |z_n|² > 4, integer-valued; ``n_max`` where that did not happen
        within ``n_max`` iterations.

    Notes
    -----
    z₀ = 0, z_n = z_(n−1)² + c with c = x + iy from :func:`complex_grid`. With ``cardioid``, c is
    skipped where q·(q + x − 1/4) ≤ y²/4, q = (x − 1/4)² + y², or (x + 1)² + y² ≤ 1/16.
    """
    x, y = complex_grid(shape, centre, width)
    counts = np.full(x.size, float(n_max))
    cx, cy = x.ravel(), y.ravel()
    active = np.arange(cx.size)
    if cardioid:
        xq = cx - 0.25
        q = xq * xq + cy * cy
        inside = (q * (q + xq) <= 0.25 * cy * cy) | ((cx + 1.0) ** 2 + cy * cy <= 0.0625)
        active = active[~inside]
    zr = np.zeros(active.size)
    zi = np.zeros(active.size)
    for n in range(1, n_max + 1):
        ar, ai = cx[active], cy[active]
        zr, zi = zr * zr - zi * zi + ar, 2.0 * zr * zi + ai
        escaped = zr * zr + zi * zi > 4.0
        if escaped.any():
            counts[active[escaped]] = n
            keep = ~escaped
            active, zr, zi = active[keep], zr[keep], zi[keep]
        if active.size == 0:
            break
    return counts.reshape(shape)


def python_diamond_square(size, roughness, seed=0):
    """The thesis appendix's `midpoint_displacement(size, roughness)`, pure Python loops.

    Parameters
    ----------
    size : int
        The square grid's side in cells; the steps (size − 1, halved down to 1) reach every cell
        when it is 2**k + 1.
    roughness : float
        The first level's displacement amplitude, and the factor on it from each level to the next.
    seed : int, optional
        Seed of ``np.random.default_rng``.

    Returns
    -------
    (size, size) float64 array
        The heights.

    Notes
    -----
    The four corners are uniform in [0, 1). Per level, with displacement d and U uniform in
    [0, 1): each square's centre becomes the mean of its four corners + (U − 0.5)·d; then each
    edge midpoint the mean of its two to four neighbours half a step away that lie in the grid
    + (U − 0.5)·d; then the step halves and d ← d·roughness.
    """
    rng = np.random.default_rng(seed)
    grid = np.zeros((size, size))
    for i, j in ((0, 0), (0, -1), (-1, 0), (-1, -1)):
        grid[i, j] = rng.random()
    step = size - 1
    displacement = roughness
    while step > 1:
        half = step // 2
        for x in range(0, size - 1, step):
            for y in range(0, size - 1, step):
                avg = (grid[x, y] + grid[x + step, y] + grid[x, y + step] + grid[x + step, y + step]) / 4
                grid[x + half, y + half] = avg + (rng.random() - 0.5) * displacement
        for x in range(0, size, half):
            for y in range((x + half) % step, size, step):
                total, count = 0.0, 0
                if x >= half:
                    total += grid[x - half, y]
                    count += 1
                if x + half < size:
                    total += grid[x + half, y]
                    count += 1
                if y >= half:
                    total += grid[x, y - half]
                    count += 1
                if y + half < size:
                    total += grid[x, y + half]
                    count += 1
                grid[x, y] = total / count + (rng.random() - 0.5) * displacement
        step //= 2
        displacement *= roughness
    return grid


def python_lsystem_plant(iterations: int, angle_deg: float = 25.0) -> list:
    """The fractal plant (X → F+[[X]−X]−F[−FX]+X, F → FF) on Python strings and a plane turtle.

    Parameters
    ----------
    iterations : int
        Rewriting steps from the axiom ``X``.
    angle_deg : float, optional
        The turn of ``+`` (anticlockwise) and ``−`` (clockwise), in degrees (25 by default).

    Returns
    -------
    list of (float, float, float, float)
        The segments (x0, y0, x1, y1), one of length 1 per ``F``, from the origin heading 90°
        (+y).

    Notes
    -----
    The string is rewritten with the rules above, then walked: ``F`` draws a step forward,
    ``[`` pushes and ``]`` pops the turtle's position and heading; the thesis appendix's approach.
    """
    import math

    rules = {"X": "F+[[X]-X]-F[-FX]+X", "F": "FF"}
    s = "X"
    for _ in range(iterations):
        s = "".join(rules.get(ch, ch) for ch in s)
    x = y = 0.0
    a = 90.0
    stack, segments = [], []
    for ch in s:
        if ch == "F":
            nx, ny = x + math.cos(math.radians(a)), y + math.sin(math.radians(a))
            segments.append((x, y, nx, ny))
            x, y = nx, ny
        elif ch == "+":
            a += angle_deg
        elif ch == "-":
            a -= angle_deg
        elif ch == "[":
            stack.append((x, y, a))
        elif ch == "]":
            x, y, a = stack.pop()
    return segments
