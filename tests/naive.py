"""Slow, obviously right twins of the kernels, for comparison on small grids."""

from __future__ import annotations

import math

import numpy as np

from fractscape.kernels.escape_time import pixel_to_complex


def escape_counts(shape, *, centre, width, n_max, smooth=False, bailout_radius=2.0):
    """Eq. (1)–(4) by the book: complex arithmetic, no cardioid shortcut."""
    rows, cols = shape
    out = np.empty(shape)
    for r in range(rows):
        for c in range(cols):
            x, y = pixel_to_complex(r, c, rows, cols, centre[0], centre[1], width)
            point = complex(x, y)
            z = 0j
            value = float(n_max)
            for n in range(1, n_max + 1):
                z = z * z + point
                if abs(z) ** 2 > bailout_radius ** 2:
                    value = float(n)
                    if smooth:
                        value = min(max(n + 1 - math.log2(math.log2(abs(z))), 0.0), float(n_max))
                    break
            out[r, c] = value
    return out


def slope_deg(height, cell):
    """Eq. (6) with numpy.gradient (central inside, one-sided at the edges)."""
    gy, gx = np.gradient(np.asarray(height, float), cell, cell)
    return np.degrees(np.arctan(np.hypot(gx, gy)))


# --- noise, diamond-square, box counting, variogram -------------------------------------------

def perlin(x, y, seed):
    """Perlin noise by the textbook: gradients from the same hash, quintic fade, bilinear blend."""
    from fractscape._rng import hash4
    directions = [(1, 0), (-1, 0), (0, 1), (0, -1)] + [(a * math.sqrt(0.5), b * math.sqrt(0.5))
                                                       for a, b in ((1, 1), (1, -1), (-1, 1), (-1, -1))]

    def dot(ix, iy, dx, dy):
        gx, gy = directions[int(hash4(seed, 1, ix, iy)) & 7]
        return gx * dx + gy * dy

    def fade(t):
        return 6 * t ** 5 - 15 * t ** 4 + 10 * t ** 3

    ix, iy = math.floor(x), math.floor(y)
    dx, dy = x - ix, y - iy
    u, v = fade(dx), fade(dy)
    top = (1 - u) * dot(ix, iy, dx, dy) + u * dot(ix + 1, iy, dx - 1, dy)
    bottom = (1 - u) * dot(ix, iy + 1, dx, dy - 1) + u * dot(ix + 1, iy + 1, dx - 1, dy - 1)
    return math.sqrt(2.0) * ((1 - v) * top + v * bottom)


def diamond_square_lattice(squares_rc, levels, roughness, seed, stream):
    """Diamond-square as the thesis' appendix writes it, with keyed uniform offsets."""
    from fractscape._rng import uniform_offset as gaussian
    step = 2 ** levels
    rows, cols = squares_rc[0] * step + 1, squares_rc[1] * step + 1
    grid = np.zeros((rows, cols))
    for i in range(0, rows, step):
        for j in range(0, cols, step):
            grid[i, j] = gaussian(seed, stream, i, j)
    amplitude = 1.0
    while step > 1:
        half = step // 2
        amplitude *= roughness
        for i in range(half, rows, step):
            for j in range(half, cols, step):
                grid[i, j] = (grid[i - half, j - half] + grid[i - half, j + half] + grid[i + half, j - half]
                              + grid[i + half, j + half]) / 4 + amplitude * gaussian(seed, stream, i, j)
        for i in range(0, rows, half):
            for j in range((i + half) % step, cols, step):
                near = [grid[a, b] for a, b in ((i - half, j), (i + half, j), (i, j - half), (i, j + half))
                        if 0 <= a < rows and 0 <= b < cols]
                grid[i, j] = sum(near) / len(near) + amplitude * gaussian(seed, stream, i, j)
        step = half
    return grid


def box_counts(mask, sizes, mode):
    """porespy.metrics.boxcount's loop (any/all per box), for both modes."""
    out = []
    for d in sizes:
        n = 0
        for i in range(0, mask.shape[0], d):
            for j in range(0, mask.shape[1], d):
                box = mask[i:i + d, j:j + d]
                n += int(box.any()) - (int(box.all()) if mode == "boundary" else 0)
        out.append(n)
    return np.array(out)


def variogram(height, lag):
    dx = height[:, lag:] - height[:, :-lag]
    dy = height[lag:, :] - height[:-lag, :]
    return 0.5 * (np.sum(dx ** 2) + np.sum(dy ** 2)) / (dx.size + dy.size)


def spectral_fbm(n, hurst, seed):
    """A periodic fractional Brownian surface by spectral synthesis: |F(k)|² ∝ k^−(2H+2)."""
    rng = np.random.default_rng(seed)
    kx = np.fft.fftfreq(n)
    k2 = kx[:, None] ** 2 + kx[None, :] ** 2
    k2[0, 0] = 1.0
    amplitude = k2 ** (-(hurst + 1) / 2)
    amplitude[0, 0] = 0.0
    noise = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    return np.fft.ifft2(amplitude * noise).real


def koch_curve_mask(iterations, size):
    """The Koch curve (thesis 1.2: F → F+F−−F+F at 60°) rasterised on a size × size grid."""
    points = [np.array([0.0, 0.0]), np.array([1.0, 0.0])]
    rot = np.array([[0.5, -math.sqrt(3) / 2], [math.sqrt(3) / 2, 0.5]])
    for _ in range(iterations):
        new = [points[0]]
        for a, b in zip(points[:-1], points[1:]):
            d = (b - a) / 3
            new += [a + d, a + d + rot @ d, a + 2 * d, b]
        points = new
    mask = np.zeros((size, size), dtype=bool)
    pts = np.array(points)
    scale = (size - 1)
    for a, b in zip(pts[:-1], pts[1:]):
        for t in np.linspace(0, 1, 8):
            x, y = (a + t * (b - a)) * scale
            mask[size - 1 - int(round(y * 0.999 + 1)), int(round(x))] = True
    return mask


def rewrite_text(axiom: str, rules: dict[str, str], iterations: int) -> str:
    """Deterministic, context-free L-system rewriting on Python strings (thesis appendix style)."""
    s = axiom
    for _ in range(iterations):
        s = "".join(rules.get(ch, ch) for ch in s)
    return s


def turtle_2d(text: str, angle_deg: float, *, draw: str = "F", move: str = "f"):
    """Plane turtle (x east, y north, heading east): list of ((x0, y0), (x1, y1)) drawn segments."""
    x, y, a = 0.0, 0.0, 0.0
    stack, out = [], []
    for ch in text:
        if ch in draw or ch in move:
            nx, ny = x + math.cos(math.radians(a)), y + math.sin(math.radians(a))
            if ch in draw:
                out.append(((x, y), (nx, ny)))
            x, y = nx, ny
        elif ch == "+":
            a += angle_deg
        elif ch == "-":
            a -= angle_deg
        elif ch == "[":
            stack.append((x, y, a))
        elif ch == "]":
            x, y, a = stack.pop()
    return out
