"""3D turtle interpretation of derived L-system strings (ABOP ch. 1.5; thesis 2.2).

The turtle's state is a position P and an orthonormal frame: heading H, left L and up U
with H × L = U (ABOP's convention). Each symbol's meaning comes from an action table
(``action[g, symbol]`` for grammar ``g``), so a grammar can say that A draws and B moves
(the Cantor set) while F draws and f moves by default:

=====  =================================================================
F      draw a segment of length l (parameter, or the plant's step)
f      move by l without drawing
+ −    yaw left / right about U by a (parameter, or the plant's angle)
& ^    pitch down / up about L
\\ /    roll left / right about H
|      turn around (yaw by 180°)
[ ]    push / pop the state (position, frame, width, parent segment, order)
!      set the width to w (parameter), or without one multiply it by width_factor
L      a leaf: its frame (position, heading, up) and size (parameter, or 1)
$      roll so that L is horizontal (ABOP's $: L = V × H / |V × H|, V vertical)
=====  =================================================================

Every segment records start, end, width (the turtle's radius), its ``order`` (how many
``[`` are open: 0 on the main axis, 1 on its branches …), its ``depth`` (segments between
it and the plant's base, itself included) and its ``parent`` (the segment drawn last
before it on the same path, −1 at the base), which is what the pipe model needs.

Plants are interpreted in parallel: :func:`count_geometry` sizes each plant's output (a serial
scan: it is cheap beside the interpretation, and a parallel region costs its compile time on
every first run), the caller takes prefix sums, :func:`interpret` fills each plant's own slices.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import helper, kernel

__all__ = ["count_geometry", "interpret", "pipe_radii"]

(A_NONE, A_DRAW, A_MOVE, A_YAW_LEFT, A_YAW_RIGHT, A_PITCH_DOWN, A_PITCH_UP, A_ROLL_LEFT,
 A_ROLL_RIGHT, A_TURN_AROUND, A_PUSH, A_POP, A_WIDTH, A_LEAF, A_VERTICAL) = range(15)


@kernel()
def count_geometry(sym, offsets, plant_grammar, action, n_segments, n_leaves, max_stack):
    """Per plant: segments drawn, leaves, deepest bracket nesting (into the three outputs).

    Parameters
    ----------
    sym : (n,) uint8 array
        Symbol code (ASCII) of every module of every plant, end to end.
    offsets : (plants + 1,) int64 array
        Plant ``p``'s modules are ``sym[offsets[p]:offsets[p + 1]]``.
    plant_grammar : (plants,) int64 array
        Each plant's grammar.
    action : (systems, N_SYMBOLS) int8 array
        Turtle action ``action[g, symbol]`` of each symbol in grammar ``g``.
    n_segments, n_leaves, max_stack : (plants,) int64 arrays
        Output: segments drawn, leaves and the deepest bracket nesting of each plant (a ``]``
        without its ``[`` is ignored).

    Returns
    -------
    None
        The counts are written into the three outputs.
    """
    for p in range(offsets.size - 1):
        g = plant_grammar[p]
        segs = 0
        leaves = 0
        depth = 0
        deepest = 0
        for j in range(offsets[p], offsets[p + 1]):
            a = action[g, sym[j]]
            if a == A_DRAW:
                segs += 1
            elif a == A_LEAF:
                leaves += 1
            elif a == A_PUSH:
                depth += 1
                deepest = max(deepest, depth)
            elif a == A_POP:
                depth = max(0, depth - 1)
        n_segments[p] = segs
        n_leaves[p] = leaves
        max_stack[p] = deepest


@helper()
def _rotate(a, b, angle_deg):
    """Rotate the pair of frame vectors (a, b) by angle in their plane: a towards b."""
    t = angle_deg * (math.pi / 180.0)
    c = math.cos(t)
    s = math.sin(t)
    for k in range(3):
        x = a[k]
        y = b[k]
        a[k] = x * c + y * s
        b[k] = -x * s + y * c


@kernel(parallel=True)
def interpret(sym, par, npar, offsets, par_offsets, plant_grammar, action, plant_step, plant_angle, plant_width,
              width_factor, heading0, left0, up0, seg_offsets, leaf_offsets, max_stack,
              seg_start, seg_end, seg_width, seg_order, seg_depth, seg_parent,
              leaf_pos, leaf_dir, leaf_up, leaf_size, leaf_parent):
    """Walk every plant's string and write its segments and leaves (local indices for parents).

    Parameters
    ----------
    sym, par, npar, offsets, par_offsets : arrays
        The strings, :mod:`fractscape.kernels.lsystem`'s: a module's parameters follow the previous
        module's in ``par`` (plant ``p``'s from ``par_offsets[p]``); the turtle reads the first.
    plant_grammar : (plants,) int64 array
        Each plant's grammar.
    action : (systems, N_SYMBOLS) int8 array
        Turtle action ``action[g, symbol]`` of each symbol in grammar ``g``.
    plant_step : (plants,) float64 array
        Each plant's step: the length l of F and f without a parameter.
    plant_angle : (plants,) float64 array
        Each plant's turning angle in degrees, for turns without a parameter.
    plant_width : (plants,) float64 array
        Each plant's starting width (the turtle's radius).
    width_factor : float
        Factor on the width of ``!`` without a parameter.
    heading0, left0, up0 : (3,) float64 arrays
        The starting frame H, L, U (H × L = U).
    seg_offsets, leaf_offsets : (plants + 1,) int64 arrays
        Where each plant's segments and leaves go: the prefix sums of :func:`count_geometry`'s
        counts.
    max_stack : (plants,) int64 array
        Deepest bracket nesting of each plant (:func:`count_geometry`), the size of its state stack.
    seg_start, seg_end : (S, 3) float64 arrays
        Output: each segment's start and end, in the plant's own frame (its base at the origin).
    seg_width : (S,) float64 array
        Output: each segment's width (the turtle's radius).
    seg_order : (S,) int array
        Output: each segment's branch order, how many ``[`` are open.
    seg_depth : (S,) int array
        Output: segments from the plant's base to each segment, itself included.
    seg_parent : (S,) int array
        Output: index within the plant of the segment drawn last before it on the same path, −1
        at the base.
    leaf_pos, leaf_dir, leaf_up : (L, 3) float64 arrays
        Output: each leaf's position, heading and up vector.
    leaf_size : (L,) float64 array
        Output: each leaf's size (its parameter, or 1).
    leaf_parent : (L,) int array
        Output: index within the plant of the segment drawn last before the leaf on its path, −1
        for none.

    Returns
    -------
    None
        The geometry is written into the outputs.

    Notes
    -----
    Symbol meanings are those of the module docstring's table (ABOP ch. 1.5).
    """
    for p in prange(offsets.size - 1):
        g = plant_grammar[p]
        depth_cap = max_stack[p] + 1
        st_pos = np.empty((depth_cap, 3))
        st_h = np.empty((depth_cap, 3))
        st_l = np.empty((depth_cap, 3))
        st_u = np.empty((depth_cap, 3))
        st_w = np.empty(depth_cap)
        st_parent = np.empty(depth_cap, dtype=np.int64)
        pos = np.zeros(3)
        h = heading0.copy()
        lv = left0.copy()
        u = up0.copy()
        width = plant_width[p]
        parent = -1
        order = 0
        s0 = seg_offsets[p]
        l0 = leaf_offsets[p]
        ns = 0
        nl = 0
        q = par_offsets[p]
        for j in range(offsets[p], offsets[p + 1]):
            a = action[g, sym[j]]
            has = npar[j] > 0
            v = par[q] if has else 0.0
            q += npar[j]
            if a == A_NONE:
                continue
            if a == A_DRAW or a == A_MOVE:
                length = v if has else plant_step[p]
                if a == A_DRAW:
                    k = s0 + ns
                    for c in range(3):
                        seg_start[k, c] = pos[c]
                        pos[c] += length * h[c]
                        seg_end[k, c] = pos[c]
                    seg_width[k] = width
                    seg_order[k] = order
                    seg_depth[k] = 1 if parent < 0 else seg_depth[s0 + parent] + 1
                    seg_parent[k] = parent
                    parent = ns
                    ns += 1
                else:
                    for c in range(3):
                        pos[c] += length * h[c]
            elif a <= A_TURN_AROUND:
                angle = v if has else plant_angle[p]
                if a == A_YAW_LEFT:
                    _rotate(h, lv, angle)
                elif a == A_YAW_RIGHT:
                    _rotate(h, lv, -angle)
                elif a == A_PITCH_DOWN:
                    _rotate(h, u, -angle)
                elif a == A_PITCH_UP:
                    _rotate(h, u, angle)
                elif a == A_ROLL_LEFT:        # ABOP's R_H(δ): L turns towards −U
                    _rotate(lv, u, -angle)
                elif a == A_ROLL_RIGHT:
                    _rotate(lv, u, angle)
                else:
                    _rotate(h, lv, 180.0)
            elif a == A_PUSH:
                if order < depth_cap:
                    for c in range(3):
                        st_pos[order, c] = pos[c]
                        st_h[order, c] = h[c]
                        st_l[order, c] = lv[c]
                        st_u[order, c] = u[c]
                    st_w[order] = width
                    st_parent[order] = parent
                order += 1
            elif a == A_POP:
                if order > 0:
                    order -= 1
                    for c in range(3):
                        pos[c] = st_pos[order, c]
                        h[c] = st_h[order, c]
                        lv[c] = st_l[order, c]
                        u[c] = st_u[order, c]
                    width = st_w[order]
                    parent = st_parent[order]
            elif a == A_WIDTH:
                width = v if has else width * width_factor
            elif a == A_LEAF:
                k = l0 + nl
                for c in range(3):
                    leaf_pos[k, c] = pos[c]
                    leaf_dir[k, c] = h[c]
                    leaf_up[k, c] = u[c]
                leaf_size[k] = v if has else 1.0
                leaf_parent[k] = parent
                nl += 1
            elif a == A_VERTICAL:
                # L = V × H / |V × H| with V = (0, 0, 1); U = H × L
                lx = -h[1]
                ly = h[0]
                norm = math.sqrt(lx * lx + ly * ly)
                if norm > 1e-12:
                    lv[0] = lx / norm
                    lv[1] = ly / norm
                    lv[2] = 0.0
                    u[0] = h[1] * lv[2] - h[2] * lv[1]
                    u[1] = h[2] * lv[0] - h[0] * lv[2]
                    u[2] = h[0] * lv[1] - h[1] * lv[0]


@kernel()
def pipe_radii(seg_offsets, seg_parent, tip_radius, out_radius):
    """Branch radii by the pipe model: a segment's cross-section is the sum of its children's.

    Parameters
    ----------
    seg_offsets : (plants + 1,) int64 array
        Plant ``p``'s segments are ``seg_offsets[p]:seg_offsets[p + 1]``.
    seg_parent : (S,) int array
        Each segment's parent, an index within its plant (−1: none); children come after their
        parent.
    tip_radius : (plants,) float64 array
        Radius of a twig tip, per plant.
    out_radius : (S,) float64 array
        Output: each segment's radius, in the units of ``tip_radius``.

    Returns
    -------
    None
        The radii are written into ``out_radius``.

    Notes
    -----
    Segments without children (twig tips) get ``tip_radius[p]``; walking each plant's
    segments backwards (children are always drawn after their parent) adds every
    segment's area πr² to its parent's, so a branch point keeps da Vinci's rule
    r_parent² = Σ r_child² (Shinozaki et al. 1964's pipe model theory).
    """
    for p in range(seg_offsets.size - 1):
        a, b = seg_offsets[p], seg_offsets[p + 1]
        area = np.zeros(b - a)
        has_child = np.zeros(b - a, dtype=np.bool_)
        for k in range(b - a - 1, -1, -1):
            if not has_child[k]:
                area[k] = tip_radius[p] * tip_radius[p]
            q = seg_parent[a + k]
            if q >= 0:
                area[q] += area[k]
                has_child[q] = True
        for k in range(b - a):
            out_radius[a + k] = math.sqrt(area[k])
