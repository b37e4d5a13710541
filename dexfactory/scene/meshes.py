"""Import user meshes (OBJ/STL/GLB/PLY via trimesh) as :class:`ObjectAsset`s of convex parts.

``method="hull"`` uses the convex hull of the whole mesh (fast, fine for convex-ish objects);
``method="coacd"`` decomposes it into convex pieces with CoACD (``pip install coacd``), for
mugs, tools and other concave shapes. Every hull is reduced to at most ``max_hull_vertices``
(default 64, the MJX-friendly limit) so the collider MuJoCo builds is the same polytope the
signed distance and surface samples use.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError

from dexfactory.errors import AssetError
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
            "(or 'pip install dexfactory[coacd]'), or use method='hull'"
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
