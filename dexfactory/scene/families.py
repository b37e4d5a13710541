"""Procedural object families: thousands of distinct graspable objects from a seed.

Each family samples the dimensions of one kind of object and writes it as an ordinary
object-set entry (the YAML schema of :mod:`dexfactory.scene.objects`: convex parts, object
frame at the bounding-box centre, z up when the object stands), so a generated set loads with
:func:`~dexfactory.scene.objects.load_object_set` like the household one. The object's
category is its family's name (``proc_cylinder`` ...), its mass the family's stated density
times the volume of its parts, and it is a pure function of ``(family, seed, index)``.

Families (dimension ranges in :data:`FAMILIES`, sizes in metres):

- ``proc_superquadric``: superellipsoids with convex exponents (0.2 to 1.5: boxy to
  pinched-round), one convex mesh part;
- ``proc_cylinder``, ``proc_box``: a cylinder or a box of sampled proportions;
- ``proc_bar``: a straight handle, capsule or square bar; ``proc_t_handle``: a stem with a
  crossbar at its top (two capsules);
- ``proc_mug``: a cylinder body with a three-capsule handle of sampled finger gap;
- ``proc_bottle``: body cylinder, a conical shoulder (a convex frustum mesh) and a neck;
- ``proc_ellipsoid``: spheres and ellipsoids.

Every object stays inside the hands' graspable range (:data:`MIN_EXTENT`,
:data:`MAX_EXTENT`, :data:`MAX_SMALLEST_EXTENT`: the household set's span); ``objects import``
checks user meshes against the same numbers.

:func:`holdout_split` splits a set by a hash of each object id, so the held-out objects are
the same whatever else the set holds; they are for measuring generalisation only (never tune
templates or stage-1 settings on them).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Callable

import numpy as np

from dexfactory.errors import ConfigError
from dexfactory.scene.objects import object_from_dict

# Graspable by the shipped hands (Allegro, LEAP, Shadow): the household set spans a 16 mm marble
# to a 300 mm wine bottle, and its widest smallest edge is the 80 mm mug body.
MIN_EXTENT = 0.015  # m: the largest bounding-box edge is at least this
MAX_EXTENT = 0.30  # m: ... and at most this
MAX_SMALLEST_EXTENT = 0.10  # m: the smallest edge (what a hand spans or wraps) is at most this

_Z_TO_X = [0.7071068, 0.0, 0.7071068, 0.0]  # quaternion turning a capsule's z axis onto x
_DIGITS = 5  # metres rounded to 0.01 mm in the written set


@dataclass(frozen=True)
class Family:
    """One procedural family.

    Attributes:
      name: the family name, also every object's category.
      density: kg/m^3, times the parts' volume gives the mass.
      what: what the family's objects are (one phrase).
      ranges: every sampled dimension's uniform range ``(lo, hi)``: metres (half sizes, as
        MuJoCo sizes are), except names ending in ``_exponent``, ``_ratio`` or ``_share``.
      sample: ``(rng, ranges) -> (parts, description)``: part mappings in the YAML schema (any
        origin; the generator centres them) and a one-line description.
      rgba: the colour the family's objects render with.
    """

    name: str
    density: float
    what: str
    ranges: dict[str, tuple[float, float]]
    sample: Callable[[np.random.Generator, dict], tuple[list[dict], str]]
    rgba: tuple[float, float, float, float]

    @property
    def about(self) -> str:
        """Returns: the family in one line: what it is, its ranges and its density."""
        def rng_text(key, lo, hi):
            if key.endswith("_share"):
                return f"{key} {lo:g}"
            if key.endswith(("_exponent", "_ratio")):
                return f"{key} {lo:g}-{hi:g}"
            return f"{key} {1000 * lo:g}-{1000 * hi:g} mm"

        return f"{self.what}: " + ", ".join(rng_text(k, *v) for k, v in self.ranges.items()) + f"; {self.density:g} kg/m^3"


def _u(rng: np.random.Generator, r: dict, key: str, lo: float | None = None, hi: float | None = None) -> float:
    """A uniform draw from ``r[key]``, optionally narrowed to ``[lo, hi]``."""
    a, b = r[key]
    return float(rng.uniform(a if lo is None else max(a, lo), b if hi is None else min(b, hi)))


def _mm(x: float) -> str:
    return f"{1000 * x:.0f}"


def superquadric_vertices(radii, e1: float, e2: float, segments: int = 8, rings: int = 7) -> np.ndarray:
    """Surface points of a superellipsoid ``(|x/a|^(2/e2) + |y/b|^(2/e2))^(e2/e1) + |z/c|^(2/e1) = 1``.

    Convex for exponents in (0, 2]. With ``segments`` divisible by 4 and an odd ring count the
    points include the six axis extremes, so their hull has the superquadric's bounding box.

    Args:
      radii: (3,) semi-axes a, b, c (m).
      e1: the latitude (z) exponent.
      e2: the longitude (xy) exponent.
      segments: points per latitude ring.
      rings: latitude rings between the poles.

    Returns:
      (segments * rings + 2, 3) points.
    """
    def spow(x, e):
        return np.sign(x) * np.abs(x) ** e

    eta = np.linspace(-np.pi / 2, np.pi / 2, rings + 2)[1:-1, None]
    om = 2 * np.pi * np.arange(segments)[None, :] / segments
    a, b, c = np.asarray(radii, dtype=float)
    x = a * spow(np.cos(eta), e1) * spow(np.cos(om), e2)
    y = b * spow(np.cos(eta), e1) * spow(np.sin(om), e2)
    z = np.broadcast_to(c * spow(np.sin(eta), e1), x.shape)
    ring = np.stack([x, y, z], -1).reshape(-1, 3)
    return np.concatenate([[[0.0, 0.0, -c]], ring, [[0.0, 0.0, c]]])


def _superquadric(rng, r):
    radii = [_u(rng, r, "semi_axis") for _ in range(3)]
    e1, e2 = _u(rng, r, "shape_exponent"), _u(rng, r, "shape_exponent")
    verts = np.round(superquadric_vertices(radii, e1, e2), _DIGITS)
    desc = f"Superquadric {' x '.join(_mm(2 * x) for x in radii)} mm, exponents {e1:.2f} / {e2:.2f}."
    return [{"kind": "mesh", "vertices": verts.tolist()}], desc


def _cylinder(rng, r):
    rad, h = _u(rng, r, "radius"), _u(rng, r, "half_height")
    return [{"kind": "cylinder", "size": [rad, h]}], f"Cylinder {_mm(2 * rad)} x {_mm(2 * h)} mm."


def _box(rng, r):
    thin = _u(rng, r, "half_thickness")
    mid = _u(rng, r, "half_width", lo=thin)
    big = _u(rng, r, "half_height", lo=mid)
    return [{"kind": "box", "size": [mid, thin, big]}], f"Box {_mm(2 * mid)} x {_mm(2 * thin)} x {_mm(2 * big)} mm."


def _bar(rng, r):
    t, h = _u(rng, r, "half_thickness"), _u(rng, r, "half_length")
    if rng.uniform() < r["round_share"][0]:
        return [{"kind": "capsule", "size": [t, h]}], f"Round bar {_mm(2 * t)} mm thick, {_mm(2 * (h + t))} mm long."
    w = _u(rng, r, "half_thickness")
    return [{"kind": "box", "size": [t, w, h + t]}], f"Square bar {_mm(2 * t)} x {_mm(2 * w)} mm, {_mm(2 * (h + t))} mm long."


def _t_handle(rng, r):
    rs, hs = _u(rng, r, "stem_radius"), _u(rng, r, "stem_half_length")
    rc, hc = _u(rng, r, "crossbar_radius"), _u(rng, r, "crossbar_half_length")
    parts = [{"kind": "capsule", "size": [rs, hs]},
             {"kind": "capsule", "size": [rc, hc], "pos": [0.0, 0.0, hs], "quat": _Z_TO_X}]
    return parts, f"T-handle: {_mm(2 * rs)} mm stem {_mm(2 * hs)} mm long, {_mm(2 * rc)} mm crossbar {_mm(2 * (hc + rc))} mm wide."


def _mug(rng, r):
    rad, h = _u(rng, r, "radius"), _u(rng, r, "half_height")
    rh, gap = _u(rng, r, "handle_radius"), _u(rng, r, "finger_gap")
    zh = _u(rng, r, "handle_height_ratio") * h
    arm = (gap + rh) / 2  # arm capsules run from the body wall to the grip
    parts = [{"kind": "cylinder", "size": [rad, h]},
             {"kind": "capsule", "size": [rh, arm], "pos": [rad + arm, 0.0, zh], "quat": _Z_TO_X},
             {"kind": "capsule", "size": [rh, arm], "pos": [rad + arm, 0.0, -zh], "quat": _Z_TO_X},
             {"kind": "capsule", "size": [rh, zh], "pos": [rad + gap + rh, 0.0, 0.0]}]
    return parts, f"Mug {_mm(2 * rad)} x {_mm(2 * h)} mm body, handle on +x ({_mm(gap)} mm finger gap)."


def _bottle(rng, r):
    rb, hb = _u(rng, r, "radius"), _u(rng, r, "half_height")
    shoulder = _u(rng, r, "shoulder_height")
    rn, hn = _u(rng, r, "neck_radius", hi=0.6 * rb), _u(rng, r, "neck_half_length")
    seg = 16
    phi = 2 * np.pi * np.arange(seg) / seg
    ring = np.stack([np.cos(phi), np.sin(phi)], -1)
    frustum = np.concatenate([np.column_stack([rb * ring, np.full(seg, hb)]),
                              np.column_stack([rn * ring, np.full(seg, hb + shoulder)])])
    parts = [{"kind": "cylinder", "size": [rb, hb]},
             {"kind": "mesh", "vertices": np.round(frustum, _DIGITS).tolist()},
             {"kind": "cylinder", "size": [rn, hn], "pos": [0.0, 0.0, hb + shoulder + hn]}]
    height = 2 * hb + shoulder + 2 * hn
    return parts, f"Bottle {_mm(2 * rb)} x {_mm(height)} mm, {_mm(2 * rn)} mm neck."


def _ellipsoid(rng, r):
    if rng.uniform() < r["sphere_share"][0]:
        rad = _u(rng, r, "semi_axis")
        return [{"kind": "sphere", "size": [rad]}], f"Sphere {_mm(2 * rad)} mm."
    radii = [_u(rng, r, "semi_axis") for _ in range(3)]
    return [{"kind": "ellipsoid", "size": radii}], f"Ellipsoid {' x '.join(_mm(2 * x) for x in radii)} mm."


# The one home of every family's dimensions (half sizes in m, as MuJoCo sizes). A ``*_share``
# is a probability, given as (p, p). Ranges keep every object inside MIN_EXTENT..MAX_EXTENT with
# its smallest edge <= MAX_SMALLEST_EXTENT (tests/test_objects_families.py checks 1,000 of them).
FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("proc_superquadric", 700.0, "superellipsoid with convex exponents (wood, plastic)",
           {"semi_axis": (0.015, 0.05), "shape_exponent": (0.2, 1.5)}, _superquadric, (0.55, 0.75, 0.45, 1.0)),
    Family("proc_cylinder", 900.0, "cylinder (a full can or jar)",
           {"radius": (0.01, 0.045), "half_height": (0.015, 0.11)}, _cylinder, (0.75, 0.25, 0.20, 1.0)),
    Family("proc_box", 500.0, "box, thickness <= width <= height (a carton)",
           {"half_thickness": (0.008, 0.04), "half_width": (0.008, 0.06), "half_height": (0.008, 0.11)},
           _box, (0.85, 0.60, 0.25, 1.0)),
    Family("proc_bar", 800.0, "straight handle, round (capsule) or square (a tool handle)",
           {"half_thickness": (0.006, 0.02), "half_length": (0.04, 0.12), "round_share": (0.6, 0.6)},
           _bar, (0.90, 0.75, 0.10, 1.0)),
    Family("proc_t_handle", 800.0, "T-handle: a stem with a crossbar at its top",
           {"stem_radius": (0.006, 0.015), "stem_half_length": (0.03, 0.08), "crossbar_radius": (0.008, 0.018),
            "crossbar_half_length": (0.03, 0.07)}, _t_handle, (0.70, 0.50, 0.30, 1.0)),
    Family("proc_mug", 700.0, "mug: cylinder body, three-capsule handle on +x (ceramic, empty)",
           {"radius": (0.03, 0.048), "half_height": (0.035, 0.06), "handle_radius": (0.005, 0.008),
            "finger_gap": (0.015, 0.028), "handle_height_ratio": (0.5, 0.75)}, _mug, (0.92, 0.90, 0.82, 1.0)),
    Family("proc_bottle", 1000.0, "bottle: body, conical shoulder, neck (neck radius <= 0.6 body radius; full)",
           {"radius": (0.025, 0.045), "half_height": (0.05, 0.09), "shoulder_height": (0.015, 0.05),
            "neck_radius": (0.010, 0.017), "neck_half_length": (0.01, 0.035)}, _bottle, (0.25, 0.55, 0.85, 1.0)),
    Family("proc_ellipsoid", 500.0, "sphere or ellipsoid (a ball)",
           {"semi_axis": (0.015, 0.05), "sphere_share": (0.3, 0.3)}, _ellipsoid, (0.80, 0.90, 0.20, 1.0)),
)}


def _seed_of(*parts) -> int:
    return int.from_bytes(hashlib.sha256("/".join(map(str, parts)).encode()).digest()[:8], "little")


def generate_object(family: str, seed: int, index: int) -> dict:
    """One procedural object as an object-set entry (a mapping for the YAML).

    Args:
      family: a name in :data:`FAMILIES`.
      seed: the set's seed.
      index: the object's index within its family.

    Returns:
      ``{id, category, description, nominal_size, mass, rgba, parts}``, the same for the same
      arguments on every machine; parts centred on the bounding box.

    Raises:
      ConfigError: unknown family.
    """
    fam = _family(family)
    rng = np.random.default_rng(_seed_of(family, seed, index))
    parts, description = fam.sample(rng, fam.ranges)
    raw = {"id": f"{family}_s{seed}_{index:05d}", "category": family, "description": description,
           "nominal_size": 1.0, "mass": 1.0, "rgba": list(fam.rgba), "parts": parts}
    where = f"<family {family}>"
    for part in parts:
        if "size" in part:
            part["size"] = [round(float(s), _DIGITS) for s in part["size"]]
    lo, hi = object_from_dict(raw, source=where).bounds()
    centre = (lo + hi) / 2
    for part in parts:
        part["pos"] = [round(float(p - c), _DIGITS) for p, c in zip(part.get("pos", (0.0, 0.0, 0.0)), centre)]
    obj = object_from_dict(raw, source=where)  # as written: sizes and mass from the rounded parts
    lo, hi = obj.bounds()
    raw["nominal_size"] = round(float((hi - lo).max()), 6)
    raw["mass"] = round(float(fam.density * sum(p.volume() for p in obj.parts)), 6)
    return raw


def generate_objects(n: int, seed: int = 0, families: list[str] | None = None) -> list[dict]:
    """``n`` procedural objects, dealt round-robin over ``families`` (default: all, in order).

    Object ``i`` is index ``i // F`` of family ``i % F``, so a larger ``n`` with the same seed
    and families extends a smaller one.

    Args:
      n: how many objects.
      seed: the set's seed.
      families: family names (default: every family in :data:`FAMILIES`).

    Returns:
      The objects' mappings (:func:`generate_object`).

    Raises:
      ConfigError: ``n`` below 1 or an unknown family.
    """
    if n < 1:
        raise ConfigError(f"--n {n}: generate at least one object")
    names = list(FAMILIES) if not families else [_family(f).name for f in families]
    if len(set(names)) != len(names):
        raise ConfigError(f"--families {','.join(names)}: a family is named twice")
    return [generate_object(names[i % len(names)], seed, i // len(names)) for i in range(n)]


def holdout_key(object_id: str) -> float:
    """A stable number in [0, 1) from an object id (sha256), that :func:`holdout_split` cuts.

    Args:
      object_id: the id.

    Returns:
      The id's position in [0, 1).
    """
    return int.from_bytes(hashlib.sha256(object_id.encode()).digest()[:8], "big") / 2.0**64


def holdout_split(objects: list[dict], fraction: float) -> tuple[list[dict], list[dict]]:
    """Split objects into (train, held out) by their id hash: held out where ``holdout_key < fraction``.

    An object's side depends on its id only, so it never moves when the set grows or shrinks.

    Args:
      objects: object mappings (an ``id`` each).
      fraction: the held-out share, in (0, 1).

    Returns:
      ``(train, heldout)``, each in the input order.

    Raises:
      ConfigError: ``fraction`` outside (0, 1).
    """
    if not 0.0 < fraction < 1.0:
        raise ConfigError(f"--holdout {fraction}: give the held-out share as a fraction between 0 and 1 (e.g. 0.33)")
    held = [holdout_key(o["id"]) < fraction for o in objects]
    return [o for o, h in zip(objects, held) if not h], [o for o, h in zip(objects, held) if h]


def _family(name: str) -> Family:
    try:
        return FAMILIES[name]
    except KeyError:
        raise ConfigError(f"unknown object family {name!r}; known: {', '.join(FAMILIES)}") from None
