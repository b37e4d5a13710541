"""Import user meshes (OBJ/STL/GLB/PLY via trimesh) as :class:`ObjectAsset`s of convex parts.

``method="hull"`` uses the convex hull of the whole mesh (fast, fine for convex-ish objects);
``method="coacd"`` decomposes it into convex pieces with CoACD (``pip install coacd``), for
mugs, tools and other concave shapes. Every hull is reduced to at most ``max_hull_vertices``
(default 64, the MJX-friendly limit) so the collider MuJoCo builds is the same polytope the
signed distance and surface samples use.

:func:`import_folder` (``dexfactory objects import``) turns a folder of such files into an object
set: units stated, CoACD parts, a report of every rejected file and why.
"""

from __future__ import annotations

import importlib.util
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError

from dexfactory.errors import AssetError, ConfigError
from dexfactory.scene.families import MAX_EXTENT, MAX_SMALLEST_EXTENT, MIN_EXTENT
from dexfactory.scene.geometry import MAX_HULL_VERTICES
from dexfactory.scene.objects import ObjectAsset, Part

SUPPORTED_SUFFIXES = (".obj", ".stl", ".glb", ".gltf", ".ply", ".off")
_MIN_VOLUME = 1e-12  # m^3 (a 0.1 mm cube): below this a hull is degenerate
_IDENTITY_QUAT = np.array([1.0, 0.0, 0.0, 0.0])


def reduce_hull_vertices(points: np.ndarray, max_vertices: int = MAX_HULL_VERTICES) -> np.ndarray:
    """Vertices (<= ``max_vertices``) of a convex polytope approximating the hull of ``points``.

    Keeps the hull vertices; if there are too many, picks a subset by farthest-point sampling
    seeded with the six axis-extreme vertices (so the bounding box is kept exactly). Every
    picked point is a hull vertex, so the result is inscribed in the true hull. Why not a
    library: trimesh has no vertex-limited hull simplification, and qhull's own cap (``TA``,
    what MuJoCo's ``maxhullvert`` does) keeps less of the volume (docs/architecture.md).

    Args:
      points: (N, 3) points.
      max_vertices: the most vertices kept.

    Returns:
      (V, 3) hull vertices, V <= ``max_vertices``.
    """
    if max_vertices < 4:
        raise ValueError(f"max_vertices must be at least 4, got {max_vertices}")
    pts = np.asarray(points, dtype=float)
    hull_pts = pts[ConvexHull(pts).vertices]
    if len(hull_pts) <= max_vertices:
        return hull_pts
    chosen = sorted({int(i) for axis in range(3) for i in (hull_pts[:, axis].argmin(), hull_pts[:, axis].argmax())})
    dist = np.linalg.norm(hull_pts[:, None, :] - hull_pts[None, chosen, :], axis=2).min(axis=1)
    while len(chosen) < max_vertices:
        i = int(dist.argmax())
        chosen.append(i)
        dist = np.minimum(dist, np.linalg.norm(hull_pts - hull_pts[i], axis=1))
    return hull_pts[chosen]


def load_mesh(path: str | Path, require_watertight: bool = True) -> trimesh.Trimesh:
    """Read a mesh file as one triangle mesh; :class:`AssetError` naming the file if unusable.

    Args:
      path: a mesh file trimesh reads (OBJ, STL, PLY, GLB ...).
      require_watertight: reject meshes with holes.

    Returns:
      A ``trimesh.Trimesh``.

    Raises:
      AssetError: unreadable, empty, or not watertight when required.
    """
    path = Path(path).expanduser()
    if not path.is_file():
        raise AssetError(f"{path}: mesh file not found; check the path")
    if path.suffix.lower() not in SUPPORTED_SUFFIXES:
        raise AssetError(f"{path}: unsupported mesh format '{path.suffix}'; use one of {', '.join(SUPPORTED_SUFFIXES)}")
    try:
        mesh = trimesh.load(path, force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for bad files
        raise AssetError(f"{path}: cannot read as a {path.suffix[1:].upper()} mesh ({exc}); re-export it from your CAD/3D tool") from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise AssetError(f"{path}: the file holds no triangles (empty or not a valid {path.suffix[1:].upper()} file); re-export it with faces")
    mesh.merge_vertices()
    mesh.remove_unreferenced_vertices()
    if require_watertight and not mesh.is_watertight:
        raise AssetError(
            f"{path}: the mesh is not watertight (it has holes or non-manifold edges), so its volume "
            "and inside are undefined; close the holes (MeshLab 'Close Holes', Blender 3D-Print "
            "Toolbox, or trimesh mesh.fill_holes()) and re-export, or with method='hull' pass "
            "require_watertight=False to use its convex hull"
        )
    return mesh


def _convex_part(points: np.ndarray, max_vertices: int, source: Path) -> Part:
    try:
        verts = reduce_hull_vertices(points, max_vertices)
        volume = ConvexHull(verts).volume
    except (QhullError, ValueError) as exc:
        raise AssetError(f"{source}: the mesh is degenerate (flat or a line, zero volume); it cannot be a solid object") from exc
    if volume < _MIN_VOLUME:
        raise AssetError(f"{source}: the mesh is degenerate (volume {volume:.3g} m^3); check its units or use scale=")
    return Part("mesh", np.zeros(0), np.zeros(3), _IDENTITY_QUAT.copy(), verts)


def hull_vertices_from_file(path: str | Path, max_vertices: int = MAX_HULL_VERTICES) -> np.ndarray:
    """Convex-hull vertices (<= ``max_vertices``) of a mesh file, for ``kind: mesh`` YAML parts.

    Args:
      path: the mesh file.
      max_vertices: the most vertices kept.

    Returns:
      (V, 3) vertices in the file's frame and units.

    Raises:
      AssetError: the file is unusable or its hull is flat.
    """
    mesh = load_mesh(path, require_watertight=False)
    return _convex_part(mesh.vertices, max_vertices, Path(path)).vertices


def _coacd_pieces(mesh: trimesh.Trimesh, threshold: float, max_parts: int | None, source: Path) -> list[np.ndarray]:
    try:
        import coacd
    except ImportError as exc:
        raise AssetError(
            f"{source}: method='coacd' needs the CoACD package; install it with 'pip install coacd' "
            "(or 'pip install dexfactory[objects]'), or use method='hull'"
        ) from exc
    coacd.set_log_level("error")
    pieces = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32)),
        threshold=threshold,
        max_convex_hull=-1 if max_parts is None else int(max_parts),
        seed=0,
    )
    return [np.asarray(v, dtype=float) for v, _ in pieces]


def import_mesh(
    path: str | Path,
    method: str = "hull",
    object_id: str | None = None,
    category: str = "user",
    mass: float = 0.1,
    max_hull_vertices: int = MAX_HULL_VERTICES,
    scale: float = 1.0,
    *,
    center: bool = True,
    require_watertight: bool = True,
    coacd_threshold: float = 0.05,
    max_parts: int | None = None,
) -> ObjectAsset:
    """Turn a mesh file into an :class:`ObjectAsset` of convex parts (<= ``max_hull_vertices`` each).

    ``scale`` converts the file's units to metres (0.001 for millimetres). With ``center`` the
    object frame is put at the centre of the mesh's bounding box. ``coacd_threshold`` is CoACD's
    concavity tolerance (smaller: more, tighter pieces); ``max_parts`` caps the piece count.

    Args:
      path: the mesh file.
      method: ``"hull"`` (one convex part) or ``"coacd"`` (convex decomposition).
      object_id: the object's id (default: the file stem).
      category: the object category.
      mass: kg.
      max_hull_vertices: the most vertices per part.
      scale: file units to metres.
      center: put the object frame at the bounding-box centre.
      require_watertight: reject meshes with holes.
      coacd_threshold: CoACD's concavity tolerance.
      max_parts: the most CoACD pieces (None: no cap).

    Returns:
      The :class:`ObjectAsset`.

    Raises:
      AssetError: unknown method, unusable file, or no usable pieces.
    """
    source = Path(path).expanduser()
    if method not in ("hull", "coacd"):
        raise AssetError(f"{source}: unknown mesh import method {method!r}; use 'hull' or 'coacd'")
    if not (np.isfinite(scale) and scale > 0):
        raise AssetError(f"{source}: scale must be a positive number, got {scale}")
    if not mass > 0:
        raise AssetError(f"{source}: mass must be positive, got {mass}")
    mesh = load_mesh(source, require_watertight=require_watertight)
    mesh.apply_scale(scale)
    if center:
        mesh.apply_translation(-mesh.bounds.mean(axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):  # trimesh divides by a zero volume
        volume = abs(mesh.volume) if mesh.is_watertight else np.inf
    if volume < _MIN_VOLUME:
        raise AssetError(f"{source}: the mesh is degenerate (zero volume); it cannot be a solid object")
    if method == "hull":
        parts = [_convex_part(mesh.vertices, max_hull_vertices, source)]
    else:
        parts = []
        for verts in _coacd_pieces(mesh, coacd_threshold, max_parts, source):
            try:
                parts.append(_convex_part(verts, max_hull_vertices, source))
            except AssetError:
                continue  # CoACD occasionally emits a sliver piece; it carries no volume
        if not parts:
            raise AssetError(f"{source}: CoACD returned no usable convex pieces; try method='hull' or a larger coacd_threshold")
    oid = object_id or re.sub(r"[^A-Za-z0-9_\-]+", "_", source.stem) or "mesh"
    extent = float((mesh.bounds[1] - mesh.bounds[0]).max())
    return ObjectAsset(oid, category, extent, float(mass), tuple(parts))


# ---------------------------------------------------------------------------------------------
# A folder of user meshes -> an object set (``dexfactory objects import``)
# ---------------------------------------------------------------------------------------------

UNITS = {"mm": 0.001, "cm": 0.01, "m": 1.0}
DEFAULT_DENSITY = 500.0  # kg/m^3 (wood, filled plastic) for the mass of an imported mesh
DEFAULT_MAX_PARTS = 16  # convex parts per imported object (stage 1 pads every object to the set's most)


@dataclass
class FolderImport:
    """What :func:`import_folder` made of a folder.

    Attributes:
      source: the folder.
      units: the unit its files are in (``mm``, ``cm``, ``m``).
      objects: object-set entries (mappings) of the imported meshes, one per file, sorted by path.
      imported: per imported file: ``file``, ``id``, ``parts``, ``vertices`` (of all parts),
        ``source_vertices``, ``size_mm`` (bounding box), ``mass_kg``.
      rejected: per rejected file: ``file``, ``reason`` (a code: ``unsupported``, ``empty``,
        ``unreadable``, ``not_solid``, ``too_small``, ``too_big``, ``too_many_parts``,
        ``decomposition_failed``) and ``message`` (what is wrong and how to fix it).
    """

    source: Path
    units: str
    objects: list[dict] = field(default_factory=list)
    imported: list[dict] = field(default_factory=list)
    rejected: list[dict] = field(default_factory=list)

    def report(self) -> dict:
        """Returns: the JSON report (``report.json``)."""
        return {"source": str(self.source), "units": self.units, "imported": self.imported, "rejected": self.rejected}

    def report_markdown(self) -> str:
        """Returns: the Markdown report (``report.md``): imported objects, then rejected files and why."""
        lines = [f"# Mesh import of `{self.source}` ({self.units})", "",
                 f"{len(self.imported)} imported, {len(self.rejected)} rejected.", ""]
        if self.imported:
            lines += ["## Imported", "", "| file | id | parts | vertices | size (mm) | mass (kg) |", "|---|---|---|---|---|---|"]
            lines += [f"| {r['file']} | {r['id']} | {r['parts']} | {r['vertices']} (of {r['source_vertices']}) | "
                      f"{' x '.join(f'{s:.0f}' for s in r['size_mm'])} | {r['mass_kg']:.3f} |" for r in self.imported]
            lines.append("")
        if self.rejected:
            lines += ["## Rejected", "", "| file | reason | detail |", "|---|---|---|"]
            lines += [f"| {r['file']} | {r['reason']} | {r['message'].replace('|', '/')} |" for r in self.rejected]
            lines.append("")
        return "\n".join(lines)


class _Rejected(Exception):
    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason


def _part_entry(part: Part) -> dict:
    return {"kind": "mesh", "vertices": np.round(part.vertices, 6).tolist()}


def _import_one(path: Path, scale: float, category: str, density: float, max_parts: int,
                coacd_threshold: float) -> tuple[ObjectAsset, trimesh.Trimesh]:
    if path.suffix.lower() not in SUPPORTED_SUFFIXES:
        raise _Rejected("unsupported", f"not a mesh format dexfactory reads; use one of {', '.join(SUPPORTED_SUFFIXES)}")
    if path.stat().st_size == 0:
        raise _Rejected("empty", "the file is empty (0 bytes); re-export it")
    try:
        mesh = load_mesh(path, require_watertight=False)
    except AssetError as exc:
        raise _Rejected("unreadable", str(exc)) from None
    if not mesh.is_watertight:
        raise _Rejected("not_solid", "the mesh is not watertight (holes or non-manifold edges), so it has no inside; "
                                     "close the holes and re-export")
    mesh.apply_scale(scale)
    edges = mesh.bounds[1] - mesh.bounds[0]
    size = " x ".join(f"{1000 * e:.1f}" for e in edges) + " mm"
    if edges.max() < MIN_EXTENT:
        raise _Rejected("too_small", f"{size}: smaller than {1000 * MIN_EXTENT:.0f} mm for a hand; check --units")
    if edges.max() > MAX_EXTENT:
        raise _Rejected("too_big", f"{size}: longer than {1000 * MAX_EXTENT:.0f} mm for a hand; check --units")
    if edges.min() > MAX_SMALLEST_EXTENT:
        raise _Rejected("too_big", f"{size}: no side thinner than {1000 * MAX_SMALLEST_EXTENT:.0f} mm for a hand to span")
    with np.errstate(invalid="ignore", divide="ignore"):
        volume = abs(float(mesh.volume))
    try:
        obj = import_mesh(path, method="coacd", category=category, mass=max(density * volume, 1e-6), scale=scale,
                          coacd_threshold=coacd_threshold, max_parts=max_parts)
    except AssetError as exc:
        raise _Rejected("decomposition_failed", str(exc)) from None
    if len(obj.parts) > max_parts:
        raise _Rejected("too_many_parts", f"CoACD made {len(obj.parts)} convex parts, more than {max_parts}; "
                                          "simplify the mesh or raise --max-parts")
    return obj, mesh


def import_folder(folder: str | Path, units: str, category: str = "user", *, density: float = DEFAULT_DENSITY,
                  max_parts: int = DEFAULT_MAX_PARTS, coacd_threshold: float = 0.05,
                  on_file: Callable[[Path], None] | None = None) -> FolderImport:
    """Import every mesh file under ``folder`` (recursively, sorted) as an object of convex parts.

    Each file is scaled from ``units`` to metres, centred at its bounding-box centre and split
    into convex parts with CoACD (:func:`import_mesh`, ``method="coacd"``); its mass is
    ``density`` times the mesh volume. A file that cannot become a graspable solid is rejected
    with a reason and the rest go on.

    Args:
      folder: the folder of OBJ/STL/GLB/PLY files.
      units: ``mm``, ``cm`` or ``m``: the unit the files are in.
      category: every object's category.
      density: kg/m^3.
      max_parts: the most convex parts per object (CoACD merges down to it).
      coacd_threshold: CoACD's concavity tolerance (smaller: more, tighter parts).
      on_file: called with each file before it is imported (progress).

    Returns:
      The :class:`FolderImport` (objects, imported and rejected rows).

    Raises:
      ConfigError: the folder is missing or holds no files, bad units, density or max_parts.
    """
    folder = Path(folder).expanduser()
    if units not in UNITS:
        raise ConfigError(f"--units {units!r}: give the unit the mesh files are in: {', '.join(UNITS)}")
    if not folder.is_dir():
        raise ConfigError(f"{folder}: not a directory; pass a folder of mesh files (OBJ/STL/GLB/PLY)")
    if not (np.isfinite(density) and density > 0):
        raise ConfigError(f"--density {density}: give a positive density in kg/m^3 (e.g. {DEFAULT_DENSITY:g})")
    if max_parts < 1:
        raise ConfigError(f"--max-parts {max_parts}: allow at least one convex part")
    if not re.fullmatch(r"[A-Za-z0-9_\-]+", category):
        raise ConfigError(f"--category {category!r}: use letters, digits, '_' and '-' only")
    if importlib.util.find_spec("coacd") is None:
        raise ConfigError("objects import splits meshes into convex parts with CoACD; install it with "
                          "'pip install coacd' (or 'pip install dexfactory[objects]')")
    files = sorted(p for p in folder.rglob("*") if p.is_file() and not any(s.startswith(".") for s in p.relative_to(folder).parts))
    if not files:
        raise ConfigError(f"{folder}: holds no files; put the mesh files (OBJ/STL/GLB/PLY) there")
    result = FolderImport(folder, units)
    seen: set[str] = set()
    for path in files:
        rel = str(path.relative_to(folder))
        if on_file:
            on_file(path)
        try:
            obj, mesh = _import_one(path, UNITS[units], category, density, max_parts, coacd_threshold)
        except _Rejected as rej:
            result.rejected.append({"file": rel, "reason": rej.reason, "message": str(rej)})
            continue
        oid, k = obj.id, 2
        while oid in seen:  # cup.obj and cup.stl
            oid, k = f"{obj.id}_{k}", k + 1
        seen.add(oid)
        lo, hi = obj.bounds()
        result.objects.append({
            "id": oid, "category": category, "description": f"Imported from {rel} ({units}).",
            "nominal_size": round(obj.nominal_size, 6), "mass": round(obj.mass, 6),
            "parts": [_part_entry(p) for p in obj.parts]})
        result.imported.append({"file": rel, "id": oid, "parts": len(obj.parts),
                                "vertices": int(sum(len(p.vertices) for p in obj.parts)),
                                "source_vertices": int(len(mesh.vertices)),
                                "size_mm": [round(1000 * float(e), 1) for e in hi - lo], "mass_kg": round(obj.mass, 6)})
    return result
