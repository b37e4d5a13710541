"""The Feix GRASP taxonomy: 33 human grasp types, and the household names used in the field.

Each type carries what the taxonomy classifies it by (Feix et al., "The GRASP Taxonomy of Human
Grasp Types", IEEE THMS 2016): power / intermediate / precision, the opposition type (palm, pad
or side), whether the thumb is abducted or adducted, and the virtual fingers (VF1 opposes VF2;
numbers are digits, 1 = thumb). The ids and names match the template files
``scenes/templates/<hand>/<id>_<name>.yaml`` and the public Dexonomy type list.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from dexfactory.errors import UnknownNameError

Category = Literal["power", "intermediate", "precision"]
Opposition = Literal["palm", "pad", "side"]
Thumb = Literal["abducted", "adducted"]


@dataclass(frozen=True)
class GraspType:
    """One Feix grasp type."""

    id: int
    name: str
    category: Category
    opposition: Opposition
    thumb: Thumb
    virtual_fingers: tuple[str, str]  # (VF1, VF2), e.g. ("palm", "2-5")

    @property
    def slug(self) -> str:
        """File-name form used by templates, e.g. ``03_medium_wrap``."""
        return f"{self.id:02d}_{self.name.lower().replace(' ', '_').replace('-', '_')}"


def _t(id_: int, name: str, cat: Category, opp: Opposition, thumb: Thumb, vf1: str, vf2: str) -> GraspType:
    return GraspType(id_, name, cat, opp, thumb, (vf1, vf2))


GRASP_TYPES: tuple[GraspType, ...] = (
    _t(1, "Large Diameter", "power", "palm", "abducted", "palm", "2-5"),
    _t(2, "Small Diameter", "power", "palm", "abducted", "palm", "2-5"),
    _t(3, "Medium Wrap", "power", "palm", "abducted", "palm", "2-5"),
    _t(4, "Adducted Thumb", "power", "palm", "adducted", "palm", "2-5"),
    _t(5, "Light Tool", "power", "palm", "adducted", "palm", "2-5"),
    _t(6, "Prismatic 4 Finger", "precision", "pad", "abducted", "1", "2-5"),
    _t(7, "Prismatic 3 Finger", "precision", "pad", "abducted", "1", "2-4"),
    _t(8, "Prismatic 2 Finger", "precision", "pad", "abducted", "1", "2-3"),
    _t(9, "Palmar Pinch", "precision", "pad", "abducted", "1", "2"),
    _t(10, "Power Disk", "power", "palm", "abducted", "palm", "2-5"),
    _t(11, "Power Sphere", "power", "palm", "abducted", "palm", "2-5"),
    _t(12, "Precision Disk", "precision", "pad", "abducted", "1", "2-5"),
    _t(13, "Precision Sphere", "precision", "pad", "abducted", "1", "2-5"),
    _t(14, "Tripod", "precision", "pad", "abducted", "1", "2-3"),
    _t(15, "Fixed Hook", "power", "palm", "adducted", "palm", "2-5"),
    _t(16, "Lateral", "intermediate", "side", "adducted", "1", "2"),
    _t(17, "Index Finger Extension", "power", "palm", "adducted", "palm", "3-5"),
    _t(18, "Extension Type", "power", "pad", "abducted", "1", "2-5"),
    _t(19, "Distal Type", "power", "pad", "abducted", "1", "2-5"),
    _t(20, "Writing Tripod", "precision", "side", "abducted", "1", "3"),
    _t(21, "Tripod Variation", "intermediate", "side", "abducted", "1", "3-4"),
    _t(22, "Parallel Extension", "precision", "pad", "adducted", "1", "2-5"),
    _t(23, "Adduction Grip", "intermediate", "side", "abducted", "2", "3"),
    _t(24, "Tip Pinch", "precision", "pad", "abducted", "1", "2"),
    _t(25, "Lateral Tripod", "intermediate", "side", "adducted", "1", "3"),
    _t(26, "Sphere 4 Finger", "power", "pad", "abducted", "1", "2-4"),
    _t(27, "Quadpod", "precision", "pad", "abducted", "1", "2-4"),
    _t(28, "Sphere 3 Finger", "power", "pad", "abducted", "1", "2-3"),
    _t(29, "Stick", "intermediate", "side", "adducted", "2", "3"),
    _t(30, "Palmar", "power", "palm", "adducted", "palm", "2-5"),
    _t(31, "Ring", "power", "pad", "abducted", "1", "2"),
    _t(32, "Ventral", "intermediate", "side", "adducted", "2", "3"),
    _t(33, "Inferior Pincer", "precision", "pad", "abducted", "1", "2"),
)

_BY_ID = {t.id: t for t in GRASP_TYPES}
_BY_KEY = {t.name.lower(): t for t in GRASP_TYPES} | {t.slug: t for t in GRASP_TYPES}

# The first seed's household grasp names ("the 10 most common grasps"), plus the tool-use extras it
# names, mapped to Feix ids. None = the Feix taxonomy has no such type (it covers prehensile grasps
# only, so a non-prehensile "platform" support has no id).
HOUSEHOLD_NAMES: dict[str, int | None] = {
    "medium wrap": 3,
    "lateral pinch": 16,
    "tip pinch": 24,
    "tripod": 14,
    "palmar": 30,
    "palmar pinch": 9,
    "spherical": 11,  # Feix "Power Sphere"
    "cylindrical": 1,  # Cutkosky's cylindrical wrap; Feix splits it into 1/2/3 by diameter
    "hook": 15,  # Feix "Fixed Hook"
    "platform": None,  # non-prehensile support: not in Feix
    "index finger extension": 17,
    "lateral tripod": 25,
}


def grasp_type(key: int | str) -> GraspType:
    """Look a type up by Feix id (``3``, ``"3"``), name (``"Medium Wrap"``), slug or household name."""
    if isinstance(key, int) or (isinstance(key, str) and key.strip().isdigit()):
        t = _BY_ID.get(int(key))
        if t is None:
            raise UnknownNameError(f"grasp type id {key} is not a Feix id; use 1..33")
        return t
    k = key.strip().lower()
    if k in _BY_KEY:
        return _BY_KEY[k]
    k_space = k.replace("_", " ")
    if k_space in _BY_KEY:
        return _BY_KEY[k_space]
    if k_space in HOUSEHOLD_NAMES:
        fid = HOUSEHOLD_NAMES[k_space]
        if fid is None:
            raise UnknownNameError(f"household grasp {key!r} has no Feix id (non-prehensile); pick a Feix type")
        return _BY_ID[fid]
    raise UnknownNameError(
        f"unknown grasp type {key!r}; use a Feix id 1..33, a Feix name such as 'Medium Wrap', "
        f"or a household name ({', '.join(sorted(HOUSEHOLD_NAMES))})"
    )


def parse_types(spec: str | list[int | str]) -> list[GraspType]:
    """Parse a type selection: ``"all"``, ``"power"``/``"precision"``/``"intermediate"``, or ids/names."""
    if isinstance(spec, str):
        s = spec.strip().lower()
        if s == "all":
            return list(GRASP_TYPES)
        if s in ("power", "intermediate", "precision"):
            return [t for t in GRASP_TYPES if t.category == s]
        spec = [p for p in spec.split(",") if p.strip()]
    return [grasp_type(k) for k in spec]
