"""Object library: convex-part objects from YAML object sets (``scenes/objects/<set>.yaml``).

An :class:`ObjectAsset` is a union of convex :class:`Part`s in the object frame. Everything
downstream uses the same parts: MuJoCo geoms (:meth:`ObjectAsset.add_to_body`), surface samples
for stage-1 alignment, a signed distance for penetration checks and tactile depth, and padded
arrays (:meth:`ObjectAsset.parts_arrays`) for JAX ports of the distance.

Only four part kinds survive loading: ``sphere``, ``box``, ``capsule`` and ``mesh`` (a convex
hull of at most 64 vertices). YAML may also say ``cylinder`` or ``ellipsoid``; those are turned
into convex meshes at load time because MJX-JAX cannot collide cylinders with
boxes/spheres/meshes, nor ellipsoids with boxes/meshes.

YAML layout (sizes follow MuJoCo conventions, SI units)::

    name: household
    objects:
      - id: soda_can
        category: can
        nominal_size: 0.122      # largest edge of the bounding box, m
        mass: 0.385              # real-world mass, kg
        parts:
          - {kind: cylinder, size: [0.033, 0.061]}            # radius, half-height
          - {kind: capsule, size: [0.006, 0.02], pos: [x, y, z], quat: [w, x, y, z]}

Part sizes: sphere ``[r]``; box ``[hx, hy, hz]`` (half-extents); capsule ``[r, half_length]``
(axis z); cylinder ``[r, half_height]`` (axis z, optional ``segments``, default 16, at most 32);
ellipsoid ``[rx, ry, rz]`` (optional ``segments`` (default 8) and ``rings`` (default 5),
``segments * rings + 2 <= 64``); mesh: ``vertices: [[x, y, z], ...]`` or ``file: relative/path.obj``
(its convex hull, reduced to 64 vertices).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np
import pydantic
import trimesh as _trimesh
import yaml
from scipy.spatial import ConvexHull, QhullError

from dexfactory import resources
from dexfactory.scene.frames import quat_to_mat
from dexfactory.scene.geometry import KIND_CODES, MAX_HULL_VERTICES, hull_data, local_signed_distance, pad_parts
from dexfactory.errors import AssetError, ConfigError, UnknownNameError
from dexfactory.yamlconfig import SafeDumper, format_validation_error, read_yaml

# Hull sizes: MJX-JAX collides convex pairs with a separating-axis test whose cost grows with
# vertices and faces (< 32 vertices advised convex-vs-convex, and MJX treats boxes as meshes),
# and it subsamples hull faces of more than 20 vertices (mjx/_src/mesh.py
# _MAX_HULL_FACE_VERTICES). Cylinders default to 16 segments (32 vertices; chord error 2% of
# the radius), ellipsoids to 8 longitudes x 5 rings + 2 poles (42 vertices).
DEFAULT_CYLINDER_SEGMENTS = 16
ELLIPSOID_SEGMENTS = 8
ELLIPSOID_RINGS = 5

COLLIDER_GROUP = 3

CATEGORY_RGBA = {
    "can": (0.75, 0.12, 0.12, 1.0),
    "bottle": (0.25, 0.55, 0.85, 1.0),
    "mug": (0.92, 0.90, 0.82, 1.0),
    "ball": (0.80, 0.90, 0.20, 1.0),
    "box": (0.85, 0.60, 0.25, 1.0),
    "plate": (0.95, 0.95, 0.95, 1.0),
    "pen": (0.15, 0.25, 0.70, 1.0),
    "egg": (0.95, 0.88, 0.72, 1.0),
    "tool": (0.90, 0.75, 0.10, 1.0),
    "small": (0.55, 0.35, 0.75, 1.0),
}
DEFAULT_RGBA = (0.6, 0.6, 0.6, 1.0)


# ---------------------------------------------------------------------------------------------
# Geometry helpers (vectorised numpy)
# ---------------------------------------------------------------------------------------------


def cylinder_vertices(radius: float, half_height: float, segments: int = DEFAULT_CYLINDER_SEGMENTS) -> np.ndarray:
    """Vertices (2*segments, 3) of a prism inscribed in a z-axis cylinder (first at +x).

    Args:
      radius: m.
      half_height: m.
      segments: vertices per ring.

    Returns:
      (2 * segments, 3) vertices.
    """
    phi = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(phi), radius * np.sin(phi)], -1)
    return np.concatenate(
        [np.column_stack([ring, np.full(segments, -half_height)]), np.column_stack([ring, np.full(segments, half_height)])]
    )


def ellipsoid_vertices(radii, segments: int = ELLIPSOID_SEGMENTS, rings: int = ELLIPSOID_RINGS) -> np.ndarray:
    """Vertices of a polytope inscribed in an ellipsoid: latitude rings plus two poles.

    Alternate rings are turned by half a step so the facets stay small. With an odd ring count
    the middle ring is the (unturned) equator, so with ``segments`` divisible by 4 it and the
    poles touch the ellipsoid's bounding box. The polytope is inscribed: 8 x 5 keeps 86% of
    the volume (the mass is still exact, densities follow the hull volume).

    Args:
      radii: (3,) semi-axes, m.
      segments: vertices per ring.
      rings: latitude rings.

    Returns:
      (segments * rings + 2, 3) vertices.
    """
    radii = np.asarray(radii, dtype=float)
    theta = np.pi * np.arange(1, rings + 1) / (rings + 1)
    k = np.arange(1, rings + 1)
    offset = np.where((k - (rings + 1) // 2) % 2 == 0, 0.0, np.pi / segments)
    phi = 2 * np.pi * np.arange(segments)[None, :] / segments + offset[:, None]
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring_pts = np.stack([st * np.cos(phi), st * np.sin(phi), np.broadcast_to(ct, phi.shape)], -1).reshape(-1, 3)
    unit = np.concatenate([[[0.0, 0.0, 1.0]], ring_pts, [[0.0, 0.0, -1.0]]])
    return unit * radii


# ---------------------------------------------------------------------------------------------
# Parts and assets
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Part:
    """One convex piece in the object frame, unscaled.

    ``kind`` is ``sphere`` (size ``(r,)``), ``box`` (half-extents), ``capsule`` (``(r,
    half_length)``, axis z) or ``mesh`` (``vertices`` (V, 3), V <= 64, in the part frame,
    their convex hull is the shape). ``pos``/``quat`` (wxyz) place the part in the object frame.
    """

    kind: Literal["sphere", "box", "capsule", "mesh"]
    size: np.ndarray
    pos: np.ndarray
    quat: np.ndarray
    vertices: np.ndarray | None = None

    def __post_init__(self):
        # Arrays are stored read-only: loaded sets are cached and shared between callers.
        for name in ("size", "pos", "quat", "vertices"):
            value = getattr(self, name)
            if value is not None:
                arr = np.array(value, dtype=float)
                arr.flags.writeable = False
                object.__setattr__(self, name, arr)
        if self.kind not in KIND_CODES:
            raise ValueError(f"Part.kind must be one of {tuple(KIND_CODES)}, got {self.kind!r}")
        if self.kind == "mesh":
            if self.vertices is None or len(self.vertices) < 4:
                raise ValueError("a mesh Part needs at least 4 vertices")
            if len(self.vertices) > MAX_HULL_VERTICES:
                raise ValueError(f"a mesh Part may have at most {MAX_HULL_VERTICES} vertices, got {len(self.vertices)}")

    @property
    def rotation(self) -> np.ndarray:
        return quat_to_mat(self.quat)

    def volume(self) -> float:
        """Volume of the unscaled part (m^3), as MuJoCo computes it for the geom.

        Returns:
          Volume, m^3.
        """
        if self.kind == "sphere":
            return 4.0 / 3.0 * np.pi * self.size[0] ** 3
        if self.kind == "box":
            return 8.0 * float(np.prod(self.size[:3]))
        if self.kind == "capsule":
            r, h = self.size[:2]
            return np.pi * r * r * 2 * h + 4.0 / 3.0 * np.pi * r**3
        return hull_data(self.vertices)[4]

    def area(self) -> float:
        """Surface area of the unscaled part (m^2).

        Returns:
          Area, m^2.
        """
        if self.kind == "sphere":
            return 4.0 * np.pi * self.size[0] ** 2
        if self.kind == "box":
            hx, hy, hz = self.size[:3]
            return 8.0 * (hx * hy + hy * hz + hx * hz)
        if self.kind == "capsule":
            r, h = self.size[:2]
            return 2 * np.pi * r * 2 * h + 4 * np.pi * r * r
        return hull_data(self.vertices)[3]

    def local_signed_distance(self, p: np.ndarray) -> np.ndarray:
        """Signed distance of points (N, 3) given in the part frame (> 0 outside).

        Args:
          p: (N, 3) part-frame points.

        Returns:
          (N,) distances, :func:`dexfactory.scene.geometry.local_signed_distance`.
        """
        planes = hull_data(self.vertices)[0] if self.kind == "mesh" else None
        return local_signed_distance(self.kind, self.size, p, planes)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of object-frame points (N, 3) to this (unscaled) part.

        Args:
          points: (N, 3) object-frame points.

        Returns:
          (N,) distances (> 0 outside), from the geometry kernel.
        """
        local = (np.asarray(points, dtype=float) - self.pos) @ self.rotation
        return self.local_signed_distance(local)

    def sample_local(self, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """``n`` area-uniform points on the part surface and their outward normals (part frame).

        Args:
          n: number of samples.
          rng: the generator.

        Returns:
          ``(points (n, 3), normals (n, 3))`` in the part frame.
        """
        if self.kind == "sphere":
            nrm = rng.normal(size=(n, 3))
            nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
            return self.size[0] * nrm, nrm
        if self.kind == "box":
            h = np.asarray(self.size[:3], dtype=float)
            face_area = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])
            axis = rng.choice(3, size=n, p=face_area / face_area.sum())
            sign = rng.choice([-1.0, 1.0], size=n)
            pts = rng.uniform(-1.0, 1.0, size=(n, 3)) * h
            pts[np.arange(n), axis] = sign * h[axis]
            nrm = np.zeros((n, 3))
            nrm[np.arange(n), axis] = sign
            return pts, nrm
        if self.kind == "capsule":
            r, hl = self.size[:2]
            side = rng.uniform(size=n) < (2 * np.pi * r * 2 * hl) / self.area()
            phi = rng.uniform(0, 2 * np.pi, size=n)
            nrm = np.stack([np.cos(phi), np.sin(phi), np.zeros(n)], -1)
            pts = r * nrm
            pts[:, 2] = rng.uniform(-hl, hl, size=n)
            caps = ~side
            sph = rng.normal(size=(int(caps.sum()), 3))
            sph /= np.linalg.norm(sph, axis=1, keepdims=True)
            nrm[caps] = sph
            pts[caps] = r * sph + np.where(sph[:, 2:3] >= 0, 1.0, -1.0) * np.array([0.0, 0.0, hl])
            return pts, nrm
        _, tris, tri_n, _, _ = hull_data(self.vertices)
        a = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
        idx = rng.choice(len(tris), size=n, p=a / a.sum())
        u, v = rng.uniform(size=(2, n))
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        t = tris[idx]
        pts = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
        return pts, tri_n[idx]

    def local_trimesh(self) -> _trimesh.Trimesh:
        """A triangle mesh of the part in its own frame (spheres/capsules tessellated).

        Returns:
          A ``trimesh.Trimesh`` in the part frame.
        """
        if self.kind == "sphere":
            return _trimesh.creation.icosphere(subdivisions=3, radius=self.size[0])
        if self.kind == "box":
            return _trimesh.creation.box(extents=2 * np.asarray(self.size[:3]))
        if self.kind == "capsule":
            r, hl = self.size[:2]
            return _trimesh.creation.capsule(height=2 * hl, radius=r, count=[16, 16])
        return _trimesh.convex.convex_hull(self.vertices)


def _check_scale(scale: float) -> float:
    scale = float(scale)
    if not np.isfinite(scale) or scale <= 0:
        raise ValueError(f"object scale must be a positive number, got {scale}")
    return scale


@dataclass(frozen=True, eq=False)
class ObjectAsset:
    """A rigid object: convex parts in the object frame plus its category, size and mass.

    ``nominal_size`` is the largest edge of the real object's bounding box (m); ``mass`` its
    real-world mass (kg). ``scale`` arguments scale the geometry uniformly about the object
    origin (mass is not scaled; pass ``mass=`` to :meth:`add_to_body` for that).
    """

    id: str
    category: str
    nominal_size: float
    mass: float
    parts: tuple[Part, ...]
    rgba: tuple[float, float, float, float] | None = None

    # -- MuJoCo ------------------------------------------------------------------------------

    def add_to_body(self, spec: mujoco.MjSpec, body, scale: float = 1.0, name_prefix: str = "object", mass: float | None = None,
                    mesh_names: list[str] | None = None) -> list:
        """Add the scaled parts as collider geoms of ``body`` in ``spec``; return the geoms.

        Geoms are named ``<prefix>_geom<i>`` (meshes ``<prefix>_mesh<i>``), sit in group 3 with
        ``contype=0 conaffinity=0`` (the assembly declares explicit pairs), and share one
        density chosen so the body's mass equals ``mass`` (default: the asset's mass).

        Args:
          spec: the ``mujoco.MjSpec`` being built.
          body: the ``MjsBody`` the geoms go on.
          scale: uniform scale.
          name_prefix: geom and mesh name prefix.
          mass: body mass, kg (default: the asset's).
          mesh_names: for each mesh part in order, the name of a mesh asset already in
            ``spec`` holding its scaled vertices (see :meth:`mesh_assets`), used instead of
            adding one (a model of several objects shares one mesh pool).

        Returns:
          The added ``MjsGeom`` list, in part order.
        """
        scale = _check_scale(scale)
        target = self.mass if mass is None else float(mass)
        if not target > 0:
            raise ValueError(f"object mass must be positive, got {target}")
        total_volume = sum(p.volume() for p in self.parts) * scale**3
        density = target / total_volume
        rgba = self.rgba or CATEGORY_RGBA.get(self.category, DEFAULT_RGBA)
        geoms = []
        for i, part in enumerate(self.parts):
            geom = body.add_geom()
            geom.name = f"{name_prefix}_geom{i}"
            geom.pos = part.pos * scale
            geom.quat = part.quat
            if part.kind == "mesh":
                if mesh_names is None:
                    (name, vertices), = self.mesh_assets(scale, name_prefix, parts=[i])
                    add_mesh_asset(spec, name, vertices)
                else:
                    name = mesh_names[sum(p.kind == "mesh" for p in self.parts[:i])]
                geom.type = mujoco.mjtGeom.mjGEOM_MESH
                geom.meshname = name
            else:
                geom.type = {
                    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
                    "box": mujoco.mjtGeom.mjGEOM_BOX,
                    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
                }[part.kind]
                size = np.zeros(3)
                size[: len(part.size)] = part.size
                geom.size = size * scale
            geom.density = density
            geom.group = COLLIDER_GROUP
            geom.contype = 0
            geom.conaffinity = 0
            geom.rgba = rgba
            geoms.append(geom)
        return geoms

    def mesh_assets(self, scale: float = 1.0, name_prefix: str = "object", parts=None) -> list[tuple[str, np.ndarray]]:
        """The mesh assets :meth:`add_to_body` adds: ``(name, scaled vertices)`` per mesh part.

        Args:
          scale: uniform scale.
          name_prefix: mesh name prefix (meshes are ``<prefix>_mesh<i>``, i the part index).
          parts: part indices to consider (default: all).

        Returns:
          ``[(name, (V, 3) vertices)]`` in part order.
        """
        scale = _check_scale(scale)
        idx = range(len(self.parts)) if parts is None else parts
        return [(f"{name_prefix}_mesh{i}", self.parts[i].vertices * scale) for i in idx if self.parts[i].kind == "mesh"]

    # -- meshes and samples ------------------------------------------------------------------

    def trimesh(self, scale: float = 1.0) -> _trimesh.Trimesh:
        """All parts as one triangle mesh (parts concatenated, overlaps not removed).

        Args:
          scale: uniform scale.

        Returns:
          A ``trimesh.Trimesh`` in the object frame.
        """
        scale = _check_scale(scale)
        meshes = []
        for part in self.parts:
            m = part.local_trimesh()
            tf = np.eye(4)
            tf[:3, :3] = part.rotation
            tf[:3, 3] = part.pos
            m.apply_transform(tf)
            meshes.append(m)
        mesh = _trimesh.util.concatenate(meshes)
        mesh.apply_scale(scale)
        return mesh

    def bounds(self, scale: float = 1.0) -> np.ndarray:
        """Axis-aligned bounds (2, 3) of the exact collider geometry in the object frame.

        Args:
          scale: uniform scale.

        Returns:
          (2, 3) ``[min, max]`` corners, m.
        """
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for part in self.parts:
            rot = part.rotation
            if part.kind == "mesh":
                pts = part.vertices @ rot.T + part.pos
                plo, phi = pts.min(0), pts.max(0)
            elif part.kind == "sphere":
                plo, phi = part.pos - part.size[0], part.pos + part.size[0]
            elif part.kind == "box":
                ext = np.abs(rot) @ np.asarray(part.size[:3])
                plo, phi = part.pos - ext, part.pos + ext
            else:  # capsule: segment extent plus the radius
                ext = np.abs(rot[:, 2]) * part.size[1] + part.size[0]
                plo, phi = part.pos - ext, part.pos + ext
            lo, hi = np.minimum(lo, plo), np.maximum(hi, phi)
        return np.stack([lo, hi]) * _check_scale(scale)

    def extent(self, scale: float = 1.0) -> float:
        """Largest edge of the collider bounding box (compare with ``nominal_size``).

        Args:
          scale: uniform scale.

        Returns:
          The edge length, m.
        """
        b = self.bounds(scale)
        return float((b[1] - b[0]).max())

    def surface_samples(self, n: int, rng: np.random.Generator, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """``n`` area-weighted points (n, 3) on the outer surface and outward unit normals.

        Each part is sampled in proportion to its area; samples lying inside another part
        (hidden surface of the union) are dropped and resampled.

        Args:
          n: number of samples.
          rng: the generator.
          scale: uniform scale.

        Returns:
          ``(points (n, 3), normals (n, 3))`` in the object frame.

        Raises:
          AssetError: the outer surface cannot be sampled (every part hidden inside others).
        """
        scale = _check_scale(scale)
        if n <= 0:
            return np.zeros((0, 3)), np.zeros((0, 3))
        areas = np.array([p.area() for p in self.parts])
        out_p, out_n, have = [], [], 0
        for _ in range(100):
            need = n - have
            if need <= 0:
                break
            batch = max(2 * need, 64)
            counts = rng.multinomial(batch, areas / areas.sum())
            for i, (part, c) in enumerate(zip(self.parts, counts)):
                if c == 0:
                    continue
                lp, ln = part.sample_local(int(c), rng)
                rot = part.rotation
                pts, nrm = lp @ rot.T + part.pos, ln @ rot.T
                if len(self.parts) > 1:
                    others = [q.signed_distance(pts) for j, q in enumerate(self.parts) if j != i]
                    visible = np.min(others, axis=0) > -1e-9
                    pts, nrm = pts[visible], nrm[visible]
                out_p.append(pts)
                out_n.append(nrm)
                have += len(pts)
        pts, nrm = np.concatenate(out_p)[:n], np.concatenate(out_n)[:n]
        if len(pts) < n:
            raise AssetError(f"object '{self.id}': could not sample its outer surface; are all parts hidden inside others?")
        perm = rng.permutation(n)  # mix parts so any prefix is a fair sample
        return pts[perm] * scale, nrm[perm] / np.linalg.norm(nrm[perm], axis=1, keepdims=True)

    def signed_distance(self, points: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """Signed distance (N,) of object-frame points (N, 3) to the scaled object (> 0 outside).

        Minimum over parts of each part's distance: analytic for sphere/box/capsule, the
        half-space maximum for convex meshes.

        Args:
          points: (N, 3) object-frame points (scaled frame).
          scale: uniform scale.

        Returns:
          (N,) distances, m (:func:`dexfactory.scene.geometry.local_signed_distance` per part).
        """
        scale = _check_scale(scale)
        pts = np.asarray(points, dtype=float).reshape(-1, 3) / scale
        return np.min([p.signed_distance(pts) for p in self.parts], axis=0) * scale

    def parts_arrays(self, scale: float = 1.0, max_parts: int | None = None, max_planes: int | None = None) -> dict[str, np.ndarray]:
        """Fixed-shape padded arrays of the scaled parts (the kernel's layout, for JAX ports).

        Args:
          scale: uniform object scale.
          max_parts: P, pad to this many parts (default: the part count).
          max_planes: F, pad to this many planes (default: the largest plane count).

        Returns:
          :func:`dexfactory.scene.geometry.pad_parts` of the parts (its docstring gives the
          layout and the distance it encodes).
        """
        return pad_parts(self.parts, _check_scale(scale), max_parts, max_planes, name=self.id)


# ---------------------------------------------------------------------------------------------
# YAML schema
# ---------------------------------------------------------------------------------------------

_SIZE_LEN = {"sphere": 1, "box": 3, "capsule": 2, "cylinder": 2, "ellipsoid": 3}


class PartConfig(pydantic.BaseModel):
    """One part as written in an object-set YAML (see the module docstring)."""

    model_config = pydantic.ConfigDict(extra="forbid")
    kind: Literal["sphere", "box", "capsule", "cylinder", "ellipsoid", "mesh"]
    size: list[pydantic.PositiveFloat] | None = None
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    segments: int | None = pydantic.Field(default=None, ge=3, le=MAX_HULL_VERTICES // 2)
    rings: int | None = pydantic.Field(default=None, ge=1, le=MAX_HULL_VERTICES // 3)
    vertices: list[tuple[float, float, float]] | None = None
    file: str | None = None

    @pydantic.model_validator(mode="after")
    def _check_shape(self):
        if self.kind == "mesh":
            if (self.vertices is None) == (self.file is None):
                raise ValueError("a mesh part needs exactly one of 'vertices' or 'file'")
            if self.size is not None:
                raise ValueError("a mesh part takes no 'size' (give 'vertices' or 'file')")
        else:
            want = _SIZE_LEN[self.kind]
            if self.size is None or len(self.size) != want:
                raise ValueError(f"a {self.kind} part needs 'size' with {want} positive numbers")
            if self.vertices is not None or self.file is not None:
                raise ValueError(f"'vertices'/'file' are only for mesh parts, not {self.kind}")
        if self.segments is not None and self.kind not in ("cylinder", "ellipsoid"):
            raise ValueError("'segments' is only for cylinder and ellipsoid parts")
        if self.rings is not None and self.kind != "ellipsoid":
            raise ValueError("'rings' is only for ellipsoid parts")
        if self.kind == "ellipsoid":
            n = (self.segments or ELLIPSOID_SEGMENTS) * (self.rings or ELLIPSOID_RINGS) + 2
            if n > MAX_HULL_VERTICES:
                raise ValueError(f"segments * rings + 2 = {n} vertices, more than {MAX_HULL_VERTICES}")
        if np.linalg.norm(self.quat) < 1e-9:
            raise ValueError("'quat' must be a non-zero quaternion (w, x, y, z)")
        return self


class ObjectConfig(pydantic.BaseModel):
    """One object of an object set."""

    model_config = pydantic.ConfigDict(extra="forbid")
    id: str = pydantic.Field(pattern=r"^[A-Za-z0-9_\-]+$")
    category: str
    nominal_size: pydantic.PositiveFloat
    mass: pydantic.PositiveFloat
    rgba: tuple[float, float, float, float] | None = None
    description: str = ""
    parts: list[PartConfig] = pydantic.Field(min_length=1)


class ObjectSetConfig(pydantic.BaseModel):
    """Top level of ``scenes/objects/<set>.yaml``; objects are validated one by one."""

    model_config = pydantic.ConfigDict(extra="forbid")
    name: str | None = None
    description: str = ""
    objects: list[dict] = pydantic.Field(min_length=1)


def add_mesh_asset(spec: mujoco.MjSpec, name: str, vertices: np.ndarray) -> None:
    """Add a convex mesh asset (its hull, at most ``MAX_HULL_VERTICES`` vertices) to ``spec``.

    Args:
      spec: the ``mujoco.MjSpec`` being built.
      name: the mesh name.
      vertices: (V, 3) vertices, already scaled.
    """
    mesh = spec.add_mesh()
    mesh.name = name
    mesh.uservert = np.asarray(vertices, dtype=float).ravel().tolist()
    mesh.maxhullvert = MAX_HULL_VERTICES


def _build_part(cfg: PartConfig, base_dir: Path, where: str, field: str) -> Part:
    """Turn one validated part into a :class:`Part`; ``where``/``field`` locate it in messages."""
    quat = np.asarray(cfg.quat, dtype=float)
    quat = quat / np.linalg.norm(quat)
    pos = np.asarray(cfg.pos, dtype=float)
    if cfg.kind in ("sphere", "box", "capsule"):
        return Part(cfg.kind, np.asarray(cfg.size, dtype=float), pos, quat)
    if cfg.kind == "cylinder":
        verts = cylinder_vertices(cfg.size[0], cfg.size[1], cfg.segments or DEFAULT_CYLINDER_SEGMENTS)
    elif cfg.kind == "ellipsoid":
        verts = ellipsoid_vertices(cfg.size, cfg.segments or ELLIPSOID_SEGMENTS, cfg.rings or ELLIPSOID_RINGS)
    elif cfg.vertices is not None:
        verts = np.asarray(cfg.vertices, dtype=float)
        if len(verts) > MAX_HULL_VERTICES:
            raise ConfigError(f"{where}: field '{field}.vertices': {len(verts)} vertices, at most {MAX_HULL_VERTICES}; give fewer points or use 'file'")
    else:
        from dexfactory.scene.meshes import hull_vertices_from_file  # lazy: meshes imports this module

        try:
            verts = hull_vertices_from_file(base_dir / cfg.file)
        except AssetError as exc:
            raise AssetError(f"{where}: field '{field}.file': {exc}") from exc
    try:
        hull = ConvexHull(np.asarray(verts, dtype=float))
    except (QhullError, ValueError) as exc:
        raise ConfigError(f"{where}: field '{field}': the mesh vertices span no volume (flat or too few points); fix the part") from exc
    verts = verts[hull.vertices]  # keep hull vertices only, so the part is exactly what MuJoCo collides
    return Part("mesh", np.zeros(0), pos, quat, verts)


def _build_object(raw: dict, index: int, path: Path) -> ObjectAsset:
    label = raw.get("id", f"#{index}") if isinstance(raw, dict) else f"#{index}"
    try:
        cfg = ObjectConfig.model_validate(raw)
    except pydantic.ValidationError as exc:
        raise ConfigError(format_validation_error(f"{path}: object '{label}'", exc)) from exc
    where = f"{path}: object '{cfg.id}'"
    parts = tuple(_build_part(p, path.parent, where, f"parts.{i}") for i, p in enumerate(cfg.parts))
    return ObjectAsset(cfg.id, cfg.category, float(cfg.nominal_size), float(cfg.mass), parts, cfg.rgba)


@functools.lru_cache(maxsize=32)
def _load_cached(path: Path, mtime_ns: int) -> tuple[ObjectAsset, ...]:
    data = read_yaml(path)
    try:
        top = ObjectSetConfig.model_validate(data)
    except pydantic.ValidationError as exc:
        raise ConfigError(format_validation_error(str(path), exc)) from exc
    objects = tuple(_build_object(raw, i, path) for i, raw in enumerate(top.objects))
    seen = set()
    for obj in objects:
        if obj.id in seen:
            raise ConfigError(f"{path}: object id '{obj.id}' appears twice; ids must be unique")
        seen.add(obj.id)
    return objects


def load_object_set(name_or_path: str | Path = "household") -> list[ObjectAsset]:
    """Load an object set by name (``scenes/objects/<name>.yaml``) or from a YAML path.

    Args:
      name_or_path: a shipped set's name or a YAML path.

    Returns:
      The set's :class:`ObjectAsset` list (cached per file and mtime).

    Raises:
      UnknownNameError: no such set; ConfigError: invalid YAML (file, object and field named).
    """
    path = resources.resolve("scenes", name_or_path, subdir="objects")
    if path.is_dir():
        raise ConfigError(f"{path}: is a directory; pass an object-set YAML file")
    return list(_load_cached(path, path.stat().st_mtime_ns))


def list_object_sets() -> list[str]:
    """Names of the object sets shipped in ``scenes/objects/``.

    Returns:
      Sorted set names.
    """
    base = resources.tree("scenes") / "objects"
    return sorted(p.stem for p in base.glob("*.yaml"))


def get_object(object_id: str, set: str | Path = "household") -> ObjectAsset:  # noqa: A002 (API name)
    """One object of a set by id; :class:`UnknownNameError` lists the known ids.

    Args:
      object_id: the object's id.
      set: the object set's name or path.

    Returns:
      The :class:`ObjectAsset`.

    Raises:
      UnknownNameError: no such id in the set.
    """
    objects = load_object_set(set)
    for obj in objects:
        if obj.id == object_id:
            return obj
    raise UnknownNameError(
        f"unknown object {object_id!r} in object set {str(set)!r}; known: {', '.join(o.id for o in objects)}"
    )


def object_from_dict(raw: dict, source: str | Path = "<object>", index: int = 0) -> ObjectAsset:
    """Validate and build one object written as an object-set YAML entry (a dict).

    Args:
      raw: the object's mapping (``id``, ``category``, ``nominal_size``, ``mass``, ``parts`` ...).
      source: the file it belongs to (messages name it; ``file:`` mesh parts resolve beside it).
      index: its position in the set (names it in messages when it has no id).

    Returns:
      The :class:`ObjectAsset`, exactly as :func:`load_object_set` would build it.

    Raises:
      ConfigError: a field is invalid (object and field named).
    """
    return _build_object(raw, index, Path(source))


def write_object_set(path: str | Path, objects: list[dict], name: str | None = None, description: str = "",
                     header: str = "") -> Path:
    """Write an object-set YAML that :func:`load_object_set` reads (``objects`` as YAML entries).

    Leaf lists (sizes, positions, vertices) are written inline, one object after another.

    Args:
      path: the YAML file to write (its directory must exist).
      objects: the objects' mappings, in set order.
      name: the set's name (default: the file stem).
      description: one line saying what the set holds.
      header: comment lines put at the top of the file (without ``#``).

    Returns:
      ``path``.
    """
    path = Path(path)
    top = {"name": name or path.stem, "description": description, "objects": objects}
    comment = "".join(f"# {line}".rstrip() + "\n" for line in header.splitlines())
    path.write_text(comment + yaml.dump(top, Dumper=SafeDumper, sort_keys=False, default_flow_style=None, width=160))
    return path
