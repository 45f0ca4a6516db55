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
    """The cell-centre complex coordinates of the site grid (same mapping as the kernel)."""
    rows, cols = shape
    r, c = np.mgrid[0:rows, 0:cols].astype(np.float64)
    x, y = pixel_to_complex(r, c, rows, cols, float(centre[0]), float(centre[1]), float(width))
    return x, y


def numpy_escape_counts(shape, *, centre, width, n_max, cardioid=False):
    """Integer escape counts (|z|² > 4) with NumPy, compacting the active set every iteration."""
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
    """The thesis appendix's `midpoint_displacement(size, roughness)`, pure Python loops."""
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
    """The fractal plant (X → F+[[X]−X]−F[−FX]+X, F → FF) rewritten on Python strings and walked
    with a plane turtle: the thesis appendix's approach. Returns the segments."""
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
