"""Object library: household set loads, compiles in MuJoCo with the right mass and size, its
signed distance agrees with its surface samples, objects rest correctly under real physics,
and user meshes import (or fail with a clear AssetError)."""

from __future__ import annotations

import importlib.util

import mujoco
import numpy as np
import pytest

from dexfactory.errors import AssetError, ConfigError, UnknownNameError
from dexfactory.scene.objects import (
    KIND_CODES,
    ObjectAsset,
    get_object,
    list_object_sets,
    load_object_set,
    quat_to_mat,
)

HOUSEHOLD = load_object_set("household")
IDS = [o.id for o in HOUSEHOLD]


def free_body_model(obj: ObjectAsset, scale: float = 1.0, mass: float | None = None, plane: bool = False, z0: float = 0.0):
    """A tiny world: the object on a free joint (optionally above a ground plane with a pair)."""
    spec = mujoco.MjSpec()
    spec.option.timestep = 0.002
    if plane:
        ground = spec.worldbody.add_geom()
        ground.name = "ground"
        ground.type = mujoco.mjtGeom.mjGEOM_PLANE
        ground.size = [1.0, 1.0, 0.1]
        ground.contype = 0
        ground.conaffinity = 0
    body = spec.worldbody.add_body()
    body.name = "object"
    body.pos = [0.0, 0.0, z0]
    body.add_freejoint()
    geoms = obj.add_to_body(spec, body, scale=scale, mass=mass)
    if plane:
        for g in geoms:
            spec.add_pair(geomname1="ground", geomname2=g.name)
    return spec.compile(), geoms


def test_household_covers_required_objects():
    assert "household" in list_object_sets()
    assert len(HOUSEHOLD) >= 16
    assert len(set(IDS)) == len(IDS)
    categories = {o.category for o in HOUSEHOLD}
    assert len(categories) >= 8
    assert {"can", "bottle", "mug", "ball", "box", "plate", "pen", "egg", "tool"} <= categories
    assert sum(o.category == "can" for o in HOUSEHOLD) >= 2
    # compounds really are compounds
    for oid in ("water_bottle", "mug", "screwdriver"):
        assert len(get_object(oid).parts) >= 2
    # small precision objects at their real sizes
    assert get_object("marble").parts[0].size[0] == pytest.approx(0.008)
    coin = get_object("coin")
    assert coin.bounds()[1, 0] * 2 == pytest.approx(0.024)
    assert coin.bounds()[1, 2] * 2 == pytest.approx(0.002)
    assert get_object("cube_2cm").extent() == pytest.approx(0.02)


@pytest.mark.parametrize("oid", IDS)
def test_object_compiles_with_mass_size_and_small_hulls(oid):
    obj = get_object(oid)
    assert obj.mass > 0 and obj.nominal_size > 0
    for part in obj.parts:
        assert part.kind in KIND_CODES  # cylinders/ellipsoids became meshes
        if part.kind == "mesh":
            assert 4 <= len(part.vertices) <= 64
    model, geoms = free_body_model(obj)
    body = model.body("object").id
    assert model.body_mass[body] == pytest.approx(obj.mass, rel=0.01)
    assert np.all(model.mesh_vertnum <= 64)
    gid = [model.geom(g.name).id for g in geoms]
    assert np.all(model.geom_group[gid] == 3)
    assert np.all(model.geom_contype[gid] == 0) and np.all(model.geom_conaffinity[gid] == 0)
    assert set(model.geom_type[gid]) <= {int(mujoco.mjtGeom.mjGEOM_SPHERE), int(mujoco.mjtGeom.mjGEOM_BOX),
                                         int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_MESH)}
    assert abs(obj.extent() - obj.nominal_size) <= 0.2 * obj.nominal_size
    # a different mass is honoured too
    model2, _ = free_body_model(obj, mass=0.1, scale=0.9)
    assert model2.body_mass[body] == pytest.approx(0.1, rel=0.01)


@pytest.mark.parametrize("oid", IDS)
def test_signed_distance_matches_surface_samples(oid):
    obj = get_object(oid)
    rng = np.random.default_rng(0)
    pts, nrm = obj.surface_samples(400, rng)
    assert pts.shape == (400, 3) and nrm.shape == (400, 3)
    assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0)
    assert np.abs(obj.signed_distance(pts)).max() < 1e-6
    out = obj.signed_distance(pts + 0.01 * nrm)
    assert np.all(out <= 0.01 + 1e-9)  # never farther than the point we moved away from
    if len(obj.parts) == 1:  # convex: exactly 1 cm out along the normal
        assert np.allclose(out, 0.01, atol=1e-6)
    else:  # compounds: concave corners may bring another part closer, never inside
        assert np.all(out > 0)
        assert np.median(out) == pytest.approx(0.01, abs=1e-6)
    inside = obj.signed_distance(pts - 0.5e-3 * nrm)
    assert np.mean(inside < 0) > 0.95
    # the centre of mass MuJoCo computes lies inside the object
    model, _ = free_body_model(obj)
    com = model.body_ipos[model.body("object").id]
    assert obj.signed_distance(com[None])[0] < 0


def test_samples_avoid_hidden_surfaces_and_are_reproducible():
    bottle = get_object("water_bottle")
    p1, _ = bottle.surface_samples(300, np.random.default_rng(3))
    p2, _ = bottle.surface_samples(300, np.random.default_rng(3))
    assert np.array_equal(p1, p2)
    for part in bottle.parts:  # no sample strictly inside any part
        assert part.signed_distance(p1).min() > -1e-9


@pytest.mark.parametrize("oid", ["mug", "soda_can", "egg", "pen"])
def test_scale_scales_geometry(oid):
    obj = get_object(oid)
    ext = obj.bounds(1.0)[1] - obj.bounds(1.0)[0]
    ext12 = obj.bounds(1.2)[1] - obj.bounds(1.2)[0]
    assert np.allclose(ext12, 1.2 * ext)
    assert np.allclose(obj.trimesh(1.2).extents, 1.2 * obj.trimesh(1.0).extents)
    pts, _ = obj.surface_samples(200, np.random.default_rng(1), scale=1.2)
    assert np.abs(obj.signed_distance(pts, scale=1.2)).max() < 1e-6
    assert np.abs(obj.signed_distance(pts, scale=1.0)).max() > 1e-3
    # compiled geometry scales too
    m1, _ = free_body_model(obj, scale=1.0)
    m2, _ = free_body_model(obj, scale=1.2)
    assert np.allclose(m2.geom_rbound, 1.2 * m1.geom_rbound, rtol=1e-6)


def sdf_from_arrays(arr: dict, points: np.ndarray) -> np.ndarray:
    """Reference implementation of the documented parts_arrays layout (what a JAX port does)."""
    d = np.full(len(points), np.inf)
    for k, valid, size, pos, quat, planes in zip(arr["kind"], arr["valid"], arr["size"], arr["pos"], arr["quat"], arr["planes"]):
        if not valid:
            continue
        x = (points - pos) @ quat_to_mat(quat)
        if k == 0:
            dk = np.linalg.norm(x, axis=1) - size[0]
        elif k == 1:
            q = np.abs(x) - size
            dk = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(1), 0)
        elif k == 2:
            q = x.copy()
            q[:, 2] -= np.clip(x[:, 2], -size[1], size[1])
            dk = np.linalg.norm(q, axis=1) - size[0]
        else:
            dk = (x @ planes[:, :3].T - planes[:, 3]).max(1)
        d = np.minimum(d, dk)
    return d


@pytest.mark.parametrize("oid", ["mug", "water_bottle", "cube_5cm", "marble", "screwdriver"])
def test_parts_arrays_layout_reproduces_signed_distance(oid):
    obj = get_object(oid)
    arr = obj.parts_arrays(scale=1.1, max_parts=6, max_planes=160)
    assert arr["kind"].shape == (6,) and arr["planes"].shape == (6, 160, 4) and arr["vertices"].shape == (6, 64, 3)
    assert arr["valid"].sum() == len(obj.parts)
    pts = np.random.default_rng(2).uniform(-0.15, 0.15, size=(500, 3))
    assert np.allclose(sdf_from_arrays(arr, pts), obj.signed_distance(pts, scale=1.1), atol=1e-12)
    with pytest.raises(ValueError):
        obj.parts_arrays(max_parts=len(obj.parts) - 1 if len(obj.parts) > 1 else 0)


def settle(model, steps: int) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return data


def test_ball_dropped_on_plane_rests_at_its_radius():
    ball = get_object("tennis_ball")
    model, _ = free_body_model(ball, plane=True, z0=0.2)
    data = settle(model, 1000)  # 2 s
    r = ball.parts[0].size[0]
    assert data.qpos[2] == pytest.approx(r, abs=1e-3)
    assert np.linalg.norm(data.qvel) < 1e-2


@pytest.mark.parametrize("oid,rest_z", [("soda_can", 0.061), ("coin", 0.001), ("cube_2cm", 0.01), ("marble", 0.008), ("plate", 0.009)])
def test_objects_dropped_flat_rest_on_plane(oid, rest_z):
    """Mesh (cylinder hull), box and sphere colliders all stop on the ground at their half-height."""
    model, _ = free_body_model(get_object(oid), plane=True, z0=rest_z + 0.03)
    data = settle(model, 750)
    assert data.qpos[2] == pytest.approx(rest_z, abs=5e-4)  # MuJoCo soft contact sinks ~0.1-0.4 mm
    assert np.linalg.norm(data.qvel[:3]) < 2e-2


def test_all_objects_collide_with_hand_colliders_in_mjx():
    """MJX (JAX impl) accepts every object geom against planes, spheres, capsules and boxes."""
    mjx = pytest.importorskip("mujoco.mjx")
    spec = mujoco.MjSpec()
    probes = []
    for i, (kind, size) in enumerate(
        [(mujoco.mjtGeom.mjGEOM_PLANE, [1, 1, 0.1]), (mujoco.mjtGeom.mjGEOM_SPHERE, [0.01, 0, 0]),
         (mujoco.mjtGeom.mjGEOM_CAPSULE, [0.01, 0.02, 0]), (mujoco.mjtGeom.mjGEOM_BOX, [0.01, 0.01, 0.01])]
    ):
        g = spec.worldbody.add_geom()
        g.name, g.type, g.size, g.contype, g.conaffinity = f"probe{i}", kind, size, 0, 0
        probes.append(g.name)
    for k, obj in enumerate(HOUSEHOLD):
        body = spec.worldbody.add_body()
        body.pos = [0.3 * k, 0.0, 0.5]
        body.add_freejoint()
        for g in obj.add_to_body(spec, body, name_prefix=obj.id):
            for probe in probes:
                spec.add_pair(geomname1=probe, geomname2=g.name)
    model = spec.compile()
    mjx.put_model(model)  # raises NotImplementedError for e.g. cylinder-box pairs


@pytest.mark.mjx
def test_can_stands_on_plane_in_mjx():
    """The cylinder-as-hull really collides under MJX-JAX (about 7 s of JIT on a 2-core CPU)."""
    jax = pytest.importorskip("jax")
    mjx = pytest.importorskip("mujoco.mjx")
    model, _ = free_body_model(get_object("soda_can"), plane=True, z0=0.1)
    mx = mjx.put_model(model)

    def rollout(d):
        d, _ = jax.lax.scan(lambda d, _: (mjx.step(mx, d), None), d, None, length=400)
        return d

    final = jax.jit(rollout)(mjx.make_data(mx))
    assert float(final.qpos[2]) == pytest.approx(0.061, abs=1.5e-3)


def test_unknown_object_lists_known_ids():
    with pytest.raises(UnknownNameError, match="soda_can"):
        get_object("teapot")
    with pytest.raises(UnknownNameError):
        load_object_set("no_such_set")


def test_bad_yaml_names_file_object_and_field(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(
        "objects:\n"
        "  - {id: ok_ball, category: ball, nominal_size: 0.05, mass: 0.1, parts: [{kind: sphere, size: [0.025]}]}\n"
        "  - {id: broken_box, category: box, nominal_size: 0.05, mass: 0.1, parts: [{kind: box, size: [0.02, 0.02]}]}\n"
    )
    with pytest.raises(ConfigError) as exc:
        load_object_set(path)
    msg = str(exc.value)
    assert "bad.yaml" in msg and "broken_box" in msg and "parts.0" in msg
    path.write_text("objects:\n  - {id: no_mass, category: box, nominal_size: 0.05, parts: [{kind: sphere, size: [0.02]}]}\n")
    with pytest.raises(ConfigError, match="no_mass.*mass"):
        load_object_set(path)
    path.write_text(
        "objects:\n"
        "  - {id: flat, category: box, nominal_size: 0.05, mass: 0.1,"
        " parts: [{kind: mesh, vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]}]}\n"
    )
    with pytest.raises(ConfigError, match="flat.*parts.0"):
        load_object_set(path)


def test_custom_set_from_path_with_mesh_vertices(tmp_path):
    path = tmp_path / "mine.yaml"
    corners = [[x, y, z] for x in (-0.02, 0.02) for y in (-0.01, 0.01) for z in (-0.03, 0.03)]
    path.write_text(
        "objects:\n"
        f"  - {{id: wedge, category: box, nominal_size: 0.06, mass: 0.2, parts: [{{kind: mesh, vertices: {corners}}}]}}\n"
    )
    (obj,) = load_object_set(path)
    assert obj.parts[0].kind == "mesh" and len(obj.parts[0].vertices) == 8
    assert obj.parts[0].volume() == pytest.approx(0.04 * 0.02 * 0.06)
    assert obj.signed_distance(np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0]])) == pytest.approx([-0.01, 0.01])
    model, _ = free_body_model(obj)
    assert model.body_mass[1] == pytest.approx(0.2, rel=1e-6)


# ---------------------------------------------------------------------------------------------
# user meshes
# ---------------------------------------------------------------------------------------------

from dexfactory.scene.meshes import import_mesh, reduce_hull_vertices  # noqa: E402

HAVE_COACD = importlib.util.find_spec("coacd") is not None


@pytest.fixture
def box_obj(tmp_path):
    import trimesh

    path = tmp_path / "block.obj"
    trimesh.creation.box(extents=(0.06, 0.04, 0.02)).export(path)
    return path


def test_import_box_obj_as_hull(box_obj):
    obj = import_mesh(box_obj, mass=0.25)
    assert obj.id == "block" and obj.category == "user"
    (part,) = obj.parts
    assert part.kind == "mesh" and len(part.vertices) == 8
    assert part.volume() == pytest.approx(0.06 * 0.04 * 0.02)
    assert obj.nominal_size == pytest.approx(0.06)
    assert obj.signed_distance(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.02]])) == pytest.approx([-0.01, 0.01])
    model, _ = free_body_model(obj)
    assert model.body_mass[1] == pytest.approx(0.25, rel=1e-6)
    scaled = import_mesh(box_obj, scale=10.0, object_id="big")
    assert scaled.id == "big" and scaled.extent() == pytest.approx(0.6)


def test_dense_mesh_is_reduced_to_64_vertices(tmp_path):
    import trimesh

    path = tmp_path / "ball.glb"
    trimesh.creation.icosphere(subdivisions=4, radius=0.04).export(path)  # 2562 vertices
    obj = import_mesh(path)
    verts = obj.parts[0].vertices
    assert len(verts) == 64
    assert np.allclose(np.abs(verts).max(axis=0), 0.04, atol=1e-9)  # bounding box kept
    assert obj.parts[0].volume() > 0.85 * 4 / 3 * np.pi * 0.04**3
    model, _ = free_body_model(obj)
    assert model.mesh_vertnum[0] == 64
    small = reduce_hull_vertices(verts, 20)
    assert len(small) == 20


@pytest.mark.skipif(not HAVE_COACD, reason="coacd not installed (pip install coacd)")
def test_coacd_decomposes_a_ring_into_convex_pieces(tmp_path):
    import trimesh

    path = tmp_path / "ring.stl"
    trimesh.creation.annulus(r_min=0.02, r_max=0.04, height=0.03, sections=32).export(path)
    ring = import_mesh(path, method="coacd", mass=0.2)
    assert len(ring.parts) >= 3
    assert all(len(p.vertices) <= 64 for p in ring.parts)
    # the hole stays a hole with CoACD, but is filled by the single hull
    assert ring.signed_distance(np.zeros((1, 3)))[0] > 0.01
    assert import_mesh(path, method="hull").signed_distance(np.zeros((1, 3)))[0] < 0
    model, _ = free_body_model(ring)
    assert model.body_mass[1] == pytest.approx(0.2, rel=0.01)
    pts, _ = ring.surface_samples(300, np.random.default_rng(0))
    assert np.abs(ring.signed_distance(pts)).max() < 1e-6


@pytest.mark.skipif(not HAVE_COACD, reason="coacd not installed (pip install coacd)")
def test_coacd_on_box(box_obj):
    obj = import_mesh(box_obj, method="coacd")
    assert sum(p.volume() for p in obj.parts) == pytest.approx(0.06 * 0.04 * 0.02, rel=0.05)


def test_bad_meshes_raise_asset_error_naming_the_file(tmp_path):
    import trimesh

    open_box = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    open_box.update_faces(np.arange(len(open_box.faces)) != 0)  # drop one triangle: a hole
    holey = tmp_path / "holey.stl"
    open_box.export(holey)
    with pytest.raises(AssetError, match=r"holey\.stl.*not watertight.*Close Holes"):
        import_mesh(holey)
    assert len(import_mesh(holey, require_watertight=False).parts[0].vertices) == 8  # the hull closes it

    empty = tmp_path / "empty.obj"
    empty.write_text("")
    with pytest.raises(AssetError, match=r"empty\.obj"):
        import_mesh(empty)
    with pytest.raises(AssetError, match=r"missing\.obj.*not found"):
        import_mesh(tmp_path / "missing.obj")
    junk = tmp_path / "junk.stl"
    junk.write_text("this is not an STL file")
    with pytest.raises(AssetError, match=r"junk\.stl"):
        import_mesh(junk)
    wrong = tmp_path / "model.xyz"
    wrong.write_text("1 2 3\n")
    with pytest.raises(AssetError, match=r"model\.xyz.*unsupported"):
        import_mesh(wrong)
    flat = tmp_path / "flat.obj"
    trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 1]], process=False).export(flat)
    with pytest.raises(AssetError, match=r"flat\.obj.*degenerate"):
        import_mesh(flat)
    with pytest.raises(AssetError, match="method"):
        import_mesh(tmp_path / "missing.obj", method="vhacd")


def test_yaml_mesh_part_from_file(tmp_path, box_obj):
    path = tmp_path / "set.yaml"
    path.write_text(
        "objects:\n"
        "  - {id: block, category: box, nominal_size: 0.06, mass: 0.1, parts: [{kind: mesh, file: block.obj}]}\n"
    )
    (obj,) = load_object_set(path)
    assert len(obj.parts[0].vertices) == 8 and obj.extent() == pytest.approx(0.06)


def test_coacd_missing_gives_install_hint(box_obj, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "coacd", None)  # makes `import coacd` raise ImportError
    with pytest.raises(AssetError, match=r"block\.obj.*pip install coacd"):
        import_mesh(box_obj, method="coacd")
