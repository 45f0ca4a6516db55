"""The paper's arbor/shrub model as parametric L-system productions.

The paper's branching model (II.C) for one plant variant:

* branch length L_k = L₀ · r^k (eq. (7)), k = 0 the trunk; a branch shorter than L_min
  is not grown, so the last level is K = ⌊ln(L_min/L₀) / ln r⌋;
* branch angle θ = θ₀ + δ·ξ, ξ uniform on [−1, 1] (eq. (8)), drawn per branch;
* ecological adjustment θ_eco = θ + k_eco · (D_terrain − 1.3) (eq. (8-1)) and terrain–slope
  coordination θ₀ → θ₀ + k · (α − α₀) (eq. (14)); both shift θ₀ by one per-plant offset
  Δθ = k·(α − α₀) + k_eco·(D − 1.3), so θ = θ₀ + Δθ + δ·ξ;
* branches per node M_k = M₀ · (1 + k·β) (eq. (9)), rounded half up and capped at M_max.

As productions (one per level j, so that M_j children can be written out)::

    A(k, l) : k == j -> F(l) /(137.5) [/(0·360/M_j) &(θ₀ + Δθ + δ·rand()) A(k+1, l·r)] … (M_j times)
    A(k, l) : k == K -> F(l) L(leaf)

(level K − 1 also carries a leaf card after its F, so that the crown is not hollow)

with the axiom A(0, L₀). The roll of 137.5° (the golden angle) between levels keeps the
branches of successive levels from lining up. Radii follow the pipe model
(:func:`fractscape.kernels.turtle.pipe_radii`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..memo import ProcessMemo

__all__ = ["variant_name", "GOLDEN_ANGLE_DEG", "TARGET_DIMENSION", "angle_offset_deg", "branches_per_level", "last_level",
           "VariantParams", "draw_whole", "draw_variant", "GrownVariant", "TURTLE_BATCH_MODULES", "grow_variants",
           "derive_variants", "derived_and_measured", "DERIVED_MEMO", "VariantMeasures", "DerivedVariants",
           "SILHOUETTE_PIXELS", "silhouette_dimension"]


GOLDEN_ANGLE_DEG = 137.50776405003785
#: the paper's silhouette dimensions (III.B.2)
TARGET_DIMENSION = {"arbor": 1.3, "shrub": 1.6}


def angle_offset_deg(slope_deg, terrain_dimension, ideal_slope_deg, *, k_slope: float, k_eco_deg: float):
    """Δθ = k·(α − α₀) + k_eco·(D_terrain − 1.3): eq. (14)'s shift of θ₀ plus eq. (8-1)'s adjustment.

    Parameters
    ----------
    slope_deg : float or float array
        Terrain slope α in degrees.
    terrain_dimension : float or float array
        Local terrain dimension D_terrain.
    ideal_slope_deg : float or float array
        The species' ideal slope α₀ in degrees.
    k_slope : float
        Adaptation coefficient k of eq. (14).
    k_eco_deg : float
        Ecological coefficient k_eco of eq. (8-1) in degrees.

    Returns
    -------
    float64 array (a NumPy scalar for scalar inputs)
        Δθ in degrees, of the inputs' broadcast shape.

    Notes
    -----
    Works on scalars and arrays; θ = θ₀ + Δθ + δ·ξ is then the branch angle of eq. (8).
    """
    return k_slope * (np.asarray(slope_deg) - ideal_slope_deg) + k_eco_deg * (np.asarray(terrain_dimension) - 1.3)


def branches_per_level(m0: int, beta: float, m_max: int, levels: int) -> list[int]:
    """M_k = M₀ · (1 + k·β) of eq. (9), rounded half up (⌊x + ½⌋), at least 1, at most M_max.

    Parameters
    ----------
    m0 : int
        Branches on the trunk M₀.
    beta : float
        Growth coefficient β.
    m_max : int
        Most branches per node M_max.
    levels : int
        Branching levels K.

    Returns
    -------
    list of int
        M_k for k = 0 … K − 1.
    """
    return [max(1, min(m_max, int(math.floor(m0 * (1.0 + k * beta) + 0.5)))) for k in range(levels)]


def last_level(l0: float, r: float, lmin: float) -> int:
    """K, the last k with L_k = L₀·r^k ≥ L_min (eq. (7)'s stopping rule); 0 if the trunk is short.

    Parameters
    ----------
    l0 : float
        Trunk length L₀ in metres.
    r : float
        Length ratio r in (0, 1).
    lmin : float
        Minimum branch length L_min in metres.

    Returns
    -------
    int
        K = ⌊ln(L_min/L₀) / ln r⌋; 0 if L₀ < L_min.
    """
    if l0 < lmin:
        return 0
    return int(math.floor(math.log(lmin / l0) / math.log(r) + 1e-12))


@dataclass(frozen=True)
class VariantParams:
    """The drawn parameters of one grown plant variant (recorded in the report)."""

    species: str
    kind: str
    variant: int
    angle_class: int
    seed: int
    l0_m: float
    r: float
    lmin_m: float
    theta0_deg: float
    delta_deg: float
    m0: int
    beta: float
    m_max: int
    delta_theta_deg: float       # Δθ of eq. (8-1) + (14) at the centre of its angle class
    leaf_size_m: float
    tip_radius_m: float
    trunk_factor: float = 1.0    # the trunk's length is trunk_factor · L₀ (a zone's growth length, docs/design-layer.md)
    profile: int = 0             # the zone profile it was grown for (0: the species as listed)

    @property
    def levels(self) -> int:
        return last_level(self.l0_m, self.r, self.lmin_m)

    @property
    def branches(self) -> list[int]:
        """M_k for k = 0 … K − 1 (the trunk's M₀ first)."""
        return branches_per_level(self.m0, self.beta, self.m_max, self.levels)

    def lsystem(self):
        """The variant as a parametric L-system (module docstring)."""
        from .lsystem import LSystem

        theta = f"{self.theta0_deg + self.delta_theta_deg!r} + {self.delta_deg!r} * rand()"
        productions = []
        for j, m in enumerate(self.branches):
            children = "".join(f"[/({i * 360.0 / m!r}) &({theta}) A(k + 1, l * {self.r!r})]" for i in range(m))
            # the last branching level carries leaves too, so the crown is not hollow
            leaf = f" L({self.leaf_size_m!r})" if j == self.levels - 1 and self.leaf_size_m > 0 else ""
            trunk = f"F(l * {self.trunk_factor!r})" if j == 0 and self.trunk_factor != 1.0 else "F(l)"
            productions.append(f"A(k, l) : k == {j} -> {trunk}{leaf} /({GOLDEN_ANGLE_DEG!r}) {children}")
        tip = f" L({self.leaf_size_m!r})" if self.leaf_size_m > 0 else ""       # 0: leafless (winter)
        productions.append(f"A(k, l) : k == {self.levels} -> F(l){tip}")
        return LSystem(f"A(0, {self.l0_m!r})", productions, name=self.species)

    def expected_segments(self) -> list[int]:
        """Branches per level k = 0 … K: 1, M₀, M₀·M₁, … (the closed form of eq. (9)'s tree)."""
        counts = [1]
        for m in self.branches:
            counts.append(counts[-1] * m)
        return counts


def draw_whole(bounds, u: float) -> int:
    """A whole number of branches M₀ drawn uniformly among the integers in [low, high].

    Parameters
    ----------
    bounds : (float, float)
        The range [low, high].
    u : float
        Uniform deviate in [0, 1).

    Returns
    -------
    int
        The drawn integer; a range holding none gives ⌊low + ½⌋ (rounded half up, as M_k is).
    """
    lo, hi = bounds
    choices = list(range(int(math.ceil(lo)), int(math.floor(hi)) + 1))
    if not choices:
        return int(math.floor(lo + 0.5))
    return choices[min(len(choices) - 1, int(u * len(choices)))]


def draw_variant(species, *, variant: int, angle_class: int, delta_theta_deg: float, seed: int) -> VariantParams:
    """Draw one variant's parameters uniformly from the species' ranges (hash-keyed by ``seed``).

    Parameters
    ----------
    species : SpeciesConfig
        The species, library values filled in.
    variant : int
        The variant's number, recorded.
    angle_class : int
        The variant's angle class, recorded.
    delta_theta_deg : float
        Δθ of eq. (8-1) + (14) in degrees that the variant is grown with.
    seed : int
        Keys the draws.

    Returns
    -------
    VariantParams
        L₀, r, L_min, θ₀, δ and β each drawn uniformly from the species' range, M₀ a whole number
        (:func:`draw_whole`); M_max, leaf size and tip radius the species'.
    """
    from .._rng import uniform_py

    def pick(key: str, slot: int) -> float:
        lo, hi = getattr(species, key)
        return lo + (hi - lo) * uniform_py(seed, 0x5BEC, slot, 0)

    m0 = draw_whole(species.m0, uniform_py(seed, 0x5BEC, 6, 0))
    return VariantParams(
        species=species.name, kind=species.kind, variant=variant, angle_class=angle_class, seed=seed,
        l0_m=pick("l0_m", 1), r=pick("r", 2), lmin_m=pick("lmin_m", 3), theta0_deg=pick("theta0_deg", 4),
        delta_deg=pick("delta_deg", 5), m0=m0, beta=pick("beta", 7), m_max=species.m_max,
        delta_theta_deg=delta_theta_deg, leaf_size_m=species.leaf_size_m, tip_radius_m=species.tip_radius_m)


@dataclass
class GrownVariant:
    """A variant's geometry (plant frame: x east, y north, z up, base at the origin) and measures."""

    params: VariantParams
    seg_start: np.ndarray
    seg_end: np.ndarray
    radius: np.ndarray            # pipe-model radius of each segment, metres
    end_radius: np.ndarray        # radius at the segment's far end (its thickest child's, or its own)
    depth: np.ndarray
    order: np.ndarray
    leaf_pos: np.ndarray
    leaf_dir: np.ndarray
    leaf_up: np.ndarray
    height_m: float = 0.0
    canopy_area_m2: float = 0.0
    canopy_radius_m: float = 0.0
    silhouette: dict | None = None

    def segments_per_level(self) -> list[int]:
        return np.bincount(self.depth - 1, minlength=self.params.levels + 1).tolist()


#: derived modules the turtle reads at a time: a batch's geometry is measured or copied into its
#: variants' own arrays and then dropped
TURTLE_BATCH_MODULES = 1 << 16


def grow_variants(variants: list[VariantParams], *, max_symbols: int, check_stop=None) -> list[GrownVariant]:
    """Derive, interpret and measure every variant at once (Numba, ``prange`` over plants).

    Parameters
    ----------
    variants : list of VariantParams
        The variants to grow.
    max_symbols : int
        Cap on the L-system modules of all variants together.
    check_stop : callable, optional
        Called with no arguments between derivation iterations.

    Returns
    -------
    list of GrownVariant
        One per variant, in order, with its geometry and measures; empty for no variants.

    Raises
    ------
    LSystemError
        If the variants together grow beyond ``max_symbols`` modules.
    """
    if not variants:
        return []
    return derive_variants(variants, max_symbols=max_symbols, check_stop=check_stop).grow()


#: variants derived and measured before in this process, by their parameters (:mod:`fractscape.memo`:
#: on only in ``fractscape watch``); the derived strings are read, never changed, and the caller
#: grows geometry of its own from them (:meth:`DerivedVariants.grow` copies), so no copy is made
DERIVED_MEMO = ProcessMemo("vegetation variants", copy_on_hit=False)


def derived_and_measured(variants: list[VariantParams], *, max_symbols: int, check_stop=None):
    """(:func:`derive_variants`, its :meth:`DerivedVariants.measure`), from :data:`DERIVED_MEMO`
    where it holds these variants. The caller grows geometry of its own from them
    (:meth:`DerivedVariants.grow` copies), so nothing kept is ever changed."""
    key = (tuple(variants), int(max_symbols))
    hit = DERIVED_MEMO.get(key)
    if hit is not None:
        return hit
    derived = derive_variants(variants, max_symbols=max_symbols, check_stop=check_stop)
    result = (derived, derived.measure())
    DERIVED_MEMO.put(key, result)
    return result


def derive_variants(variants: list[VariantParams], *, max_symbols: int, check_stop=None) -> "DerivedVariants":
    """The derived strings of every variant (:func:`fractscape.vegetation.lsystem.derive_many`, all at once).

    Parameters
    ----------
    variants : list of VariantParams
        The variants; each is derived for K + 1 iterations with its own seed.
    max_symbols : int
        Cap on the L-system modules of all variants together.
    check_stop : callable, optional
        Called with no arguments between derivation iterations.

    Returns
    -------
    DerivedVariants
        The variants and their derived strings.

    Raises
    ------
    LSystemError
        If the variants together grow beyond ``max_symbols`` modules, naming the species.

    Notes
    -----
    Each variant's L-system is parsed and packed in turn (:func:`fractscape.vegetation.lsystem.pack`), so only
    the packed arrays of all are held. ``max_symbols`` caps the modules of all variants together.
    """
    from .lsystem import derive_many, pack

    grammars = pack(v.lsystem() for v in variants)
    strings = derive_many(grammars, np.arange(len(variants)), [v.levels + 1 for v in variants],
                          [v.seed for v in variants], max_symbols=max_symbols, check_stop=check_stop,
                          labels=[f"vegetation species {v.species!r}" for v in variants])
    return DerivedVariants(list(variants), strings)


@dataclass(frozen=True)
class VariantMeasures:
    """A grown variant's measures (:func:`_measure`), without its geometry."""

    height_m: float
    canopy_area_m2: float
    canopy_radius_m: float
    silhouette: dict


@dataclass
class DerivedVariants:
    """Variants with their derived strings (plant p of ``strings`` is ``variants[p]``).

    The strings are small beside the geometry the turtle makes of them (two bytes a module and
    eight a parameter, against 48 bytes a segment and 72 a leaf), so a caller can measure every
    variant first and grow the geometry of only those it keeps; the turtle gives the same
    geometry each time.
    """

    variants: list
    strings: object              # lsystem.Strings

    def measure(self) -> list[VariantMeasures]:
        """Every variant's measures; no geometry is kept."""
        out = []
        for start, stop in _batches(self.strings.lengths(), TURTLE_BATCH_MODULES):
            for v in _interpret(self.variants[start:stop], self.strings.plants(start, stop), copy=False):
                _measure(v)
                out.append(VariantMeasures(v.height_m, v.canopy_area_m2, v.canopy_radius_m, v.silhouette))
        return out

    def grow(self, which=None, *, measures: list[VariantMeasures] | None = None) -> list[GrownVariant]:
        """The variants ``which`` (indices; default all, in order) with geometry of their own; their
        measures taken from ``measures`` (one per variant, from :meth:`measure`) or made."""
        which = range(len(self.variants)) if which is None else which
        wanted = sorted(set(int(i) for i in which))
        got = {}
        for start, stop in _batches(self.strings.lengths(), TURTLE_BATCH_MODULES):
            keep = [i for i in wanted[np.searchsorted(wanted, start):] if i < stop]
            if not keep:
                continue
            batch = _interpret(self.variants[start:stop], self.strings.plants(start, stop), copy=True,
                               only=[i - start for i in keep])
            for i, v in zip(keep, batch):
                if measures is None:
                    _measure(v)
                else:
                    m = measures[i]
                    v.height_m, v.canopy_area_m2, v.canopy_radius_m, v.silhouette = (
                        m.height_m, m.canopy_area_m2, m.canopy_radius_m, dict(m.silhouette))
                got[i] = v
        return [got[int(i)] for i in which]


def _batches(lengths: np.ndarray, size: int) -> list[tuple[int, int]]:
    """(start, stop) of consecutive plants holding about ``size`` modules together (one plant at least)."""
    ends = np.cumsum(lengths)
    out, start = [], 0
    while start < len(lengths):
        before = int(ends[start - 1]) if start else 0
        stop = max(start + 1, int(np.searchsorted(ends, before + size, side="right")))
        out.append((start, stop))
        start = stop
    return out


def _interpret(variants: list[VariantParams], strings, *, copy: bool, only=None) -> list[GrownVariant]:
    """The variants of ``strings`` (plant p is ``variants[p]``; ``only`` those of these indices):
    turtle, pipe-model radii, unmeasured. With ``copy`` each has arrays of its own, else views."""
    from ..kernels.turtle import pipe_radii
    from .lsystem import UPRIGHT, interpret_many

    geometry = interpret_many(strings, step=1.0, angle_deg=0.0, frame=UPRIGHT)
    radius = np.empty(geometry.seg_start.shape[0])
    pipe_radii(geometry.seg_offsets, geometry.seg_parent, np.array([v.tip_radius_m for v in variants]), radius)
    own = np.copy if copy else (lambda a: a)
    grown = []
    for p in range(len(variants)) if only is None else only:
        g = geometry.plant(p)
        a = geometry.seg_offsets[p]
        r = own(radius[a:a + len(g["start"])])
        parent = g["parent"]
        end_r = np.full_like(r, 0.0)
        # a segment ends as thick as its thickest child, so tubes taper smoothly
        np.maximum.at(end_r, parent[parent >= 0], r[parent >= 0])
        end_r = np.where(end_r > 0, end_r, r * 0.7)
        grown.append(GrownVariant(variants[p], own(g["start"]), own(g["end"]), r, end_r, own(g["depth"]),
                                  own(g["order"]), own(g["leaf_pos"]), own(g["leaf_dir"]), own(g["leaf_up"])))
    return grown


def _measure(v: GrownVariant) -> GrownVariant:
    from scipy.spatial import ConvexHull

    half = 0.5 * v.params.leaf_size_m
    points = np.concatenate([v.seg_start, v.seg_end, v.leaf_pos + v.leaf_dir * 2 * half])
    v.height_m = float(points[:, 2].max())
    xy = points[:, :2]
    if v.params.leaf_size_m > 0 and len(v.leaf_pos):
        # the leaf cards widen the crown by half a card on every side
        ring = np.stack([np.cos(np.linspace(0, 2 * np.pi, 8, endpoint=False)),
                         np.sin(np.linspace(0, 2 * np.pi, 8, endpoint=False))], axis=1) * half
        xy = (v.leaf_pos[:, None, :2] + ring[None]).reshape(-1, 2)
        xy = np.concatenate([xy, points[:, :2]])
    try:
        v.canopy_area_m2 = float(ConvexHull(xy).volume)
    except Exception:          # all points on a line (a single stem): no area
        v.canopy_area_m2 = 0.0
    v.canopy_radius_m = math.sqrt(v.canopy_area_m2 / math.pi)
    v.silhouette = silhouette_dimension(v)
    return v


SILHOUETTE_PIXELS = 512


def silhouette_dimension(v: GrownVariant, *, pixels: int = SILHOUETTE_PIXELS) -> dict:
    """Box-counting dimension (eq. (13)) of the plant's side view (x–z) drawn as 1-pixel lines.

    Parameters
    ----------
    v : GrownVariant
        The grown variant; its segments are drawn.
    pixels : int, optional
        Side of the square image in pixels.

    Returns
    -------
    dict
        ``dimension`` and ``r_squared`` of the fit, ``box_px`` [smallest, largest] box edge in pixels,
        ``image_px`` (``pixels``) and ``target``, the paper's dimension for the variant's kind
        (TARGET_DIMENSION; None for another kind).

    Notes
    -----
    The plant's larger extent spans ``pixels``; boxes of 2 … pixels/8 pixels (powers of two),
    so the fit spans the branching structure, not the pixel grid or the whole outline.
    """
    from ..analysis.dimension import segments_box_dimension

    sizes = np.array([2 ** k for k in range(1, int(math.log2(pixels // 8)) + 1)])
    result = segments_box_dimension(v.seg_start[:, 0], v.seg_start[:, 2], v.seg_end[:, 0], v.seg_end[:, 2],
                                    pixels=pixels, sizes=sizes, min_extent=1e-9)
    return {"dimension": float(result.dimension), "r_squared": float(result.r2),
            "box_px": [int(sizes[0]), int(sizes[-1])], "image_px": pixels,
            "target": TARGET_DIMENSION.get(v.params.kind)}


def variant_name(params) -> str:
    """A grown variant's name in the report.

    Parameters
    ----------
    params : VariantParams
        The variant's parameters (species, profile, angle class, variant).

    Returns
    -------
    str
        ``{species}_z{profile}_a{p|m}{|angle class|}_v{variant}``: ``p`` for an angle class ≥ 0,
        ``m`` below; the ``_z{profile}`` part only for a zone profile other than 0.
    """
    sign = "p" if params.angle_class >= 0 else "m"
    zone = f"_z{params.profile}" if params.profile else ""
    return f"{params.species}{zone}_a{sign}{abs(params.angle_class)}_v{params.variant}"
