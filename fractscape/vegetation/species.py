"""The species library (fractscape/data/species.yaml) and a project's species over it.

A project's ``vegetation.species`` entry names a library species and may override any of its
keys; a species the library does not hold must give every key its kind needs. The library is
validated like a project file, by the same model (:class:`fractscape.config.model.SpeciesConfig`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ..config.fields import domain_rule
from ..config.model import PLANT_KINDS, VegetationConfig

__all__ = ["LIBRARY_FILE", "PLANT_KINDS", "DOMAIN_RULES", "library", "merge_species", "required_keys",
           "resolved_species", "species_problems"]

LIBRARY_FILE = Path(__file__).resolve().parent.parent / "data" / "species.yaml"
#: keys every plant species needs; lawn and ground cover need only their colour
PLANT_KEYS = ("kind", "drought_tolerant", "l0_m", "r", "lmin_m", "theta0_deg", "delta_deg", "m0", "beta",
              "m_max", "canopy_m2", "ideal_slope_deg", "tip_radius_m", "leaf_size_m", "bark_colour", "leaf_colour")
AREA_KEYS = ("kind", "leaf_colour")


@lru_cache(maxsize=1)
def library() -> dict:
    """The shipped species library: name → SpeciesConfig (validated like a project file)."""
    from ..config.fields import section_list
    from ..config.model import SpeciesConfig
    from ..config.validate import build
    from ..config.yaml_loader import parse_document

    @dataclass(frozen=True)
    class Library:
        species: tuple = section_list(SpeciesConfig, "species", max_items=1000)

    doc = parse_document(LIBRARY_FILE.read_bytes(), file=str(LIBRARY_FILE))
    config, _ = build(Library, doc)
    return {s.name: s for s in config.species}


def required_keys(kind: str | None) -> tuple[str, ...]:
    """The keys a species of ``kind`` needs.

    Parameters
    ----------
    kind : str or None
        The species' kind ("arbor", "shrub", "lawn", "groundcover"); None when not given.

    Returns
    -------
    tuple of str
        AREA_KEYS (kind and leaf colour) for lawn and ground cover, else PLANT_KEYS.
    """
    return AREA_KEYS if kind in ("lawn", "groundcover") else PLANT_KEYS


def merge_species(entry) -> object:
    """A project's species entry over the library entry of the same name (given keys win).

    Parameters
    ----------
    entry : SpeciesConfig
        A ``vegetation.species`` entry.

    Returns
    -------
    SpeciesConfig
        The library entry with every key ``entry`` gives (not None) replaced; ``entry`` itself when
        the library holds no species of its name.
    """
    base = library().get(entry.name)
    if base is None:
        return entry
    given = {f.name: getattr(entry, f.name) for f in dataclasses.fields(entry)
             if getattr(entry, f.name) is not None}
    return dataclasses.replace(base, **given)


def species_problems(entries) -> list:
    """Rule for ``vegetation.species``: known or complete, and each name once.

    Parameters
    ----------
    entries : sequence of SpeciesConfig
        The ``vegetation.species`` entries.

    Returns
    -------
    list of (sub_path, message)
        One entry per problem, the path relative to the ``vegetation`` section.
    """
    out = []
    seen = set()
    for i, entry in enumerate(entries):
        if entry.name in seen:
            out.append((("species", i, "name"), f"{entry.name!r} is listed twice"))
        seen.add(entry.name)
        merged = merge_species(entry)
        missing = [k for k in required_keys(merged.kind) if getattr(merged, k) is None]
        if missing:
            known = ", ".join(sorted(library()))
            out.append((("species", i), f"{entry.name!r} is not in the species library ({known}); a new "
                                        f"species needs {', '.join(missing)}"))
    return out


def resolved_species(config) -> list:
    """The species a vegetation section plants, library values filled in.

    Parameters
    ----------
    config : VegetationConfig
        Its ``species`` are read.

    Returns
    -------
    list of SpeciesConfig
        Each listed species merged over the library (:func:`merge_species`), or every library species
        when none is listed.
    """
    entries = config.species or tuple(library().values())
    return [merge_species(e) for e in entries]


@domain_rule("species")
def _species_known_or_complete(v):
    return species_problems(v.species)


#: the rules this package adds to the project's validation (fractscape.project)
DOMAIN_RULES = {VegetationConfig: [_species_known_or_complete]}
