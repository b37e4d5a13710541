"""Grasp templates: one YAML per (hand, Feix type) in ``scenes/templates/<hand>/``.

A template is a hand pose that realises one grasp type — joint angles ``q`` (``hand.yaml``
order) — plus the contacts that define it: for each, the hand body, a point on that body's
collider surface and the normal pointing from the hand into the object, all in the hand root
frame at ``q``. ``required_groups`` are the contact groups (finger names from ``hand.yaml`` and
``"palm"``) that must touch the object for a grasp of this type to count. Grown templates
(validated grasps fed back) carry ``generation >= 1``.

File layout (``scenes/templates/allegro/03_medium_wrap.yaml``)::

    hand: allegro
    feix_id: 3
    name: Medium Wrap
    generation: 0
    q: [0.0, 0.9, ...]                     # hand.yaml joint order
    contacts:
      - {body: ff_distal, point: [x, y, z], normal: [nx, ny, nz]}
    required_groups: [index, middle, ring, thumb, palm]
    source: "scenes/templates/make_templates.py: cylinder r=0.030"   # provenance, free text
    reference_object: {kind: capsule, size: [...], pos: [...], quat: [...]}   # optional

:func:`load_templates` checks every file against the hand: contact bodies must be hand bodies,
each contact point within 3 mm of that body's collider surface at ``q``, the joints inside the
hand's limits, the Feix id known and the name matching it, and no collider more than 3 mm inside
the template's reference object, and the quality gate (:func:`template_gate`) passed, for the
shipped templates as for a hand's own. :func:`template_arrays` turns a list of templates into the
padded arrays stage 1 (:mod:`dexfactory.synth.align`) consumes.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Sequence

import mujoco
import numpy as np
import pydantic
import yaml

from dexfactory import resources, taxonomy
from dexfactory.errors import ConfigError, DexfactoryError, UnknownNameError
from dexfactory.scene.frames import quat_to_mat
from dexfactory.scene.geometry import local_signed_distance
from dexfactory.yamlconfig import format_validation_error, read_yaml

CONTACT_TOLERANCE = 3e-3   # m: a contact point must lie this close to its body's collider surface
TEMPLATE_SUBDIR = "templates"  # a hand's own templates: this directory beside its hand.yaml
LIMIT_TOLERANCE = 1e-6     # rad: joint values this far outside a limit still count as inside
COLLIDER_GROUP = 3


GATE_FIX = ("put the contacts on the distal pads (a hand-written template), or change the type's spec "
            "(template_specs.yaml beside the hand.yaml) and regenerate (dexfactory templates make)")


_PRIMITIVE_NAMES = {int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere", int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
                    int(mujoco.mjtGeom.mjGEOM_BOX): "box"}
_PRIMITIVES = ("sphere", "capsule", "box")


class Contact(pydantic.BaseModel):
    """One template contact, hand root frame; ``normal`` points from the hand into the object."""

    model_config = pydantic.ConfigDict(extra="forbid")
    body: str
    point: tuple[float, float, float]
    normal: tuple[float, float, float]

    @pydantic.field_validator("point")
    @classmethod
    def _finite(cls, v):
        if not np.all(np.isfinite(v)):  # a NaN point would pass every distance check below
            raise ValueError("point must be three finite numbers (m)")
        return v

    @pydantic.field_validator("normal")
    @classmethod
    def _unit(cls, v):
        n = np.asarray(v, dtype=float)
        norm = float(np.linalg.norm(n))
        if not np.isfinite(norm) or norm < 1e-6:
            raise ValueError("normal must be a non-zero vector")
        return tuple(float(x) for x in n / norm)


class ReferenceObject(pydantic.BaseModel):
    """The primitive a generated template was shaped around (provenance; MuJoCo size convention)."""

    model_config = pydantic.ConfigDict(extra="forbid")
    kind: str
    size: list[float]
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @pydantic.model_validator(mode="after")
    def _shape(self):
        want = {"sphere": 1, "capsule": 2, "box": 3}.get(self.kind)
        if want is None:
            raise ValueError(f"kind {self.kind!r}: use sphere, capsule or box")
        size = np.asarray(self.size, dtype=float)
        if size.size != want or not np.all(np.isfinite(size)) or np.any(size <= 0):
            raise ValueError(f"a {self.kind} takes 'size' with {want} positive numbers, got {self.size}")
        if not (np.all(np.isfinite(self.pos)) and np.all(np.isfinite(self.quat)) and np.linalg.norm(self.quat) > 1e-6):
            raise ValueError("'pos' must be finite and 'quat' a non-zero quaternion (w, x, y, z)")
        return self

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance (> 0 outside) of hand-root-frame points (N, 3) to the primitive."""
        if self.kind not in _PRIMITIVES:
            raise ConfigError(f"reference_object.kind {self.kind!r}: use sphere, capsule or box")
        local = (np.asarray(points, dtype=np.float64) - self.pos) @ quat_to_mat(np.asarray(self.quat))
        return local_signed_distance(self.kind, np.asarray(self.size, dtype=np.float64), local)


class Template(pydantic.BaseModel):
    """A grasp template (see the module docstring)."""

    model_config = pydantic.ConfigDict(extra="forbid")
    hand: str
    feix_id: int
    name: str
    generation: int = pydantic.Field(0, ge=0)
    q: list[float]
    contacts: list[Contact] = pydantic.Field(min_length=1)
    required_groups: list[str] = pydantic.Field(default_factory=list)
    source: str | None = None
    reference_object: ReferenceObject | None = None

    @property
    def grasp_type(self) -> taxonomy.GraspType:
        return taxonomy.grasp_type(self.feix_id)

    @property
    def slug(self) -> str:
        return self.grasp_type.slug

    def contact_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(points (K, 3), normals (K, 3))`` in the hand root frame."""
        return (np.array([c.point for c in self.contacts], dtype=np.float64),
                np.array([c.normal for c in self.contacts], dtype=np.float64))


def template_id(template: Template) -> str:
    """Stable id ``<hand>/<slug>/g<generation>-<hash8>`` (hash of q and contacts).

    Args:
      template: the template.

    Returns:
      The id (stored in the record's ``template_id`` column).
    """
    payload = json.dumps({"q": [round(x, 6) for x in template.q],
                          "c": [[c.body, [round(x, 6) for x in c.point]] for c in template.contacts]},
                         sort_keys=True)
    digest = hashlib.sha1(payload.encode()).hexdigest()[:8]
    return f"{template.hand}/{template.slug}/g{template.generation}-{digest}"


def template_dir(hand_name: str) -> Path:
    """``scenes/templates/<hand>/``."""
    return resources.tree("scenes") / "templates" / hand_name


def is_shipped_hand(hand) -> bool:
    """Whether ``hand`` is one of the hands in the package's ``scenes/hands/`` (not a copy elsewhere)."""
    shipped = resources.tree("scenes") / "hands" / hand.name
    return Path(hand.root).resolve() == shipped.resolve()


def hand_template_dir(hand, directory: str | Path | None = None) -> Path:
    """Where a hand's templates are: ``directory`` if given, else ``scenes/templates/<hand>/`` for a
    shipped hand and ``templates/`` beside the ``hand.yaml`` of any other hand.

    Args:
      hand: the hand (``scene.load_hand``).
      directory: an explicit template directory (``--templates DIR``), or None.

    Returns:
      The directory (it may not exist yet: ``dexfactory templates make`` writes it).
    """
    if directory is not None:
        return Path(directory).expanduser().resolve()
    return (template_dir(hand.name) if is_shipped_hand(hand) else Path(hand.root) / TEMPLATE_SUBDIR).resolve()


def file_name(template: Template) -> str:
    """``<feix_id>_<name>.yaml`` for generation 0, ``..._g<gen>_<hash8>.yaml`` for grown ones."""
    if template.generation == 0:
        return f"{template.slug}.yaml"
    return f"{template.slug}_g{template.generation}_{template_id(template)[-8:]}.yaml"


# ------------------------------------------------------------------------------------------
# Hand geometry at a pose
# ------------------------------------------------------------------------------------------


class HandGeometry:
    """Forward kinematics of a hand's collider geoms (group 3) at given joint angles."""

    def __init__(self, hand):
        self.hand = hand
        self.model = hand.model()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.body_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(m.nbody)]
        self.colliders = [g for g in range(m.ngeom) if m.geom_group[g] == COLLIDER_GROUP]
        self.qpos_adr = np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)]
                                  for j in hand.joint_names])

    def set_q(self, q: np.ndarray) -> None:
        self.data.qpos[:] = 0.0
        self.data.qpos[self.qpos_adr] = np.asarray(q, dtype=np.float64)
        mujoco.mj_kinematics(self.model, self.data)

    def body_geoms(self, body: str) -> list[int]:
        bid = self.body_names.index(body)
        return [g for g in self.colliders if self.model.geom_bodyid[g] == bid]

    def geom_distance(self, geom: int, points: np.ndarray) -> np.ndarray:
        """Signed distance of root-frame points (N, 3) to one collider geom at the current q."""
        m, d = self.model, self.data
        local = (np.asarray(points) - d.geom_xpos[geom]) @ d.geom_xmat[geom].reshape(3, 3)
        kind = m.geom_type[geom]
        if int(kind) not in _PRIMITIVE_NAMES:
            raise ConfigError(f"hand {self.hand.name!r}: collider geom {geom} has type {kind}; "
                              "templates support sphere/capsule/box colliders")
        return local_signed_distance(_PRIMITIVE_NAMES[int(kind)], m.geom_size[geom], local)

    def body_distance(self, body: str, points: np.ndarray) -> np.ndarray:
        geoms = self.body_geoms(body)
        return np.min([self.geom_distance(g, points) for g in geoms], axis=0)

    def surface_points(self, per_geom: int = 26, with_geoms: bool = False):
        """Sample points (H, 3) on every collider surface at the current q (fixed pattern); with
        ``with_geoms`` also the collider geom of each point (H,)."""
        m, d = self.model, self.data
        out, geoms = [], []
        for g in self.colliders:
            size = m.geom_size[g]
            kind = m.geom_type[g]
            if kind == mujoco.mjtGeom.mjGEOM_BOX:
                # corners, edge midpoints and face centres: the 26 non-zero points of {-1,0,1}^3
                grid = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                                 if (i, j, k) != (0, 0, 0)], dtype=float)
                local = grid * size
            elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
                ring = np.stack([np.cos(ang), np.sin(ang), np.zeros(8)], -1) * size[0]
                rings = [ring + [0, 0, z] for z in (-size[1], 0.0, size[1])]
                local = np.concatenate(rings + [np.array([[0, 0, size[1] + size[0]], [0, 0, -size[1] - size[0]]])])
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                v = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                              if (i, j, k) != (0, 0, 0)], dtype=float)
                local = v / np.linalg.norm(v, axis=1, keepdims=True) * size[0]
            else:
                continue
            out.append(local @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g])
            geoms.append(np.full(len(local), g))
        return (np.concatenate(out), np.concatenate(geoms)) if with_geoms else np.concatenate(out)


# ------------------------------------------------------------------------------------------
# Loading, checking, saving
# ------------------------------------------------------------------------------------------


def pad_normal(geometry: HandGeometry, finger: str) -> np.ndarray:
    """Outward normal of a finger's fingertip pad at the geometry's current q (root frame): from
    the distal collider's axis (a capsule) or centre to the finger's tip site, as the template
    generator reads it (the tip site sits on the pad, off the axis: ``dexfactory hands check``).

    Args:
      geometry: the hand's :class:`HandGeometry`, posed with ``set_q``.
      finger: a finger of the hand.

    Returns:
      (3,) unit vector.
    """
    m, d = geometry.model, geometry.data
    cfg = geometry.hand.config.fingers[finger]
    site = d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, cfg.tip_site)]
    geoms = geometry.body_geoms(cfg.contact_bodies[-1])
    caps = [g for g in geoms if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE]
    g = (caps or geoms)[0]
    c = d.geom_xpos[g]
    if caps:
        axis = d.geom_xmat[g].reshape(3, 3)[:, 2]
        c = c + axis * np.dot(site - c, axis)
    n = site - c
    return n / max(float(np.linalg.norm(n)), 1e-12)


def template_gate(template: Template, hand, geometry: HandGeometry | None = None) -> list[str]:
    """What makes a template unfit for its grasp type: the quality gate of ``dexfactory templates
    make`` and of every template a job loads.

    - Every group in ``required_groups`` must be touched by a contact (a power template whose
      named fingers do not touch the object is not that grasp).
    - A precision template must hold the object between fingertip pads: the thumb (when the hand
      has one) and at least one other finger each touch with a contact on their distal body's pad
      side (the contact normal, hand into object, within 90 degrees of the pad normal). Other
      fingers may touch elsewhere in support.

    Args:
      template: the template (checked against the hand by :func:`check_template` first).
      hand: the hand.
      geometry: the hand's :class:`HandGeometry`, reused across calls (None: built here).

    Returns:
      One line per problem, naming the type and the finger (empty: the template passes).
    """
    gt = taxonomy.grasp_type(template.feix_id)
    label = f"type {gt.id} {gt.name}"
    groups = hand.contact_groups()
    group_of = {b: g for g, bodies in groups.items() for b in bodies}
    touching: dict[str, list] = {}
    for c in template.contacts:
        touching.setdefault(group_of.get(c.body, ""), []).append(c)
    problems = []
    untouched = [g for g in template.required_groups if g not in touching]
    if untouched:
        problems.append(f"{label}: required_groups names {', '.join(untouched)}, but no contact lies on "
                        f"{'that group' if len(untouched) == 1 else 'those groups'}' bodies; a grasp of this type "
                        "needs them touching: add their contacts or drop them from required_groups")
    if gt.category != "precision":
        return problems
    geo = geometry or HandGeometry(hand)
    geo.set_q(np.asarray(template.q, dtype=np.float64))
    off_pad = {}
    pads = []
    for finger, cfg in hand.config.fingers.items():
        contacts = touching.get(finger, [])
        if not contacts:
            continue
        normal = pad_normal(geo, finger)
        distal = cfg.contact_bodies[-1]
        on_pad = [c for c in contacts if c.body == distal and float(np.dot(c.normal, normal)) > 0.0]
        if on_pad:
            pads.append(finger)
        else:
            where = sorted({c.body for c in contacts})
            back = distal in where
            off_pad[finger] = (f"{finger} touches the back of {distal}, not its pad" if back and len(where) == 1 else
                               f"{finger} touches with {', '.join(where)}, not its fingertip pad ({distal})")
    thumb = "thumb" in hand.config.fingers
    others = [f for f in pads if f != "thumb"]
    if thumb and "thumb" not in pads:
        problems.append(f"{label}: a precision template holds the object between fingertip pads, but "
                        + (off_pad.get("thumb") or "the thumb does not touch")
                        + f"; {GATE_FIX}")
    if len(others) < (1 if thumb else 2):
        finger_lines = [line for f, line in off_pad.items() if f != "thumb"] or ["no finger but the thumb touches"]
        problems.append(f"{label}: a precision template holds the object between fingertip pads, but no finger "
                        f"{'besides the thumb ' if thumb else ''}touches with one: " + "; ".join(finger_lines)
                        + f"; {GATE_FIX}")
    return problems


def check_template(template: Template, hand, source: str, geometry: HandGeometry | None = None,
                   gate: bool = True) -> None:
    """Raise :class:`ConfigError` (naming ``source`` and the field) if ``template`` is unusable.

    Args:
      template: the template.
      hand: the hand it is for.
      source: what to name in the error (its file).
      geometry: the hand's :class:`HandGeometry`, reused across calls (None: built here).
      gate: also apply the quality gate (:func:`template_gate`); False only where the caller
        applies it itself (``templates make`` names each problem of a rejected template).

    Raises:
      ConfigError: wrong hand, Feix id or name, q of the wrong length or outside the limits, an
        unknown contact group or body, a contact off the collider surface, a reference object
        the hand reaches into, a template the quality gate rejects.
    """
    if template.hand != hand.name:
        raise ConfigError(f"{source}: field 'hand' is {template.hand!r} but the template is loaded for "
                          f"hand {hand.name!r}; move it to scenes/templates/{template.hand}/ or fix the field")
    try:
        gt = taxonomy.grasp_type(template.feix_id)
    except UnknownNameError as exc:
        raise ConfigError(f"{source}: field 'feix_id': {exc}") from exc
    if template.name.strip().lower() not in (gt.name.lower(), gt.slug):
        raise ConfigError(f"{source}: field 'name' is {template.name!r} but Feix id {gt.id} is "
                          f"{gt.name!r}; fix the name or the id")
    q = np.asarray(template.q, dtype=np.float64)
    if q.shape == (hand.dof,) and not np.all(np.isfinite(q)):  # NaN compares false with every limit
        raise ConfigError(f"{source}: field 'q' holds non-finite values; give {hand.dof} joint angles (rad)")
    if q.shape != (hand.dof,):
        raise ConfigError(f"{source}: field 'q' has {q.size} values; hand {hand.name!r} has {hand.dof} "
                          f"joints ({', '.join(hand.joint_names)})")
    bad = np.flatnonzero((q < hand.lower - LIMIT_TOLERANCE) | (q > hand.upper + LIMIT_TOLERANCE))
    if bad.size:
        j = int(bad[0])
        raise ConfigError(f"{source}: field 'q.{j}' ({hand.joint_names[j]}) = {q[j]:.4f} is outside the "
                          f"joint limits [{hand.lower[j]:.4f}, {hand.upper[j]:.4f}]; clamp it")
    groups = hand.contact_groups()
    for g in template.required_groups:
        if g not in groups:
            raise ConfigError(f"{source}: field 'required_groups': {g!r} is not a contact group of hand "
                              f"{hand.name!r}; use {', '.join(groups)}")
    geo = geometry or HandGeometry(hand)
    geo.set_q(q)
    for i, c in enumerate(template.contacts):
        if c.body not in geo.body_names or not geo.body_geoms(c.body):
            raise ConfigError(f"{source}: field 'contacts.{i}.body': {c.body!r} is not a hand body with a "
                              f"collider; bodies: {', '.join(b for b in geo.body_names if geo.body_geoms(b))}")
        dist = float(geo.body_distance(c.body, np.asarray([c.point]))[0])
        if abs(dist) > CONTACT_TOLERANCE:
            raise ConfigError(f"{source}: field 'contacts.{i}.point' is {dist * 1e3:.1f} mm from the collider "
                              f"surface of body {c.body!r} at q (tolerance {CONTACT_TOLERANCE * 1e3:.0f} mm); "
                              "regenerate the template (dexfactory templates make) or fix the point")
    if template.reference_object is not None:
        # A hand that reaches into the object it was shaped around can only penetrate the
        # objects stage 1 fits it to (Allegro's first large-diameter wrap sank its thumb base
        # 9 mm into its cylinder, and no candidate of its type ever passed stage 1).
        points, point_geoms = geo.surface_points(with_geoms=True)
        depth = -template.reference_object.signed_distance(points)
        worst = int(np.argmax(depth))
        if depth[worst] > CONTACT_TOLERANCE:
            body = geo.body_names[geo.model.geom_bodyid[point_geoms[worst]]]
            raise ConfigError(f"{source}: field 'reference_object': body {body!r} reaches "
                              f"{depth[worst] * 1e3:.1f} mm inside the reference {template.reference_object.kind} "
                              f"at q (tolerance {CONTACT_TOLERANCE * 1e3:.0f} mm); move the primitive or the "
                              "hand in the type's spec (template_specs.yaml beside the hand.yaml, or "
                              "dexfactory/synth/make_templates.py) and regenerate (dexfactory templates make)")
    if gate:
        problems = template_gate(template, hand, geo)
        if problems:
            raise ConfigError(f"{source}: " + f"\n{source}: ".join(problems))


def read_template(path: str | Path) -> Template:
    """Parse one template YAML (schema only, no hand checks).

    Args:
      path: the YAML file.

    Returns:
      The :class:`Template`.

    Raises:
      ConfigError: the YAML does not match the schema (the message names file and field).
    """
    data = read_yaml(path)
    try:
        return Template.model_validate(data)
    except pydantic.ValidationError as exc:
        raise ConfigError(format_validation_error(str(path), exc)) from exc


def template_paths(hand_name: str, directory: str | Path | None = None) -> list[Path]:
    """Returns: the template YAML files of a hand (``directory``, default the shipped one), sorted.

    Raises:
      UnknownNameError: the directory does not exist (the message says how to make it).
    """
    base = Path(directory) if directory is not None else template_dir(hand_name)
    if not base.is_dir():
        raise UnknownNameError(f"no template directory {base} for hand {hand_name!r}: make its templates with "
                               f"`dexfactory templates make HAND` (HAND its directory or hand.yaml; it writes "
                               f"{TEMPLATE_SUBDIR}/ beside the hand.yaml) or pass --templates DIR; shipped hands "
                               f"with templates: {', '.join(sorted(p.name for p in (resources.tree('scenes') / 'templates').iterdir() if p.is_dir()))}")
    return sorted(base.glob("*.yaml"))


def load_templates(hand, types: str | Sequence[int | str] = "all", *, directory: str | Path | None = None,
                   generations: int | None = None) -> list[Template]:
    """Load and check the templates of ``hand`` (a ``Hand``), filtered by grasp ``types``.

    Every file is checked against the hand and the quality gate (:func:`template_gate`); a
    template that fails either is an error, shipped with the package or not.

    Args:
      hand: the hand.
      types: ``"all"``, a category (``"power"``...), or ids/names (see ``taxonomy.parse_types``).
      directory: where the YAML files are (default: :func:`hand_template_dir`).
      generations: keep templates with ``generation <= generations`` (None = all).

    Returns:
      The templates, in file order.

    Raises:
      ConfigError: naming the file and field of the first bad template.
    """
    wanted = {t.id for t in taxonomy.parse_types(types)}
    base = hand_template_dir(hand, directory)
    geo = HandGeometry(hand)
    out = []
    for path in template_paths(hand.name, base):
        tpl = read_template(path)
        check_template(tpl, hand, str(path), geo)
        if tpl.feix_id in wanted and (generations is None or tpl.generation <= generations):
            out.append(tpl)
    return out


def save_template(template: Template, hand=None, directory: str | Path | None = None) -> Path:
    """Write ``template`` atomically (temp file + rename); checks it against ``hand`` if given.

    Args:
      template: the template.
      hand: the hand to check it against, or None.
      directory: where to write (default: ``scenes/templates/<hand>/``).

    Returns:
      The written path (:func:`file_name`).
    """
    base = Path(directory) if directory is not None else template_dir(template.hand)
    base.mkdir(parents=True, exist_ok=True)
    path = base / file_name(template)
    if hand is not None:
        check_template(template, hand, str(path))
    data = template.model_dump(mode="json", exclude_none=True)
    data["contacts"] = [{"body": c["body"], "point": [round(x, 6) for x in c["point"]],
                         "normal": [round(x, 6) for x in c["normal"]]} for c in data["contacts"]]
    data["q"] = [round(x, 6) for x in data["q"]]
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120)
    fd, tmp = tempfile.mkstemp(dir=base, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# ------------------------------------------------------------------------------------------
# Arrays for stage 1
# ------------------------------------------------------------------------------------------


def template_arrays(hand, templates: Sequence[Template], per_geom: int = 26):
    """Padded contact arrays, collider sample points and approach axes for stage 1.

    The approach axis is the hand's palm-frame +z (out of the palm) in the root frame.

    Args:
      hand: the hand.
      templates: the templates (at least one).
      per_geom: collider sample points per hand geom.

    Returns:
      ``align.TemplateArrays`` (contacts padded to the most any template has).
    """
    from dexfactory.synth.align import TemplateArrays

    if not templates:
        raise DexfactoryError(f"hand {hand.name!r}: no templates selected; check the 'types' filter")
    geo = HandGeometry(hand)
    K = max(len(t.contacts) for t in templates)
    T = len(templates)
    contacts = np.zeros((T, K, 3))
    normals = np.tile([0.0, 0.0, 1.0], (T, K, 1))
    mask = np.zeros((T, K), bool)
    cols = []
    for i, t in enumerate(templates):
        p, n = t.contact_arrays()
        contacts[i, : len(p)] = p
        normals[i, : len(n)] = n
        mask[i, : len(p)] = True
        contacts[i, len(p):] = p[0]  # padding repeats a real contact (masked out)
        geo.set_q(np.asarray(t.q))
        cols.append(geo.surface_points(per_geom))
    palm_quat = np.asarray(hand.config.palm_frame.quat, dtype=np.float64)
    approach = quat_to_mat(palm_quat)[:, 2]
    return TemplateArrays(contacts=contacts, normals=normals, mask=mask, collider_points=np.stack(cols),
                          approach=np.tile(approach, (T, 1)))
