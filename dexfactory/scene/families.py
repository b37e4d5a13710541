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
      about: what the family is and its dimension ranges.
      sample: ``rng -> (parts, description)``: part mappings in the YAML schema (any origin;
        the generator centres them) and a one-line description.
      rgba: the colour the family's objects render with.
    """

    name: str
    density: float
    about: str
    sample: Callable[[np.random.Generator], tuple[list[dict], str]]
    rgba: tuple[float, float, float, float]


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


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


def _superquadric(rng):
    radii = [_u(rng, 0.015, 0.05) for _ in range(3)]
    e1, e2 = _u(rng, 0.2, 1.5), _u(rng, 0.2, 1.5)
    verts = np.round(superquadric_vertices(radii, e1, e2), _DIGITS)
    desc = f"Superquadric {' x '.join(_mm(2 * r) for r in radii)} mm, exponents {e1:.2f} / {e2:.2f}."
    return [{"kind": "mesh", "vertices": verts.tolist()}], desc


def _cylinder(rng):
    r, h = _u(rng, 0.01, 0.045), _u(rng, 0.015, 0.11)
    return [{"kind": "cylinder", "size": [r, h]}], f"Cylinder {_mm(2 * r)} x {_mm(2 * h)} mm."


def _box(rng):
    small = _u(rng, 0.008, 0.04)
    mid = _u(rng, small, 0.06)
    big = _u(rng, mid, 0.11)
    return [{"kind": "box", "size": [mid, small, big]}], f"Box {_mm(2 * mid)} x {_mm(2 * small)} x {_mm(2 * big)} mm."


def _bar(rng):
    r, h = _u(rng, 0.006, 0.02), _u(rng, 0.04, 0.12)
    if rng.uniform() < 0.6:
        return [{"kind": "capsule", "size": [r, h]}], f"Round bar {_mm(2 * r)} mm thick, {_mm(2 * (h + r))} mm long."
    w = _u(rng, 0.006, 0.02)
    return [{"kind": "box", "size": [r, w, h + r]}], f"Square bar {_mm(2 * r)} x {_mm(2 * w)} mm, {_mm(2 * (h + r))} mm long."


def _t_handle(rng):
    rs, hs = _u(rng, 0.006, 0.015), _u(rng, 0.03, 0.08)
    rc, hc = _u(rng, 0.008, 0.018), _u(rng, 0.03, 0.07)
    parts = [{"kind": "capsule", "size": [rs, hs]},
             {"kind": "capsule", "size": [rc, hc], "pos": [0.0, 0.0, hs], "quat": _Z_TO_X}]
    return parts, f"T-handle: {_mm(2 * rs)} mm stem {_mm(2 * hs)} mm long, {_mm(2 * rc)} mm crossbar {_mm(2 * (hc + rc))} mm wide."


def _mug(rng):
    r, h = _u(rng, 0.03, 0.048), _u(rng, 0.035, 0.06)
    rh, gap = _u(rng, 0.005, 0.008), _u(rng, 0.015, 0.028)
    zh = _u(rng, 0.5, 0.75) * h
    arm = (gap + rh) / 2  # arm capsules run from the body wall to the grip
    parts = [{"kind": "cylinder", "size": [r, h]},
             {"kind": "capsule", "size": [rh, arm], "pos": [r + arm, 0.0, zh], "quat": _Z_TO_X},
             {"kind": "capsule", "size": [rh, arm], "pos": [r + arm, 0.0, -zh], "quat": _Z_TO_X},
             {"kind": "capsule", "size": [rh, zh], "pos": [r + gap + rh, 0.0, 0.0]}]
    return parts, f"Mug {_mm(2 * r)} x {_mm(2 * h)} mm body, handle on +x ({_mm(gap)} mm finger gap)."


def _bottle(rng):
    rb, hb = _u(rng, 0.025, 0.045), _u(rng, 0.05, 0.09)
    shoulder = _u(rng, 0.015, 0.05)
    rn, hn = _u(rng, 0.010, min(0.017, 0.6 * rb)), _u(rng, 0.01, 0.035)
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


def _ellipsoid(rng):
    if rng.uniform() < 0.3:
        r = _u(rng, 0.015, 0.05)
        return [{"kind": "sphere", "size": [r]}], f"Sphere {_mm(2 * r)} mm."
    radii = [_u(rng, 0.015, 0.05) for _ in range(3)]
    return [{"kind": "ellipsoid", "size": radii}], f"Ellipsoid {' x '.join(_mm(2 * r) for r in radii)} mm."


FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("proc_superquadric", 700.0, "superellipsoid, semi-axes 15-50 mm, exponents 0.2-1.5 (wood/plastic)",
           _superquadric, (0.55, 0.75, 0.45, 1.0)),
    Family("proc_cylinder", 900.0, "cylinder, radius 10-45 mm, height 30-220 mm (a full can or jar)",
           _cylinder, (0.75, 0.25, 0.20, 1.0)),
    Family("proc_box", 500.0, "box, edges 16-80 / up to 120 / up to 220 mm (a carton)", _box, (0.85, 0.60, 0.25, 1.0)),
    Family("proc_bar", 800.0, "round or square bar 12-40 mm thick, 90-280 mm long (a tool handle)",
           _bar, (0.90, 0.75, 0.10, 1.0)),
    Family("proc_t_handle", 800.0, "T-handle: 12-30 mm stem 60-160 mm long, 16-36 mm crossbar",
           _t_handle, (0.70, 0.50, 0.30, 1.0)),
    Family("proc_mug", 700.0, "mug: body radius 30-48 mm, height 70-120 mm, handle gap 15-28 mm (ceramic, empty)",
           _mug, (0.92, 0.90, 0.82, 1.0)),
    Family("proc_bottle", 1000.0, "bottle: body radius 25-45 mm, 100-180 mm tall, a 15-50 mm shoulder, a 20-34 mm neck 20-70 mm long (full)",
           _bottle, (0.25, 0.55, 0.85, 1.0)),
    Family("proc_ellipsoid", 500.0, "sphere or ellipsoid, semi-axes 15-50 mm (a ball)", _ellipsoid, (0.80, 0.90, 0.20, 1.0)),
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
    parts, description = fam.sample(rng)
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
