"""Scene sets: several (object, scale) scenes as one model, the geometry as per-world fields.

A world of a set must run its member's own physics, so validating grasps of several objects
in one batch gives each object's labels of validating it alone.
"""

import numpy as np
import pytest

from dexfactory.errors import SimulationError
from dexfactory.protocol import ValidationProtocol
from dexfactory.scene.layout import PER_WORLD_FIELDS, assemble_set, assemble_sets, layout_key
from dexfactory.scene.objects import get_object, load_object_set
from dexfactory.sim import world_fields
from dexfactory.randomize import nominal
from dexfactory.validate.disturbance import disturbance_test, disturbance_test_many


@pytest.fixture(scope="module")
def balls():
    return [get_object("tennis_ball"), get_object("baseball"), get_object("marble")]


def test_household_objects_group_by_layout_into_few_sets(allegro):
    members = [(o, s) for o in load_object_set("household") for s in (0.9, 1.0)]
    sets = assemble_sets(allegro, members, object_joint="fixed")
    assert sum(len(s.members) for s in sets) == len(members)
    assert len(sets) < len({o.id for o, _ in members})  # fewer models than objects
    for s in sets:
        assert len({layout_key(m.obj) for m in s.members}) == 1
        assert set(s.member_fields) <= PER_WORLD_FIELDS
        for i, m in enumerate(s.members):  # each member's model holds the set's arrays + its rows
            assert s.member(m.obj, m.scale) == i
            for name, rows in s.member_fields.items():
                assert np.array_equal(getattr(m.model, name), rows[i])
            assert m.model.nmesh == s.model.nmesh


def test_a_world_takes_its_members_geometry_and_mass(allegro, balls):
    s = assemble_set(allegro, [(balls[0], 1.0), (balls[1], 1.1)])
    params = nominal(3).with_members(np.array([1, 0, 1]))
    fields = world_fields(s, params)
    g = s.object_geoms[0]
    radius = [s.members[m].model.geom_size[g, 0] for m in (1, 0, 1)]
    assert np.allclose(fields["geom_size"][:, g, 0], radius)
    assert radius[0] > radius[1]  # the baseball at 1.1 is bigger than the tennis ball
    # Randomised mass scales the member's own inertia.
    heavy = nominal(2, object_mass=0.2).with_members(np.array([0, 1]))
    f = world_fields(s, heavy)
    ob = s.object_body
    for w, m in enumerate((0, 1)):
        own = s.members[m].model
        assert np.allclose(f["body_inertia"][w, ob], own.body_inertia[ob] * 0.2 / own.body_mass[ob])


def test_members_of_different_layouts_are_refused(allegro, balls):
    with pytest.raises(SimulationError, match="not a per-world field"):
        assemble_set(allegro, [(balls[0], 1.0), (get_object("cube_5cm"), 1.0)])


def test_one_batch_over_a_set_gives_each_objects_own_labels(allegro, example_groups):
    """The cpu engine, randomised replicas included: the same labels and the same maxima, to
    the bit, as validating each object alone."""
    items = [(get_object(o), example_groups[("allegro", o)].grasps) for o in ("tennis_ball", "baseball")]
    sets = assemble_sets(allegro, [(obj, 1.0) for obj, _ in items], physics=ValidationProtocol().effective_physics())
    assert len(sets) == 1 and len(sets[0].members) == 2
    kw = dict(engine="cpu", replicas=1, randomization="default")
    alone = [disturbance_test(allegro, obj, g, seed=i, **kw) for i, (obj, g) in enumerate(items)]
    together = disturbance_test_many(allegro, items, seeds=[0, 1], scene_sets=sets, **kw)
    for a, t in zip(alone, together):
        assert np.array_equal(a.success, t.success)
        assert np.array_equal(a.replica_success, t.replica_success)
        assert np.array_equal(a.disp, t.disp)
        assert a.params.keys() == t.params.keys() and all(np.array_equal(a.params[k], t.params[k]) for k in a.params)
    assert any(a.success.any() for a in alone)  # the check is not vacuous
