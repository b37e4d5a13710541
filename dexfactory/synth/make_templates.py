"""Generate a hand's generation-0 grasp templates from its model, for any number of fingers.

``dexfactory templates make HAND [--templates DIR] [--types IDS]`` writes them to the hand's
template directory (:func:`~dexfactory.synth.templates.hand_template_dir`: the shipped
``scenes/templates/<hand>/`` for a shipped hand, ``templates/`` beside the ``hand.yaml`` of any
other); ``dexfactory templates check HAND`` regenerates into a temporary directory and lists
what differs from the files there (:func:`compare_templates`).

Which types and how: the shared :data:`SPECS` (index / middle / ring / thumb, fitted to the
hand's fingers by :func:`finger_roles`), the shipped hands' :data:`HAND_SPECS`, then the hand's
own ``template_specs.yaml`` beside its ``hand.yaml`` (:class:`SpecOverrides`). Every template
passes the quality gate (:func:`~dexfactory.synth.templates.template_gate`) or is not written.

How a template is made (the role of Dexonomy's human annotation, done here from the MJCF):

1. A *reference primitive* (sphere / capsule for cylinders / box) is placed in the hand root frame
   for the grasp type: on the palm for power grasps, at a fingertip pad for precision grasps
   (its pose then follows from that finger's forward kinematics at a preset flexion).
2. Fingers close onto it with MuJoCo's geom distance (``mj_geomDistance``) as the stop test:
   ``wrap`` closes the flexion joints one after another (proximal first) until the links beyond
   each joint touch (GraspIt-style autograsp); ``tip`` closes all flexion joints together until
   the finger touches; ``open`` / ``curl`` fingers keep a preset pose and must not touch.
3. The thumb is posed by bounded least squares (scipy) over its four joints: its tip site onto a
   target point of the primitive, every thumb collider kept outside it.
4. Contacts = for every hand body whose colliders come within 1.5 mm of the primitive, the
   closest point on the collider surface (exactly on the MJCF collider at ``q``) and the
   primitive's inward surface normal there. ``required_groups`` = the groups that touch.

Templates are written with :func:`dexfactory.synth.templates.save_template`, which re-checks
them against the hand (bodies, 3 mm surface tolerance, joint limits, Feix id).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np
import pydantic
from scipy.optimize import least_squares

from dexfactory import taxonomy
from dexfactory.scene.frames import frame_from_axes, unit_orthogonal
from dexfactory.scene.geometry import local_signed_distance
from dexfactory.scene.hands import load_hand
from dexfactory.errors import ConfigError, UnknownNameError
from dexfactory.synth.templates import (Contact, HandGeometry, ReferenceObject, Template, check_template, file_name,
                                         hand_template_dir, read_template, save_template, template_gate)
from dexfactory.yamlconfig import load_model

GAP = 2e-4            # m: fingers stop this far from the primitive
TOUCH = 1.5e-3        # m: a body within this distance is a template contact
DEEP = 3e-3           # m: ... unless it is more than this deep inside the primitive (a pass-through)
PATCH = 5e-4         # m: collider samples this much farther than the closest one are in the contact patch
FLEX_DOT = 0.7        # |joint axis . distal joint axis| below this = abduction joint


@dataclass
class Spec:
    """How one grasp type is built (palm frame: origin palm centre, +x fingers, +z out of palm)."""

    feix_id: int
    kind: str                                  # sphere | capsule | box
    size: tuple                                # MuJoCo size of the primitive
    fingers: dict                              # finger -> mode: wrap | tip | open | curl
    place: str = "palm"                        # palm: pos is palm-frame; pad:<finger> anchors on a pad
    pos: tuple = (0.0, 0.0, 0.0)               # palm placement (palm frame): x offset from "resting
                                               # against the palm's front edge", y, z above the palm
    axis: tuple = (0.0, 1.0, 0.0)              # capsule axis / box x-axis direction (palm frame)
    preset: dict = field(default_factory=dict)  # finger -> flexion fraction of the upper limit
    abduction: dict = field(default_factory=dict)  # finger -> abduction angle (rad)
    thumb: str = "opposite"                    # opposite | dir:x,y,z (from the centre) | open
    thumb_y: float | None = None               # capsule: where along the axis the thumb lands (palm y)
    side_pad: bool = False                     # anchor on the radial (-y) side of the link, not the pad
    thumb_touch: bool = False                  # thumb distal must touch (capsule: its straight part); the
                                               # thumb target is only a preference
    pad_axis: tuple | None = None              # pad-anchored capsule: its axis direction (palm frame,
                                               # projected off the pad normal); None = along the finger
    pad_slide: float = 0.0                     # pad-anchored capsule: moved this far (m) along its axis


SPECS = [
    # power, on the palm
    Spec(1, "capsule", (0.045, 0.09), {"index": "wrap", "middle": "wrap", "ring": "wrap"}, pos=(0.012, 0.0, 0.045),
         thumb="dir:-0.5,0,0.85", thumb_y=-0.055),
    Spec(2, "capsule", (0.016, 0.09), {"index": "wrap", "middle": "wrap", "ring": "wrap"}, pos=(0.0, 0.0, 0.016),
         thumb="dir:-0.3,0,0.95", thumb_y=-0.05),
    Spec(3, "capsule", (0.03, 0.09), {"index": "wrap", "middle": "wrap", "ring": "wrap"}, pos=(0.0, 0.0, 0.03),
         thumb="dir:-0.5,0,0.85", thumb_y=-0.055),
    Spec(4, "capsule", (0.024, 0.09), {"index": "wrap", "middle": "wrap", "ring": "wrap"}, pos=(0.0, 0.0, 0.024),
         thumb="dir:0.3,0,0.95", thumb_y=-0.045),
    Spec(5, "capsule", (0.012, 0.09), {"index": "wrap", "middle": "wrap", "ring": "wrap"}, pos=(0.0, 0.0, 0.012),
         axis=(0.45, 0.89, 0.0), thumb="dir:0.2,0,0.98", thumb_y=-0.045),
    Spec(11, "sphere", (0.036,), {"index": "wrap", "middle": "wrap", "ring": "wrap"}, pos=(0.0, 0.0, 0.036),
         thumb="dir:-0.35,-0.75,0.55"),
    Spec(15, "capsule", (0.012, 0.09), {"index": "wrap", "middle": "wrap", "ring": "wrap"}, pos=(0.075, 0.0, 0.02),
         thumb="open"),
    Spec(17, "capsule", (0.015, 0.09), {"index": "open", "middle": "wrap", "ring": "wrap"}, pos=(0.0, 0.0, 0.015),
         preset={"index": 0.1}, thumb="dir:-0.3,0,0.95", thumb_y=-0.045),
    Spec(30, "box", (0.03, 0.06, 0.012), {"index": "wrap", "middle": "wrap", "ring": "wrap"}, pos=(0.01, 0.0, 0.012),
         axis=(1.0, 0.0, 0.0), thumb="dir:0,-1,0.3"),
    # precision / intermediate, anchored on a fingertip pad
    Spec(24, "sphere", (0.009,), {"index": "tip", "middle": "curl", "ring": "curl"}, place="pad:index",
         preset={"index": 0.45, "middle": 0.55, "ring": 0.55}),
    Spec(9, "box", (0.015, 0.02, 0.006), {"index": "tip", "middle": "curl", "ring": "curl"}, place="pad:index",
         preset={"index": 0.25, "middle": 0.55, "ring": 0.55}),
    Spec(14, "sphere", (0.02,), {"index": "tip", "middle": "tip", "ring": "curl"}, place="pad:index,middle",
         preset={"index": 0.35, "ring": 0.55}),
    Spec(27, "sphere", (0.03,), {"index": "tip", "middle": "tip", "ring": "tip"}, place="pad:index,middle,ring",
         preset={"middle": 0.3}),
    Spec(13, "sphere", (0.034,), {"index": "tip", "middle": "tip", "ring": "tip"}, place="pad:index,middle,ring",
         preset={"middle": 0.22}, abduction={"index": -0.15, "ring": 0.15}),
    Spec(8, "box", (0.012, 0.035, 0.01), {"index": "tip", "middle": "tip", "ring": "curl"}, place="pad:index,middle",
         preset={"index": 0.25, "ring": 0.55}),
    Spec(6, "box", (0.012, 0.06, 0.01), {"index": "tip", "middle": "tip", "ring": "tip"}, place="pad:index,middle,ring",
         preset={"middle": 0.25}),
    Spec(20, "capsule", (0.005, 0.06), {"index": "tip", "middle": "tip", "ring": "curl"}, place="pad:index",
         preset={"index": 0.35, "ring": 0.55}),
    Spec(16, "box", (0.02, 0.005, 0.015), {"index": "curl", "middle": "curl", "ring": "curl"}, place="side:index",
         preset={"index": 0.45, "middle": 0.55, "ring": 0.55}),
]


# Per-hand changes to SPECS. Allegro: its thumb base stands 7 mm proud of the palm face, so a
# large cylinder lying on the palm sinks it (and the curled thumb) 9 mm into the cylinder, which
# the template loader rejects; the large-diameter wrap rests on the thumb base instead, 8 mm
# above the palm and 1 cm towards the fingers, where the fingers wrap it on every phalanx and
# the thumb touches it with its medial and distal links. Sizes follow household
# objects within the 0.8-1.2 scale range: the large-diameter wrap a wine bottle / soda can
# (r 38 / 33 mm), index extension a marker (r 9.5 mm), lateral a coin (2 mm thick, 24 mm across),
# the small-diameter wrap a marker (r 9.5 mm: at r 16 mm no household object matched its
# contacts within 1 mm, and stage 1 accepted no pose), the adducted-thumb wrap a water bottle at
# 0.8 scale (r 26.5 mm; at r 24 mm nothing matched within 1 mm; at r 28 mm the thumb slid onto
# the capsule's end cap, past the bottle's body).
# Writing tripod: along the index finger the pen (r 2.8 mm: the thumb stopped the shrink there)
# touched only the index and thumb tips, 26 mm off the middle finger; the squeeze already turned
# it 5 deg and the pushes rolled it about its own axis or swung it about the pinch (over 15 deg
# in 157 of 162 refined pens). Tilted 28 deg towards the middle finger, as a pen leans on the
# middle finger in the human grasp, its shaft rests on the curled middle distal link 5 cm below
# the pinch, and slid 46.5 mm down its axis its end rests on the palm by the middle knuckle
# (grown grasps with that rest validated 100%). The middle finger is curled to where it touches
# (closing, it would stop on its base link, which the pen's end nearly touches). The pinch
# solved for r 6.7 mm leaves the thumb touching at r 4.5 mm, a ballpoint pen's.
# Palmar pinch: a 7.4 mm slab (shrunk from 12 mm) matched only the wooden spoon and a mug
# handle, which the approach knocked away (17 of 42 refined moved over 1 cm), and its index and
# thumb contacts were 66 deg off the slab normal, outside the friction cone; sized to the 2 cm
# wooden cube (half 10.4 mm after the shrink) the pads face each other 28 deg off the normal.
# Light tool (a tool handle, r 10.5 mm as the Shadow's): aimed at palm y -45 mm, the thumb, whose
# base sits on the palm's radial edge 5 cm behind the index knuckle, touched the tilted handle with
# its medial link 71-78 mm down the handle from the palm contact, while the ring's proximal link
# touches it 66 mm up: a 137-144 mm contact span, longer than a hand tool's handle (stage 1 came no
# closer than 3 mm on any household object but the marker at its 1.2 scale bound). Landing at
# palm y -20 mm, it presses with its distal link 30 mm down the handle: a 117 mm span.
# Index finger extension: resting against the palm's front edge, the middle and ring fingers at
# their safe joint limits curl behind the marker (their distal links on its wrist side) and their
# proximal links stay off its finger side, so every contact pushes it toward the fingers or into
# the palm and nothing resists a push along the fingers (the template's own QP residual was 0.65;
# stage 2 rejected every candidate on it). 1 cm toward the fingers, over the knuckle crease where a
# handle lies under an extended index, the middle and ring proximal links close onto its finger
# side (the index base touches it too, as the handle runs under the extended index).
# Prismatic 2 finger: at the shared size the box shrank to 15 mm where the thumb touches, which
# also fits a mug handle's 12 mm grip at the 1.2 scale bound; stage 1's first pass accepted mug
# poses with the thumb pad inside the handle's 21 mm gap to the mug body, stage 2 rejected every
# one, and with a pose accepted the template got no retry on other objects. Sized to a 2 cm
# object (20 mm once shrunk), the pads pinch a marker, a 2 cm cube or a plate's rim.
# LEAP: its palm pad in front of the finger bases is 6.5 mm lower than the palm frame, so the
# small-diameter wrap's marker-sized capsule (r 9.5 mm, as on the Allegro) rests on that pad.
# LEAP's fingers stand 45 mm apart, so a power-sphere ball (r 36 mm) centred on the middle
# finger is out of the straight ring finger's reach (11 mm gap; it curled to its limits beside
# the ball), and index and thumb, both on the -y side, pushed the ball out towards the ring
# side. Adducted 0.5 rad the ring wraps the ball with its medial and distal links.
# LEAP tripod: with the middle finger starting straight (the shared spec presets only the
# index), the pinch solve curled the index 2.5 rad and bent the middle 0.6 rad backwards until
# their pads faced opposite ways (normals summing to 0.005), so their mean pad normal was noise
# and the ball landed on the index and middle knuckle links (if_px / mf_px) by the palm, 30-34 mm
# from both fingertips, with the thumb tip pressing it onto them; pushes along the fingers and
# out of the palm rolled or slid it off (a type-only job validated 201 of 1,847 refined). Index
# and middle start equally flexed and turned 0.1 rad towards each other: the ball sits on both
# distal pads, their normals 61 deg apart and 149 deg from the thumb's (Allegro: 61, 148 / 143);
# the type-only job validates 248 of 259 refined.
# LEAP adducted thumb: the wrap sized as the Allegro's (r 26.5 mm); at the shared r 24 mm no
# object of the 0.8-1.2 scale range matched its contacts (stage 1 aligned no pose).
# LEAP lateral: its medial link is two boxes (the link and a side plate 3 mm proud of it) whose z
# axes lie across the finger, so the side anchor takes the outermost face on the thumb side and
# the finger direction from the bone (pad_frame); with the first box's face and z axis the slab
# was turned edge-on into the link and the thumb met it 74 deg off the index contact's normal.
# Shadow: the little finger follows the ring finger in every spec (specs_for). Its thumb hub
# stands 38 mm out from the thumb base on the palm's radial edge, so a large cylinder resting on
# the palm's front edge swallows the hub (8 mm deep at r 45 mm, whatever the thumb's pose); the
# large-diameter wrap is the wine bottle (r 39 mm) 2 cm further toward the fingers, where the
# thumb wraps it with its hub, middle and distal links. The medium wrap's thumb aimed at a point
# 13 mm from where it could reach, touching with its middle link only; in a type-only job no
# refined grasp had a thumb contact left and every validated push slid the bottle out of the palm
# (0 of 45). Posed to touch, it lies along the bottle with all four links.
# The power-sphere ball (r 36 mm) resting on the palm's front edge sat behind the Shadow's
# knuckles: the proximal joints closed to their safe limit without touching it, the middle and
# distal links barely curled (0.2-0.6 rad), and with no joint left to squeeze, pushes toward the
# wrist and out of the palm took the ball out of every refined grasp. 3 cm further toward the
# fingers, the proximal links touch its side and the distal links curl over it.
# Shadow small diameter, adducted thumb: sized as the Allegro's to household objects within the
# 0.8-1.2 scale range (the r 16 / 24 mm shared sizes matched no object: stage 1's best contact
# error was 2.8 / 1.9 mm): a marker (r 9.5 mm), a can or water bottle at 0.8 (r 27 mm). The
# adducted thumb, aimed above the cylinder, touched with its middle link only (27 mm from its
# target at r 27 mm); posed to touch, it lies along the can with its hub, middle and distal links.
# Shadow light tool (a tool handle, r 10.5 mm): stage 1 came no closer than 1.6 mm on any object
# (the marker, at r 12 and at r 10.5 mm). The Shadow's little knuckle sits behind the palm's front
# edge, so the handle resting on the palm lay on its straight proximal link, 1.7 mm inside it, and
# the wrap could not close it; started 0.1 of its range hyperextended, the little finger closes
# onto the handle with its proximal and distal links. The thumb, aimed above the handle 24 mm out
# of its reach, touched with its middle link 1.6 mm off the surface; posed to touch, it presses
# with its proximal and distal links.
# Shadow palmar pinch: sized as the Allegro's to the 2 cm cube; the shared slab (9.6 mm thick
# once shrunk to where the thumb touches) matches no household object within the scale range.
# Shadow precision sphere: anchored on the index, middle and ring pads, the pinch solve left the
# middle finger straight (0.09 rad) and the ball sank 2 mm into its proximal link, a contact set no
# sphere matches within 1 mm (stage 1's best on the balls: 2.1 mm). Anchored on the middle pad,
# the fingers flexed 0.4 and spread 0.25 rad, the ball (r 29 mm, shrunk to 27.7 where the thumb
# touches) rests on all five distal pads, which is Feix's VF2 2-5.
# Shadow prismatic 2 finger: curled at 0.55 of their range (the shared preset) the longer ring and
# little fingers reach the box; at 0.8, with the box no wider than index and middle (4 cm), they
# stay off it (Feix VF2 2-3).
HAND_SPECS = {
    "allegro": {
        1: {"size": (0.039, 0.09), "pos": (0.01, 0.0, 0.047), "thumb_touch": True},
        2: {"size": (0.0095, 0.09), "pos": (0.0, 0.0, 0.0095)},
        4: {"size": (0.0265, 0.09), "pos": (0.0, 0.0, 0.0265)},
        8: {"size": (0.012, 0.035, 0.0125)},
        9: {"size": (0.01, 0.01, 0.012)},
        16: {"size": (0.01, 0.0012, 0.01)},
        5: {"size": (0.0105, 0.09), "pos": (0.0, 0.0, 0.0105), "thumb_touch": True, "thumb_y": -0.02},
        17: {"size": (0.0095, 0.09), "pos": (0.01, 0.0, 0.0095), "thumb_touch": True},
        20: {"size": (0.0067, 0.066), "pad_axis": (0.0, -0.47, 0.88), "pad_slide": -0.0465,
             "fingers": {"index": "tip", "middle": "curl", "ring": "curl"},
             "preset": {"index": 0.35, "middle": 0.745, "ring": 0.55}},
    },
    "shadow": {
        1: {"size": (0.039, 0.09), "pos": (0.02, 0.0, 0.039), "thumb_touch": True},
        2: {"size": (0.0095, 0.09), "pos": (0.0, 0.0, 0.0095)},
        3: {"thumb_touch": True},
        4: {"size": (0.027, 0.09), "pos": (0.0, 0.0, 0.027), "thumb_touch": True},
        5: {"size": (0.0105, 0.09), "pos": (0.0, 0.0, 0.0105), "thumb_touch": True, "preset": {"little": -0.1}},
        8: {"size": (0.012, 0.02, 0.01), "preset": {"index": 0.25, "ring": 0.8, "little": 0.8}},
        9: {"size": (0.01, 0.01, 0.012)},
        11: {"pos": (0.03, 0.0, 0.036)},
        13: {"size": (0.029,), "place": "pad:middle", "preset": {"index": 0.4, "middle": 0.4, "ring": 0.4, "little": 0.4},
             "abduction": {"index": -0.25, "ring": 0.25, "little": 0.25}},
        # Writing tripod: a pen along the flexed index's distal pad cuts through its proximal link (released, only
        # that link and the thumb touched); tilted toward the thumb web, as the Allegro's, it lies on three distal pads.
        20: {"pad_axis": (0.0, -0.47, 0.88)},
    },
    "leap": {
        2: {"size": (0.0095, 0.09), "pos": (0.0, 0.0, 0.003)},
        4: {"size": (0.0265, 0.09), "pos": (0.0, 0.0, 0.0265)},
        11: {"abduction": {"ring": -0.5}},
        14: {"preset": {"index": 0.35, "middle": 0.35, "ring": 0.55}, "abduction": {"index": 0.1, "middle": -0.1}},
        # Prismatic 4 finger: three identical parallel fingers flexed alike keep their pads coplanar and the box lies
        # on them (the shared spec presets only the middle; index and ring curled otherwise, it sank onto proximal links).
        6: {"preset": {"index": 0.25, "middle": 0.25, "ring": 0.25}},
        # Precision sphere, quadpod: fingers 45 mm apart, only the middle preset: the ball sat on medial links and the
        # straight index's and ring's sides; flexed alike, index and ring turned to the middle, three distal pads hold it
        13: {"preset": {"index": 0.22, "middle": 0.22, "ring": 0.22}, "abduction": {"index": 0.25, "ring": -0.25}},
        27: {"preset": {"index": 0.3, "middle": 0.3, "ring": 0.3}, "abduction": {"index": 0.3, "ring": -0.3}},
    },
}


ROLES = ("index", "middle", "ring")     # the non-thumb fingers SPECS name, in hand.yaml order
SPEC_OVERRIDES = "template_specs.yaml"  # per-hand changes to the specs, beside a hand's hand.yaml


# Grasp types only some hands get a template of (specs_for appends them to SPECS). Shadow: a
# fifth finger makes Feix's 2-4 and 2-3 finger sets distinct from its 2-5 (on a three-finger hand
# 2-4 is every finger, the hand shape of type 6). Prismatic 3 finger: type 6's pinch on the index,
# middle and ring pads, the little finger curled away (its pad would touch a box spanning four
# fingers, so the box spans the three: 6 cm across, 6 cm less than type 6's). Sphere 4 finger and
# sphere 3 finger (pad opposition, no palm): the power-sphere ball lifted 1 cm off the palm, held
# by the thumb and the index-ring (26) or index-middle (28) proximal and middle links; the fingers
# outside VF2 stay straight and spread 0.3 rad away (curled, they reach under the lifted ball and
# touch it). The 3-finger ball is 6 mm smaller and 2 cm off the fingers' mid line toward the index,
# so index and middle wrap it.
HAND_EXTRA_SPECS = {
    "shadow": [
        Spec(7, "box", (0.012, 0.03, 0.01), {"index": "tip", "middle": "tip", "ring": "tip", "little": "curl"},
             place="pad:index,middle,ring", preset={"middle": 0.25, "little": 0.8}),
        Spec(26, "sphere", (0.036,), {"index": "wrap", "middle": "wrap", "ring": "wrap", "little": "open"},
             pos=(0.03, -0.008, 0.046), abduction={"little": 0.3}, thumb="dir:-0.35,-0.75,0.55"),
        Spec(28, "sphere", (0.03,), {"index": "wrap", "middle": "wrap", "ring": "open", "little": "open"},
             pos=(0.03, -0.02, 0.04), abduction={"ring": 0.3, "little": 0.3}, thumb="dir:-0.35,-0.75,0.55"),
    ],
}




def finger_roles(fingers: Sequence[str]) -> dict[str, str]:
    """Which of a hand's fingers plays each finger SPECS name.

    The thumb is the finger named ``thumb``; the other fingers, in ``hand.yaml`` order, play
    index, middle and ring (a two-finger gripper's one finger is the index; a fourth finger plays
    no role and follows the ring: :func:`specs_for`).

    Args:
      fingers: the hand's fingers (``hand.fingers``).

    Returns:
      ``{role: finger}`` for the roles the hand fills, ``thumb`` included when it has one.
    """
    others = [f for f in fingers if f != "thumb"]
    roles = dict(zip(ROLES, others))
    if "thumb" in fingers:
        roles["thumb"] = "thumb"
    return roles


class SpecChange(pydantic.BaseModel):
    """One entry of ``template_specs.yaml``: the :class:`Spec` fields to change (a field given
    replaces the spec's value). A Feix id without a spec needs ``kind``, ``size`` and ``fingers``."""

    model_config = pydantic.ConfigDict(extra="forbid")
    kind: Literal["sphere", "capsule", "box"] | None = None
    size: list[pydantic.PositiveFloat] | None = pydantic.Field(None, min_length=1, max_length=3)
    fingers: dict[str, Literal["wrap", "tip", "open", "curl"]] | None = None
    place: str | None = None
    pos: tuple[float, float, float] | None = None
    axis: tuple[float, float, float] | None = None
    preset: dict[str, float] | None = None
    abduction: dict[str, float] | None = None
    thumb: str | None = None
    thumb_y: float | None = None
    side_pad: bool | None = None
    thumb_touch: bool | None = None
    pad_axis: tuple[float, float, float] | None = None
    pad_slide: float | None = None


class SpecOverrides(pydantic.BaseModel):
    """Schema of ``template_specs.yaml``::

        specs:              # Feix id -> Spec fields to change (the hand's own finger names)
          11: {pos: [0.03, 0.0, 0.036]}
          13: {preset: {middle: 0.3}}
        skip: [16]          # Feix ids not to generate
    """

    model_config = pydantic.ConfigDict(extra="forbid")
    specs: dict[int, SpecChange] = pydantic.Field(default_factory=dict)
    skip: list[int] = pydantic.Field(default_factory=list)


def specs_for(hand_name: str, fingers: Sequence[str] = (), overrides: str | Path | None = None) -> list[Spec]:
    """SPECS with the hand's HAND_SPECS changes applied, fitted to its fingers, then the changes of
    its ``template_specs.yaml``.

    Fitting (:func:`finger_roles`): the specs' index / middle / ring become the hand's fingers
    that play them. A pad-anchored (precision / intermediate) spec whose anchor or fingertip
    fingers the hand lacks is not built (a tripod without a middle finger is a pinch, another
    type); a power spec drops the fingers the hand lacks and is not built when no finger is left
    to close. A finger the specs do not name (a little finger, a fifth finger) does what the
    spec's last named non-thumb finger does.

    Args:
      hand_name: the hand's name.
      fingers: the hand's fingers (``hand.fingers``); empty: the specs as written.
      overrides: the hand's ``template_specs.yaml`` (:class:`SpecOverrides`), or None.

    Returns:
      One :class:`Spec` per grasp type the hand gets, in SPECS order (new types last).

    Raises:
      ConfigError: the overrides file is invalid (file and field named) or the hand has no thumb.
    """
    changes = HAND_SPECS.get(hand_name, {})
    specs = [replace(s, **changes.get(s.feix_id, {})) for s in SPECS] + HAND_EXTRA_SPECS.get(hand_name, [])
    if fingers:
        if "thumb" not in fingers or len(fingers) < 2:
            raise ConfigError(f"hand {hand_name!r}: the template generator needs a finger named 'thumb' and at least "
                              f"one other (fingers: {', '.join(fingers) or 'none'}); rename the opposing finger "
                              "'thumb' in hand.yaml")
        specs = [fitted for s in specs if (fitted := _fit(s, fingers)) is not None]
    if overrides is not None:
        specs = _apply_overrides(specs, Path(overrides), fingers)
    return specs


def _fit(spec: Spec, fingers: Sequence[str]) -> Spec | None:
    """``spec`` in the hand's finger names (:func:`finger_roles`), the extra fingers following the
    last named one; None if it has no anchor or closing finger left on this hand."""
    roles = finger_roles(fingers)
    # Role names become the fingers playing them; a hand's own finger names (a Shadow's little) stay.
    rename = lambda d: {roles.get(k, k): v for k, v in d.items() if k in roles or k in fingers}  # noqa: E731
    place = spec.place
    if place != "palm":
        mode, names = place.split(":")
        pinching = set(names.split(",")) | {f for f, m in spec.fingers.items() if m == "tip"}
        if pinching - set(roles):  # a tripod without a middle finger is a pinch, another type
            return None
        place = f"{mode}:{','.join(roles[a] for a in names.split(','))}"
    spec = replace(spec, fingers=rename(spec.fingers), preset=rename(spec.preset), abduction=rename(spec.abduction),
                   place=place)
    if place == "palm" and not any(m in ("wrap", "tip") for f, m in spec.fingers.items() if f != "thumb"):
        return None
    return _extend_to(spec, fingers)


def _extend_to(spec: Spec, fingers: Sequence[str]) -> Spec:
    """``spec`` with every unnamed non-thumb finger of ``fingers`` copying the last named one."""
    named = [f for f in spec.fingers if f != "thumb"]
    extra = [f for f in fingers if f != "thumb" and f not in spec.fingers]
    if not named or not extra:
        return spec
    last = named[-1]
    modes, preset, abduction = dict(spec.fingers), dict(spec.preset), dict(spec.abduction)
    for f in extra:
        modes[f] = spec.fingers[last]
        if last in spec.preset:
            preset.setdefault(f, spec.preset[last])
        if last in spec.abduction:
            abduction.setdefault(f, spec.abduction[last])
    return replace(spec, fingers=modes, preset=preset, abduction=abduction)


def _is_direction(text: str) -> bool:
    """Whether ``text`` is ``dir:x,y,z`` with three numbers, not all zero."""
    if not text.startswith("dir:"):
        return False
    try:
        v = [float(x) for x in text[4:].split(",")]
    except ValueError:
        return False
    return len(v) == 3 and any(v)


def _apply_overrides(specs: list[Spec], path: Path, fingers: Sequence[str]) -> list[Spec]:
    """``specs`` with the changes of a ``template_specs.yaml`` (:class:`SpecOverrides`)."""
    over = load_model(path, SpecOverrides)
    known = set(fingers)
    by_id = {s.feix_id: s for s in specs}
    for feix_id, change in over.specs.items():
        where = lambda name="": f"{path}: field 'specs.{feix_id}{'.' + name if name else ''}'"  # noqa: E731
        try:
            taxonomy.grasp_type(feix_id)
        except UnknownNameError as exc:
            raise ConfigError(f"{where()}: {exc}") from None
        fields = change.model_dump(exclude_unset=True)
        for name in ("fingers", "preset", "abduction"):
            unknown = sorted(set(fields.get(name) or {}) - known) if known else []
            if unknown:
                raise ConfigError(f"{where(name)}: {unknown} are not fingers of the hand ({', '.join(fingers)}); "
                                  "name the hand's own fingers")
        place = fields.get("place")
        if place is not None:
            mode, _, names = place.partition(":")
            bad = [a for a in names.split(",") if a not in known] if known else []
            if place != "palm" and (mode not in ("pad", "side") or not names or bad):
                raise ConfigError(f"{where('place')}: {place!r}: use 'palm', 'pad:<finger>[,<finger>...]' or "
                                  f"'side:<finger>' with the hand's fingers ({', '.join(fingers)})")
        thumb = fields.get("thumb")
        if thumb is not None and thumb not in ("opposite", "open") and not _is_direction(thumb):
            raise ConfigError(f"{where('thumb')}: {thumb!r}: use 'opposite', 'open' or 'dir:x,y,z' (palm frame)")
        for name in ("size", "pos", "axis", "pad_axis"):
            if fields.get(name) is not None:
                fields[name] = tuple(fields[name])
        if feix_id in by_id:
            spec = replace(by_id[feix_id], **fields)
        else:
            missing = [f for f in ("kind", "size", "fingers") if f not in fields]
            if missing:
                raise ConfigError(f"{where()}: Feix id {feix_id} has no spec to change; a new one needs "
                                  f"{', '.join(missing)} (see dexfactory/synth/make_templates.py Spec)")
            spec = Spec(feix_id=feix_id, **fields)
        want = {"sphere": 1, "capsule": 2, "box": 3}[spec.kind]
        if len(spec.size) != want:
            raise ConfigError(f"{where('size')}: a {spec.kind} takes {want} sizes (MuJoCo's convention), got {list(spec.size)}")
        by_id[feix_id] = _extend_to(spec, fingers) if fingers else spec
    unknown_skip = sorted(set(over.skip) - set(by_id))
    if unknown_skip:
        raise ConfigError(f"{path}: field 'skip': no spec for Feix ids {unknown_skip}; specs exist for {sorted(by_id)}")
    return [s for i, s in by_id.items() if i not in set(over.skip)]


def _mat(quat):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(quat, dtype=np.float64))
    return m.reshape(3, 3)


def _quat_from_axes(x_axis, z_hint):
    """Quaternion of a frame with +x along ``x_axis`` and +z as close to ``z_hint`` as possible."""
    x = np.asarray(x_axis, float) / np.linalg.norm(x_axis)
    z = np.asarray(z_hint, float) - np.dot(z_hint, x) * x
    if np.linalg.norm(z) < 1e-6:
        z = np.cross(x, [0.0, 1.0, 0.0]) if abs(x[1]) < 0.9 else np.cross(x, [1.0, 0.0, 0.0])
    z /= np.linalg.norm(z)
    y = np.cross(z, x)
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.stack([x, y, z], axis=1).reshape(-1))
    return q


class Builder:
    """A hand plus one movable reference primitive, with distance queries."""

    def __init__(self, hand):
        self.hand = hand
        spec = hand.spec()
        body = spec.worldbody.add_body(name="reference", mocap=True)
        self.geom_spec = body.add_geom(name="reference", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0],
                                       contype=0, conaffinity=0, group=5)
        self.spec = spec
        self.kind = None

    def set_primitive(self, kind, size, pos, quat):
        types = {"sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
                 "box": mujoco.mjtGeom.mjGEOM_BOX}
        self.geom_spec.type = types[kind]
        self.geom_spec.size = list(size) + [0.0] * (3 - len(size))
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.ref = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "reference")
        self.data.mocap_pos[0] = pos
        self.data.mocap_quat[0] = quat
        self.kind, self.size, self.pos, self.R = kind, np.asarray(size, float), np.asarray(pos, float), _mat(quat)
        self.qadr = np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)]
                              for j in self.hand.joint_names])
        self.colliders = [g for g in range(m.ngeom) if m.geom_group[g] == 3]
        self.body_of = {g: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.geom_bodyid[g]) for g in self.colliders}

    def fk(self, q):
        # coupled and held joints take the values the hand's equalities give them
        self.data.qpos[self.qadr] = self.hand.constrain(q)
        mujoco.mj_kinematics(self.model, self.data)

    def dist(self, geom):
        fromto = np.zeros(6)
        d = mujoco.mj_geomDistance(self.model, self.data, geom, self.ref, 0.2, fromto)
        return d, fromto

    def bodies_min_dist(self, q, bodies):
        self.fk(q)
        ds = [self.dist(g)[0] for g in self.colliders if self.body_of[g] in bodies]
        return min(ds) if ds else np.inf

    def inward_normal(self, p):
        """Unit normal at object point p pointing into the primitive."""
        local = self.R.T @ (p - self.pos)
        if self.kind == "sphere":
            n = -local
        elif self.kind == "capsule":
            n = -(local - np.array([0, 0, np.clip(local[2], -self.size[1], self.size[1])]))
        else:
            k = int(np.argmax(np.abs(local) / self.size))
            n = np.zeros(3)
            n[k] = -np.sign(local[k])
        n = self.R @ n
        return n / np.linalg.norm(n)

    def sdf(self, points):
        """Signed distance (> 0 outside) of points (N, 3) to the primitive."""
        return local_signed_distance(self.kind, np.asarray(self.size, float), (np.asarray(points, float) - self.pos) @ self.R)

    def surface_point(self, direction, along=None):
        """Point on the primitive surface in ``direction`` from its centre (capsule: at ``along``)."""
        d = np.asarray(direction, float) / np.linalg.norm(direction)
        centre = self.pos.copy()
        if self.kind == "capsule" and along is not None:
            centre = self.pos + self.R[:, 2] * along
        if self.kind == "box":
            local = self.R.T @ d
            t = np.min(self.size / np.maximum(np.abs(local), 1e-9))
            return centre + d * t
        return centre + d * self.size[0]


def finger_joints(hand, builder):
    """finger -> (abduction joint index or None, flexion joint indices) in hand.yaml order.

    Joints coupled to another or held (``hand.yaml`` couplings / held_joints) are neither: they
    follow. Of a finger's joints not parallel to its distal joint, the most perpendicular is the
    abduction; any other (a little finger's metacarpal) keeps its preset.
    """
    m, d = builder.model, builder.data
    builder.fk(np.clip(np.zeros(hand.dof), hand.lower, hand.upper))
    free = set(hand.free_joints)
    out = {}
    for finger, cfg in hand.config.fingers.items():
        idx = [hand.joint_names.index(j) for j in cfg.joints]
        axes = [d.xaxis[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, hand.joint_names[i])].copy() for i in idx]
        # the distal joint is a flexion joint; joints not parallel to it are ab/adduction (or twist)
        dots = {i: abs(np.dot(axis, axes[-1])) for i, axis in zip(idx, axes)}
        side = [i for i in idx if dots[i] < FLEX_DOT] if finger != "thumb" else []
        abd = min(side, key=dots.get) if side else None
        flex = [i for i in idx if i not in side and i in free]
        out[finger] = (abd, flex)
    return out


def bisect(f, lo, hi, iters=30, scan=48):
    """First x in [lo, hi] (scanning up from lo) where f(x) drops below GAP; hi if it never does.

    A coarse scan finds the first touching sample (a finger sweeping past an object is not
    monotone in distance), then bisection refines between it and the previous sample.
    """
    if f(lo) < GAP:
        return lo
    prev = lo
    for x in np.linspace(lo, hi, scan)[1:]:
        if f(x) < GAP:
            lo, hi = prev, x
            break
        prev = x
    else:
        return hi
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) >= GAP else (lo, mid)
    return lo


def close_finger(hand, b, q, finger, flex, mode):
    bodies_all = list(hand.config.fingers[finger].contact_bodies)
    hi = hand.safe_upper
    if mode == "tip":
        start = q.copy()
        target = q.copy()
        target[flex] = hi[flex] * 0.9

        def f(a):
            return b.bodies_min_dist(start + a * (target - start), bodies_all)
        a = bisect(f, 0.0, 1.0)
        return start + a * (target - start)
    # wrap: proximal joint first, then the next, each until the links it moves touch
    for j in flex:
        moved = moved_bodies(b, hand.joint_names[j], bodies_all)

        def f(x, j=j, moved=moved):
            qq = q.copy()
            qq[j] = x
            return b.bodies_min_dist(qq, moved)
        q[j] = bisect(f, q[j], hi[j])
    return q


def release_finger(hand, b, q, finger, flex):
    """Open a finger that penetrates the primitive (all flexion joints together, toward zero)
    to the most closed pose that does not."""
    bodies = list(hand.config.fingers[finger].contact_bodies)
    if b.bodies_min_dist(q, bodies) >= -GAP:
        return q
    closed = q.copy()
    opened = q.copy()
    opened[flex] = np.clip(0.0, hand.safe_lower[flex], hand.safe_upper[flex])

    def f(a):  # a = 0: as closed, a = 1: open
        return b.bodies_min_dist(closed + a * (opened - closed), bodies) + 2 * GAP

    lo, hi = 0.0, 1.0
    if f(hi) < GAP:
        return opened
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if f(mid) >= GAP else (mid, hi)
    return closed + hi * (opened - closed)


def moved_bodies(b, joint, bodies):
    """The bodies of ``bodies`` that ``joint`` moves (its body and that body's descendants)."""
    m = b.model
    jb = m.jnt_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)]
    out = []
    for name in bodies:
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        while bid > 0 and bid != jb:
            bid = m.body_parentid[bid]
        if bid == jb:
            out.append(name)
    return out


def pose_thumb(hand, b, q, thumb_idx, target, touch=False):
    """Least squares over the thumb joints: tip site onto ``target``, colliders outside.

    ``touch``: the distal link must touch the primitive (a capsule: on its straight part, which
    is what a cylinder shares with it) and ``target`` is only a weak preference; the Allegro thumb
    cannot reach most wrap targets with its tip, so a hard target left it pressing on the cap.
    Returns the pose and the miss (tip to target, or distal link to the surface with ``touch``).
    """
    m, d = b.model, b.data
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, hand.config.fingers["thumb"].tip_site)
    bodies = list(hand.config.fingers["thumb"].contact_bodies)
    geoms = [g for g in b.colliders if b.body_of[g] in bodies]
    distal = [g for g in geoms if b.body_of[g] == bodies[-1]]
    lo, hi = hand.safe_lower[thumb_idx], hand.safe_upper[thumb_idx]
    straight = b.size[1] - 0.01 if b.kind == "capsule" else None

    def resid(x):
        qq = q.copy()
        qq[thumb_idx] = x
        b.fk(qq)
        pen = [min(b.dist(g)[0] - GAP, 0.0) * 300.0 for g in geoms]
        if not touch:
            return np.concatenate([(d.site_xpos[site] - target) * 10.0, np.array(pen)])
        gap, fromto = min((b.dist(g) for g in distal), key=lambda t: t[0])
        r = [(d.site_xpos[site] - target) * 1.0, [(gap - GAP) * 30.0]]
        if straight is not None:
            along = float(np.dot(fromto[3:] - b.pos, b.R[:, 2]))
            r.append([max(abs(along) - straight, 0.0) * 30.0])
        return np.concatenate(r + [np.array(pen)])

    best = None
    for frac in ((0.2, 0.35, 0.5, 0.65, 0.8) if touch else (0.3, 0.5, 0.7)):
        x0 = lo + frac * (hi - lo)
        sol = least_squares(resid, x0, bounds=(lo, hi), diff_step=1e-3, max_nfev=300 if touch else 200)
        if best is None or sol.cost < best.cost:
            best = sol
    q = q.copy()
    q[thumb_idx] = best.x
    b.fk(q)
    if touch:
        return q, abs(min(b.dist(g)[0] for g in distal))
    return q, float(np.linalg.norm(d.site_xpos[site] - target))


def anchor_frame(hand, b, q, anchors, side):
    """Mean pad point, mean outward normal and finger direction over the anchor fingers."""
    frames = [pad_frame(hand, b, q, f, side=side) for f in anchors]
    p = np.mean([f[0] for f in frames], axis=0)
    n = np.sum([f[1] for f in frames], axis=0)
    along = np.sum([f[2] for f in frames], axis=0)
    return p, n / np.linalg.norm(n), along / np.linalg.norm(along)


def primitive_quat(kind, n, along, side, to_root):
    """Orientation of a pad-anchored primitive: box z (side pinch: y) along the pad normal, x along
    the finger; capsule axis along the finger; spheres identity."""
    if kind == "box":
        # box z along the pad normal (+y towards n x along); a side pinch's thin y along it (+x along)
        return _frame_quat(n, along, 1, 0) if side else _frame_quat(n, np.cross(n, along), 2, 1)
    if kind == "capsule":
        return _capsule_quat(unit_orthogonal(along, n))
    return np.array([1.0, 0.0, 0.0, 0.0])


def solve_pinch(hand, b, q, flex, thumb_idx, anchors, width, side):
    """Least squares over the anchor fingers' flexion and the thumb joints: the thumb pad sits
    ``width`` in front of the anchors' mean pad (along its normal), the pads facing each other."""
    idx = list(flex) + list(thumb_idx)
    lo, hi = hand.safe_lower[idx], hand.safe_upper[idx]
    q_ref = q.copy()

    def resid(x):
        qq = q.copy()
        qq[idx] = x
        pa, na, _ = anchor_frame(hand, b, qq, anchors, side)
        pt, nt = pad_frame(hand, b, qq, "thumb")[:2]
        return np.concatenate([(pt - (pa + width * na)) * 10.0, (nt + na) * 0.03,
                               (qq[flex] - q_ref[flex]) * 0.003])

    best = None
    nf = len(flex)
    for frac in (0.25, 0.45, 0.65):
        x0 = np.concatenate([q[flex], lo[nf:] + frac * (hi[nf:] - lo[nf:])])
        sol = least_squares(resid, np.clip(x0, lo, hi), bounds=(lo, hi), diff_step=1e-3, max_nfev=300)
        if best is None or sol.cost < best.cost:
            best = sol
    q = q.copy()
    q[idx] = best.x
    return q


def thumb_gap(hand, b, q):
    """Distance (m) between the thumb's colliders and the primitive at q."""
    return b.bodies_min_dist(q, list(hand.config.fingers["thumb"].contact_bodies))


def pad_frame(hand, b, q, finger, side=False):
    """Pad point and outward pad normal of a finger (or the radial side of its medial link)."""
    m, d = b.model, b.data
    b.fk(q)
    if side:
        body = hand.config.fingers[finger].contact_bodies[-2]
        geoms = [g for g in b.colliders if b.body_of[g] == body]
        boxes = [g for g in geoms if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX] or geoms[:1]
        # Along the finger: of the face's two box axes, the one nearer the bone from this link's
        # joint to the distal link's (Allegro's z; LEAP's link boxes have z across the finger,
        # along that very face normal).
        distal = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, hand.config.fingers[finger].contact_bodies[-1])
        bone = d.xpos[distal] - d.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)]
        faces = []
        for g in boxes:
            R = d.geom_xmat[g].reshape(3, 3)
            size = m.geom_size[g]
            # the box face whose normal points most to -y (the thumb side)
            k = int(np.argmax(np.abs(R[1, :])))
            n = R[:, k] * -np.sign(R[1, k])
            j = max((i for i in range(3) if i != k), key=lambda i: abs(float(R[:, i] @ bone)))
            faces.append((d.geom_xpos[g] + n * size[k], n, R[:, j]))
        # A link of several boxes (LEAP's medial link: its body and a side plate) meets a flat
        # object with the face that stands out furthest to the thumb side.
        return min(faces, key=lambda f: float(f[0][1]))
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, hand.config.fingers[finger].tip_site)
    p = d.site_xpos[site].copy()
    distal = hand.config.fingers[finger].contact_bodies[-1]
    caps = [g for g in b.colliders if b.body_of[g] == distal and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE]
    g = caps[0] if caps else [g for g in b.colliders if b.body_of[g] == distal][0]
    axis = d.geom_xmat[g].reshape(3, 3)[:, 2]
    c = d.geom_xpos[g]
    foot = c + axis * np.dot(p - c, axis)
    n = p - foot
    return p, n / np.linalg.norm(n), axis


def build(hand, spec: Spec):
    """Build one template: place the reference primitive, close the fingers, pose the thumb,
    read the contacts (module doc).

    Args:
      hand: the hand (``scene.load_hand``).
      spec: the grasp type's :class:`Spec`.

    Returns:
      ``(template, thumb target miss in m or None)``.
    """
    b = Builder(hand)
    b.set_primitive("sphere", (0.01,), (1.0, 1.0, 1.0), (1, 0, 0, 0))  # far away while posing
    joints = finger_joints(hand, b)
    palm_pos = np.asarray(hand.config.palm_frame.pos)
    palm_R = _mat(hand.config.palm_frame.quat)
    to_root = lambda v: palm_R @ np.asarray(v, float)  # noqa: E731
    q = np.clip(np.zeros(hand.dof), hand.safe_lower, hand.safe_upper)
    for finger, (abd, flex) in joints.items():
        if finger == "thumb":
            continue
        if abd is not None:
            q[abd] = np.clip(spec.abduction.get(finger, 0.0), hand.safe_lower[abd], hand.safe_upper[abd])
        frac = spec.preset.get(finger, 0.0)
        q[flex] = np.clip(frac * hand.safe_upper[flex], hand.safe_lower[flex], hand.safe_upper[flex])
    thumb_idx = [hand.joint_names.index(j) for j in hand.config.fingers["thumb"].joints]

    # Palm front edge (largest x of the palm colliders) and the fingers' mid line, palm frame.
    b.fk(q)
    palm_geoms = [g for g in b.colliders if b.body_of[g] in hand.config.palm_contact_bodies]
    front = max(float((palm_R.T @ (b.data.geom_xpos[g] - palm_pos))[0]
                      + (np.abs(palm_R.T @ b.data.geom_xmat[g].reshape(3, 3)) @ b.model.geom_size[g])[0])
                for g in palm_geoms)  # box half-extent along the palm x axis
    anchors = [b.data.xanchor[mujoco.mj_name2id(b.model, mujoco.mjtObj.mjOBJ_JOINT, hand.joint_names[f[0]])]
               for name, (_, f) in joints.items() if name != "thumb"]
    mid_y = float((palm_R.T @ (np.mean(anchors, axis=0) - palm_pos))[1])
    radius = spec.size[0] if spec.kind != "box" else spec.size[0]

    if spec.place == "palm":
        centre = palm_pos + to_root([front - radius + spec.pos[0], mid_y + spec.pos[1], spec.pos[2] + GAP])
        axis = to_root(spec.axis)
        quat = _capsule_quat(axis) if spec.kind == "capsule" else _quat_from_axes(axis, to_root([0, 0, 1]))
    else:
        mode, names = spec.place.split(":")
        anchors = names.split(",")
        side = mode == "side"
        size = list(spec.size)
        thin = (1 if side else 2) if spec.kind == "box" else 0   # the size entry across the pinch
        anchor_flex = [j for f in anchors for j in joints[f][1]]
        q = solve_pinch(hand, b, q, anchor_flex, thumb_idx, anchors, 2 * size[thin], side)
        p, n, along = anchor_frame(hand, b, q, anchors, side)
        quat = primitive_quat(spec.kind, n, along, side, to_root)
        if spec.kind == "capsule" and spec.pad_axis is not None:
            quat = _capsule_quat(unit_orthogonal(to_root(spec.pad_axis), n))

        slide = _mat(quat)[:, 2] * spec.pad_slide if spec.kind == "capsule" else np.zeros(3)

        def thumb_clear(t):  # thumb gap with the primitive's thin size t, resting on the anchors
            size[thin] = t
            b.set_primitive(spec.kind, size, p + n * (t + GAP) + slide, quat)
            return thumb_gap(hand, b, q)

        # Shrink the primitive until the thumb just touches it (bisection: the gap is not linear
        # in the size, and a step past the touching size leaves the thumb out of the template).
        full = size[thin]
        if thumb_clear(full) < 0:
            lo, hi = 1e-3, full
            if thumb_clear(lo) >= 0:
                for _ in range(20):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if thumb_clear(mid) >= 0 else (lo, mid)
            thumb_clear(lo)
        centre = p + n * (size[thin] + GAP) + slide
        spec = Spec(**{**spec.__dict__, "size": tuple(size)})
    b.set_primitive(spec.kind, spec.size, centre, quat)

    for finger, (abd, flex) in joints.items():
        mode = spec.fingers.get(finger)
        if finger == "thumb" or mode in (None, "open", "curl"):
            continue
        q = close_finger(hand, b, q, finger, flex, mode)

    for finger, (abd, flex) in joints.items():
        if finger != "thumb":
            q = release_finger(hand, b, q, finger, flex)

    thumb_err = None
    if spec.place != "palm":
        thumb_err = thumb_gap(hand, b, q)
    elif spec.thumb != "open":
        b.fk(q)
        if spec.thumb == "opposite":
            fingers_touching = [p for p, body in _contacts(hand, b, q) if body not in hand.config.fingers["thumb"].contact_bodies]
            c = np.mean(fingers_touching, axis=0) if fingers_touching else centre + to_root([0, 0, 1])
            target = b.surface_point(centre - c) if spec.kind != "capsule" else \
                b.surface_point(unit_orthogonal(centre - c, b.R[:, 2]))
        else:
            direction = to_root([float(v) for v in spec.thumb[4:].split(",")])
            along = None
            if spec.kind == "capsule" and spec.thumb_y is not None:
                along = float(np.dot(palm_pos + to_root([0, spec.thumb_y, 0]) - centre, b.R[:, 2]))
                direction = unit_orthogonal(direction, b.R[:, 2])
            target = b.surface_point(direction, along)
        q_thumb, thumb_err = pose_thumb(hand, b, q, thumb_idx, target, touch=spec.thumb_touch)
        q = q_thumb
    q = hand.constrain(q)
    contacts = _contacts(hand, b, q, with_normals=True)
    # A finger's base link (its first contact body) touching is incidental to the grasp type; drop
    # it when another link of that finger touches, so the contact set stays compact (it is still
    # checked for penetration through the collider samples).
    touching = {body for _, body, _ in contacts}
    incidental = {cfg.contact_bodies[0] for cfg in hand.config.fingers.values()
                  if cfg.contact_bodies[0] in touching and len(touching & set(cfg.contact_bodies)) > 1}
    contacts = [c for c in contacts if c[1] not in incidental]
    contacts = [(p, body, separating_normal(hand, q, body, p, n)) for p, body, n in contacts]
    groups = hand.contact_groups()
    touched = sorted({g for g, bodies in groups.items() for _, body, _ in contacts if body in bodies},
                     key=list(groups).index)
    gt = taxonomy.grasp_type(spec.feix_id)
    tpl = Template(
        hand=hand.name, feix_id=gt.id, name=gt.name, generation=0, q=[float(x) for x in q],
        contacts=[Contact(body=body, point=tuple(p), normal=tuple(n)) for p, body, n in contacts],
        required_groups=touched,
        source=f"scenes/templates/make_templates.py ({spec.kind} {list(spec.size)}, {spec.place})",
        reference_object=ReferenceObject(kind=spec.kind, size=[float(s) for s in spec.size],
                                         pos=tuple(float(x) for x in centre), quat=tuple(float(x) for x in quat)),
    )
    return tpl, thumb_err


def separating_normal(hand, q, body, point, normal, step=2e-3):
    """``normal`` if stepping along it leaves the hand collider, else the collider's outward
    normal at ``point`` (finite-difference gradient): flat-on-flat contacts can give a primitive
    normal that is tangent to the hand surface at the contact."""
    geo = HandGeometry(hand)
    geo.set_q(q)
    if geo.body_distance(body, (point + step * normal)[None])[0] > 0.5 * step:
        return normal
    h = 1e-4
    grad = np.array([(geo.body_distance(body, (point + h * e)[None])[0]
                      - geo.body_distance(body, (point - h * e)[None])[0]) / (2 * h) for e in np.eye(3)])
    return grad / np.linalg.norm(grad)


def _capsule_quat(axis):
    """Quaternion turning +z onto ``axis``."""
    q = np.zeros(4)
    mujoco.mju_quatZ2Vec(q, np.asarray(axis, float))
    return q


def _frame_quat(axis, hint, axis_index, hint_index):
    """Quaternion of :func:`~dexfactory.scene.frames.frame_from_axes` (MuJoCo's conversion, whose
    sign the shipped templates were written with)."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, frame_from_axes(axis, hint, axis_index, hint_index).reshape(-1))
    return q


def _collider_samples(b, g):
    """Dense points (N, 3) on the surface of collider geom ``g`` (capsule / box / sphere), root frame."""
    m, d = b.model, b.data
    size = m.geom_size[g]
    ang = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
        u = np.linspace(-1, 1, 9)
        faces = []
        for k in range(3):
            i, j = [a for a in range(3) if a != k]
            uu, vv = np.meshgrid(u, u)
            for sign in (-1, 1):
                f = np.zeros((uu.size, 3))
                f[:, i], f[:, j], f[:, k] = uu.ravel() * size[i], vv.ravel() * size[j], sign * size[k]
                faces.append(f)
        local = np.concatenate(faces)
    else:
        r, h = size[0], (size[1] if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE else 0.0)
        ring = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], -1) * r
        local = [ring + [0, 0, z] for z in np.linspace(-h, h, 11)]
        for lat in np.linspace(0.25, 1.0, 4) * np.pi / 2:   # hemispherical ends
            cap = np.stack([np.cos(ang) * np.cos(lat), np.sin(ang) * np.cos(lat), np.full_like(ang, np.sin(lat))], -1) * r
            local += [cap + [0, 0, h], cap * [1, 1, -1] - [0, 0, h]]
        local = np.concatenate(local)
    return local @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]


def _patch_centre(b, g, d_min, p_hand):
    """The middle of a collider's contact patch: a link lying along a face or a cylinder touches
    along a line, where ``mj_geomDistance`` returns an arbitrary end; the middle is what an
    object shorter than the reference primitive can still match. A sphere touches at a point."""
    if b.kind == "sphere":
        return p_hand
    pts = _collider_samples(b, g)
    dist = b.sdf(pts)
    near = pts[dist <= max(d_min, dist.min()) + PATCH]
    if len(near) < 2 or np.ptp(near, axis=0).max() < 2e-3:
        return p_hand
    return near[np.argmin(np.linalg.norm(near - near.mean(axis=0), axis=1))]


def _contacts(hand, b, q, with_normals=False):
    """(point, body[, normal]) for every hand body within TOUCH of the primitive."""
    b.fk(q)
    best = {}
    for g in b.colliders:
        d, fromto = b.dist(g)
        body = b.body_of[g]
        if -DEEP <= d <= TOUCH and (body not in best or d < best[body][0]):
            best[body] = (d, g, fromto[:3].copy())
    out = []
    for body, (d, g, p_hand) in best.items():
        p_hand = _patch_centre(b, g, d, p_hand)
        if with_normals:
            out.append((p_hand, body, b.inward_normal(p_hand)))
        else:
            out.append((p_hand, body))
    return out


def hand_specs(hand) -> list[Spec]:
    """The specs of a loaded hand: :func:`specs_for` with its fingers and, when there is one, the
    ``template_specs.yaml`` beside its ``hand.yaml``.

    Args:
      hand: the hand (``scene.load_hand``).

    Returns:
      One :class:`Spec` per grasp type the hand gets.
    """
    overrides = Path(hand.root) / SPEC_OVERRIDES
    return specs_for(hand.name, hand.fingers, overrides if overrides.is_file() else None)


def make_templates(hand_name: str, out: str | Path | None = None, types: Sequence[int] | None = None,
                   on_template: Callable[[Template, Path, float | None], None] = lambda t, p, e: None,
                   on_reject: Callable[[Template, list[str]], None] = lambda t, problems: None) -> list[Path]:
    """Build and write the generation-0 templates of a hand; the quality gate
    (:func:`~dexfactory.synth.templates.template_gate`) rejects a template before it is written.

    Args:
      hand_name: a shipped hand's name, a hand directory or its ``hand.yaml``.
      out: directory to write to (default: :func:`~dexfactory.synth.templates.hand_template_dir`,
        the shipped ``scenes/templates/<hand>/`` or ``templates/`` beside the hand's ``hand.yaml``).
      types: Feix ids to build (default: every spec).
      on_template: called with (template, path, thumb target miss in m or None) after each write.
      on_reject: called with (template, what is wrong) for each template not written: the loader's
        checks (:func:`~dexfactory.synth.templates.check_template`) or the quality gate failed.

    Returns:
      The written paths, in spec order.

    Raises:
      ConfigError: ``types`` names a type without a spec; the hand's ``template_specs.yaml`` is invalid.
    """
    hand = load_hand(hand_name)
    specs = hand_specs(hand)
    if types is not None:
        unknown = sorted(set(types) - {s.feix_id for s in specs})
        if unknown:
            raise ConfigError(f"--types: no template spec for Feix ids {unknown} on hand {hand.name!r}; specs exist "
                              f"for {sorted(s.feix_id for s in specs)} (dexfactory/synth/make_templates.py SPECS, "
                              f"and {SPEC_OVERRIDES} beside the hand.yaml)")
        specs = [s for s in specs if s.feix_id in set(types)]
    out = hand_template_dir(hand, out)
    geo = HandGeometry(hand)
    paths = []
    for spec in specs:
        tpl, thumb_err = build(hand, spec)
        try:  # the loader's checks (contacts on the colliders, limits, the reference object) ...
            check_template(tpl, hand, str(out / file_name(tpl)), geo, gate=False)
        except ConfigError as exc:
            on_reject(tpl, [str(exc)])
            continue
        problems = template_gate(tpl, hand, geo)  # ... then the quality gate
        if problems:
            on_reject(tpl, problems)
            continue
        path = save_template(tpl, directory=out)
        on_template(tpl, path, thumb_err)
        paths.append(path)
    return paths


def compare_templates(made: Template, shipped: Template, tol: float = 1e-5) -> list[str]:
    """Where a regenerated template differs from the shipped one.

    The writer rounds q and contacts to 6 decimals (and leaves the reference object's pose
    unrounded), so values within ``tol`` count as equal: last-digit float noise across
    machines is not a change.

    Args:
      made: the regenerated template.
      shipped: the shipped template of the same type.
      tol: absolute tolerance on q (rad), contact points (m), normals and the reference object.

    Returns:
      One line per difference (empty: the same template).
    """
    out = []
    a, b = made.model_dump(mode="json"), shipped.model_dump(mode="json")
    for key in sorted(set(a) | set(b)):
        va, vb = a.get(key), b.get(key)
        if key == "q":
            err = np.max(np.abs(np.subtract(va, vb))) if len(va) == len(vb) else np.inf
            if err > tol:
                out.append(f"q differs by up to {err:.2e} rad")
        elif key == "contacts":
            if [c["body"] for c in va] != [c["body"] for c in vb]:
                out.append(f"contact bodies {[c['body'] for c in va]} vs {[c['body'] for c in vb]}")
                continue
            for i, (ca, cb) in enumerate(zip(va, vb)):
                for f, unit in (("point", "m"), ("normal", "")):
                    err = np.max(np.abs(np.subtract(ca[f], cb[f])))
                    if err > tol:
                        out.append(f"contacts.{i} ({ca['body']}) {f} differs by {err:.2e} {unit}".rstrip())
        elif key == "reference_object" and va and vb:
            for f in sorted(set(va) | set(vb)):
                fa, fb = va.get(f), vb.get(f)
                numeric = isinstance(fa, list) and isinstance(fb, list) and len(fa) == len(fb)
                if (np.max(np.abs(np.subtract(fa, fb))) > tol) if numeric else fa != fb:
                    out.append(f"reference_object.{f}: {fa} vs {fb}")
        elif va != vb:
            out.append(f"{key}: {va!r} vs {vb!r}")
    return out


def check_templates(hand_name: str, out: str | Path, types: Sequence[int] | None = None,
                    tol: float = 1e-5) -> dict[str, list[str]]:
    """Regenerate a hand's templates into ``out`` and compare each with the shipped file.

    Args:
      hand_name: as :func:`make_templates`.
      out: a scratch directory for the regenerated files.
      types: Feix ids to check (default: every spec).
      tol: as :func:`compare_templates`.

    Returns:
      ``{file name: differences}`` for every regenerated template (an empty list = reproduced;
      a shipped file that is missing, or a template the quality gate rejects, shows as a difference).
    """
    hand = load_hand(hand_name)
    shipped_dir = hand_template_dir(hand)
    report = {}

    def rejected(tpl, problems):
        report[f"{tpl.slug}.yaml"] = [f"rejected by the quality gate: {p}" for p in problems]

    for path in make_templates(hand_name, out, types, on_reject=rejected):
        shipped = shipped_dir / path.name
        if not shipped.exists():
            report[path.name] = [f"no shipped {shipped}"]
            continue
        made, kept = read_template(path), read_template(shipped)
        diffs = compare_templates(made, kept, tol)
        if diffs and patch_tie(made, kept, tol):
            diffs.append(PATCH_TIE_NOTE)
        report[path.name] = diffs
    return report


PATCH_TIE_NOTE = ("only contact points (and their normals) moved, each to another point of the same body that touches the reference "
                  "primitive: a tie between samples of a contact patch, which float noise in the solvers breaks "
                  "(docs/architecture.md, templates)")


def patch_tie(made: Template, shipped: Template, tol: float = 1e-5) -> bool:
    """Whether ``shipped`` differs from ``made`` only where a contact patch's middle is a tie: the
    same q, bodies and reference primitive (within ``tol``), and every moved contact point of the
    shipped file still on that primitive's surface (within :data:`TOUCH`), i.e. another sample of
    the same patch (:func:`_patch_centre`).

    Args:
      made: the regenerated template.
      shipped: the shipped template of the same type.
      tol: as :func:`compare_templates`.

    Returns:
      True if every difference is such a move.
    """
    ref = made.reference_object
    if ref is None or shipped.reference_object is None or [c.body for c in made.contacts] != \
            [c.body for c in shipped.contacts] or len(made.q) != len(shipped.q):
        return False
    if np.max(np.abs(np.subtract(made.q, shipped.q))) > tol or any(
            line.startswith("reference_object") for line in compare_templates(made, shipped, tol)):
        return False
    moved = [b.point for a, b in zip(made.contacts, shipped.contacts)
             if np.max(np.abs(np.subtract(a.point, b.point))) > tol]
    return bool(moved) and bool(np.all(np.abs(ref.signed_distance(np.asarray(moved))) <= TOUCH))
