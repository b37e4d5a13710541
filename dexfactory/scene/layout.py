"""Several (object, scale) scenes as one model: the object's geometry as per-world data.

A GPU engine pays per model (a device copy, a compile per batch size, captured kernel graphs),
so a job over 19 objects at several scales each pays that dozens of times, in batches no bigger
than one object's candidates. Objects whose parts have the same kinds in the same order (a
*layout*: one mesh; a sphere; a mesh and three capsules) differ only in arrays a world may
override: mesh ids, sizes, poses, bounding volumes, masses, inertias. So a
:class:`SceneSet` assembles every member with the same pool of meshes (all members' meshes, in
one order, each member's geoms using its own), which makes the members' models equal except
for those arrays, and keeps the arrays that differ as one row per member
(``member_fields``). An engine then runs any mix of members in one batch on the set's model,
world ``i`` taking member ``params.object_member[i]``'s rows
(:func:`dexfactory.sim.world_fields`); physics are each member's own.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Sequence

import mujoco
import numpy as np

from dexfactory.errors import SimulationError
from dexfactory.scene.assemble import Scene, assemble


def layout_key(obj) -> tuple[str, ...]:
    """The part kinds of ``obj`` in order: objects with the same key can share a :class:`SceneSet`.

    Args:
      obj: an ``ObjectAsset``.

    Returns:
      e.g. ``("mesh", "capsule")``.
    """
    return tuple(p.kind for p in obj.parts)


def _scale_key(scale: float) -> float:
    return round(float(scale), 6)


@dataclass(frozen=True)
class MeshPool:
    """Every member's mesh assets in one order (``assets``) and which are whose (``names``)."""

    assets: tuple[tuple[str, np.ndarray], ...]
    names: dict  # (object id, scale key) -> mesh names of that member's mesh parts

    @classmethod
    def of(cls, members: Sequence[tuple[object, float]]) -> "MeshPool":
        assets, names = [], {}
        for k, (obj, scale) in enumerate(members):
            own = obj.mesh_assets(scale, name_prefix=f"member{k}")
            names[(obj.id, _scale_key(scale))] = tuple(n for n, _ in own)
            assets += own
        return cls(tuple(assets), names)

    def names_of(self, obj, scale: float) -> list[str]:
        """The pool's mesh names for ``obj`` at ``scale`` (its mesh parts, in part order)."""
        return list(self.names[(obj.id, _scale_key(scale))])


# Arrays a world may override (an engine sets them per world: ``SceneSet.member_fields``).
PER_WORLD_FIELDS = frozenset({
    "body_inertia", "body_ipos", "body_iquat", "body_mass", "body_subtreemass", "body_invweight0",
    "dof_invweight0", "geom_aabb", "geom_dataid", "geom_pos", "geom_quat", "geom_rbound", "geom_size",
})
# Arrays that differ between members but do not enter a physics step: colours, the light's
# tracking offset, the mass matrix diagonal at qpos0 (a compile-time constant) and the dof
# lengths that only sleeping uses (off in every scene).
_NOT_PHYSICS = frozenset({"geom_rgba", "light_poscom0", "dof_M0", "dof_length"})
# Fast-path flags (a geom or body frame that coincides with its parent's): where members
# differ, every member takes the general path (0), whose transform by an identity is exact.
_SAMEFRAME = ("geom_sameframe", "body_sameframe")


def _model_arrays(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    out = {}
    for name in dir(model):
        if name.startswith("_"):
            continue
        value = getattr(model, name, None)
        if isinstance(value, np.ndarray):
            out[name] = value
    return out


def _options(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    out = {}
    for name in dir(model.opt):
        if not name.startswith("_"):
            value = getattr(model.opt, name)
            if isinstance(value, (int, float, np.ndarray)):
                out[name] = np.asarray(value)
    return out


def _signature(model: mujoco.MjModel) -> tuple:
    """What members of one set must share, short of their meshes (pooled later)."""
    skip = PER_WORLD_FIELDS | _NOT_PHYSICS | set(_SAMEFRAME)
    arrays = _model_arrays(model)
    return tuple((k, v.shape, v.tobytes()) for k, v in sorted(arrays.items())
                 if k not in skip and not k.startswith(("mesh_", "bvh_", "oct_")))


@dataclass(frozen=True)
class SceneSet(Scene):
    """A :class:`~dexfactory.scene.assemble.Scene` over several (object, scale) members.

    Its own fields are member 0's scene (indices, the model an engine compiles); ``obj`` and
    ``scale`` are member 0's and mean nothing for other worlds.

    Attributes:
      members: each member's own scene (the same model arrays as the set's except
        ``member_fields``); host-side geometry and the cpu engine can use them directly.
      member_fields: model field name -> (M, ...) rows, one per member, for the arrays that
        differ between members (all in ``PER_WORLD_FIELDS``).
      member_ids: (object id, scale key) -> member index.
    """

    members: tuple = ()
    member_fields: dict = field(default_factory=dict)
    member_ids: dict = field(default_factory=dict)

    def member(self, obj, scale: float) -> int:
        """The member index of ``obj`` at ``scale``.

        Args:
          obj: an ``ObjectAsset`` (or its id).
          scale: the object scale.

        Returns:
          The index into ``members``.

        Raises:
          KeyError: not a member.
        """
        oid = getattr(obj, "id", obj)
        key = (oid, _scale_key(scale))
        if key not in self.member_ids:
            raise KeyError(f"object {oid!r} at scale {scale} is not a member of this scene set")
        return self.member_ids[key]


def find_set(sets, obj, scale: float) -> "SceneSet | None":
    """The set among ``sets`` that has ``obj`` at ``scale`` as a member, or None.

    Args:
      sets: scene sets (e.g. :func:`assemble_sets`' result).
      obj: an ``ObjectAsset`` (or its id).
      scale: the object scale.

    Returns:
      That set, or None when no set holds the pair.
    """
    key = (getattr(obj, "id", obj), _scale_key(scale))
    return next((s for s in sets if key in s.member_ids), None)


def assemble_set(hand, members: Sequence[tuple[object, float]], per_world: frozenset = PER_WORLD_FIELDS,
                 **assemble_kw) -> SceneSet:
    """Assemble ``members`` ((object, scale) pairs) as one :class:`SceneSet`.

    Args:
      hand: the ``Hand``.
      members: (ObjectAsset, scale) pairs that can share a model (:func:`assemble_sets` finds
        such groups).
      per_world: the fields members may differ in (default ``PER_WORLD_FIELDS``; an engine's
        ``fixed_model_fields`` come off it).
      **assemble_kw: :func:`~dexfactory.scene.assemble.assemble`'s options (``object_joint``,
        ``table``, ``physics``, ``object_mass``), the same for every member.

    Returns:
      The set; member ``i`` is ``members[i]``.

    Raises:
      SimulationError: the members' models differ in an array that is not a per-world field
        (``PER_WORLD_FIELDS``), or in an option.
    """
    members = [(obj, float(scale)) for obj, scale in members]
    if not members:
        raise SimulationError("a scene set needs at least one member")
    pool = MeshPool.of(members)
    scenes = [assemble(hand, obj, scale=scale, mesh_pool=pool, **assemble_kw) for obj, scale in members]
    base = scenes[0]
    for name in _SAMEFRAME:
        values = np.stack([getattr(s.model, name) for s in scenes])
        general = (values != values[0]).any(axis=0)
        for s in scenes:
            getattr(s.model, name)[general] = 0
    # The statistics (mean inertia, extent) differ by a hair between members and are not
    # per-world fields; the solver scales its tolerance by meaninertia, so every member takes
    # member 0's: a member's own model and the set's then run the same physics.
    for s in scenes[1:]:
        for name in ("meaninertia", "meanmass", "meansize", "extent", "center"):
            setattr(s.model.stat, name, getattr(base.model.stat, name))
    ref, ref_opt = _model_arrays(base.model), _options(base.model)
    differ: set[str] = set()
    for scene, (obj, scale) in zip(scenes[1:], members[1:]):
        arrays = _model_arrays(scene.model)
        for name, value in ref.items():
            other = arrays[name]
            if other.shape != value.shape or (name not in _NOT_PHYSICS and not np.array_equal(other, value)):
                if other.shape != value.shape or name not in per_world:
                    raise SimulationError(f"scene set: {obj.id} at scale {scale} differs from {members[0][0].id} "
                                          f"in model.{name}, which is not a per-world field: not one set")
                differ.add(name)
        for name, value in _options(scene.model).items():
            if not np.array_equal(value, ref_opt[name]):
                raise SimulationError(f"scene set: {obj.id} at scale {scale} has model.opt.{name} = {value}, "
                                      f"{members[0][0].id} {ref_opt[name]}; members must share the options")
    fields = {name: np.stack([getattr(s.model, name) for s in scenes]) for name in sorted(differ)}
    ids = {(obj.id, _scale_key(scale)): i for i, (obj, scale) in enumerate(members)}
    return SceneSet(**{f.name: getattr(base, f.name) for f in dataclasses.fields(Scene)},
                    members=tuple(scenes), member_fields=fields, member_ids=ids)


def assemble_sets(hand, members: Sequence[tuple[object, float]], per_world: frozenset = PER_WORLD_FIELDS,
                  **assemble_kw) -> list[SceneSet]:
    """Group ``members`` into as few :class:`SceneSet` as their models allow, and assemble them.

    Members join one set when their part layout (:func:`layout_key`) and every model array
    other than the per-world fields and the meshes are equal (e.g. a body whose inertial
    frame is its own frame gets a simpler mass matrix: another set).

    Args:
      hand: the ``Hand``.
      members: (ObjectAsset, scale) pairs, each once.
      per_world: as :func:`assemble_set`; without ``geom_dataid`` a member with a mesh part
        gets a set of its own (its meshes are its geometry).
      **assemble_kw: as :func:`assemble_set`.

    Returns:
      The sets, in order of their first member.
    """
    groups: dict[tuple, list] = {}
    for obj, scale in members:
        alone = assemble(hand, obj, scale=scale, **assemble_kw)
        own = (obj.id, _scale_key(scale)) if "geom_dataid" not in per_world and "mesh" in layout_key(obj) else None
        groups.setdefault((layout_key(obj), _signature(alone.model), own), []).append((obj, scale))
    return [assemble_set(hand, group, per_world=per_world, **assemble_kw) for group in groups.values()]
