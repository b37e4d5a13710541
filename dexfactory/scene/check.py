"""``dexfactory hands check DIR|NAME``: every convention a hand must follow, each problem named.

:func:`~dexfactory.scene.hands.load_hand` stops at the first thing wrong; a user bringing their
own hand wants the whole list at once, so :func:`check_hand` collects: ``hand.yaml`` against its
schema, the MJCF compiling to a non-empty model, every body / site / joint name (a missing body
lists the bodies the MJCF has), primitive colliders (sphere / capsule / box) in the collider
group on every contact body, tip sites on the fingertip pad (on the distal collider's surface,
off its axis), a palm frame on the palm's surface facing out of it, the fingers the template
generator needs (a thumb and one other), one position actuator per joint in joint order, per-joint servo gains that one
``actuator.kp`` would overwrite, and the MJCF's tendons and equalities (modelled as a declared
coupling, or warned about: never silently dropped).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from dexfactory.errors import DexfactoryError, UnknownNameError
from dexfactory.scene.assemble import COLLIDER_GROUP
from dexfactory.scene.hands import HAND_YAML, HandConfig, joint_equalities, list_hands, load_hand
from dexfactory.scene.hands import LIMIT_TOLERANCE, _hand_joint_ids, _names
from dexfactory.yamlconfig import load_model

# The template generator (dexfactory.synth.make_templates) needs a finger named thumb and at least
# one other; the others, in hand.yaml order, play its index, middle and ring (finger_roles).
GENERATOR_ROLES = ("index", "middle", "ring")
PRIMITIVE_COLLIDERS = {int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere", int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
                       int(mujoco.mjtGeom.mjGEOM_BOX): "box"}
PAD_TOLERANCE = 1.5e-3     # m: a tip site this close to its distal collider's surface is on the pad
PALM_TOLERANCE = 5e-3      # m: the palm frame origin this close to the palm colliders' surface


@dataclass
class HandCheck:
    """What :func:`check_hand` found: ``problems`` make the hand unusable, ``warnings`` do not."""

    source: str
    problems: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems


def _yaml_path(name_or_path: str | Path) -> Path | None:
    path = Path(name_or_path).expanduser()
    if isinstance(name_or_path, str) and name_or_path in list_hands():
        from dexfactory.resources import tree

        return tree("scenes") / "hands" / name_or_path / HAND_YAML
    if path.is_dir():
        return path / HAND_YAML
    if path.is_file():
        return path
    return None


def check_hand(name_or_path: str | Path) -> HandCheck:
    """Check a hand directory, ``hand.yaml`` path or shipped hand name against every convention.

    Args:
      name_or_path: a shipped hand's name, a hand directory or its ``hand.yaml``.

    Returns:
      A :class:`HandCheck`; ``ok`` when there are no problems.

    Raises:
      UnknownNameError: ``name_or_path`` is neither a shipped hand nor an existing path.
    """
    yaml_path = _yaml_path(name_or_path)
    if yaml_path is None:
        raise UnknownNameError(
            f"{str(name_or_path)!r} is neither a shipped hand ({', '.join(list_hands())}) nor a directory or "
            f"{HAND_YAML} path; pass one of these"
        )
    report = HandCheck(source=str(yaml_path))
    if not yaml_path.is_file():
        report.problems.append(f"{yaml_path}: no {HAND_YAML}; a hand directory needs one (see docs/architecture.md, 'Hands')")
        return report
    try:
        config = load_model(yaml_path, HandConfig)
    except DexfactoryError as exc:
        report.problems.append(str(exc))
        return report
    mjcf = (yaml_path.parent / config.mjcf).resolve()
    if not mjcf.is_file():
        report.problems.append(f"{yaml_path}: field 'mjcf': {mjcf} does not exist; fix the file name")
        return report
    try:
        model = mujoco.MjSpec.from_file(str(mjcf)).compile()
    except Exception as exc:  # mujoco raises ValueError (parse) or its own errors (compile)
        report.problems.append(f"{mjcf}: the MJCF does not load or compile: {exc}")
        return report
    if model.nbody <= 1 or model.njnt == 0 or model.ngeom == 0:
        report.problems.append(
            f"{mjcf}: the MJCF compiles to an empty model ({model.nbody - 1} bodies, {model.njnt} joints, "
            f"{model.ngeom} geoms besides the world); is it the hand's file, or does it <include> one that is missing?"
        )
        return report
    where = str(yaml_path)
    _check_names(config, model, where, report)
    _check_joints(config, model, where, report)
    _check_colliders(config, model, where, report)
    _check_tip_sites(config, model, where, report)
    _check_palm_frame(config, model, where, report)
    _check_generator_fingers(config, where, report)
    _check_actuators(config, model, where, report)
    _check_couplings(config, model, where, report)
    if report.ok:
        try:
            load_hand(yaml_path)
        except DexfactoryError as exc:  # anything the loader rejects that the checks above missed
            report.problems.append(str(exc))
    return report


# ----------------------------------------------------------------------------- the checks


def _body_list(model) -> str:
    return ", ".join(n for n in _names(model, mujoco.mjtObj.mjOBJ_BODY, model.nbody)[1:])


def _check_names(config: HandConfig, model, where: str, report: HandCheck) -> None:
    bodies = set(_names(model, mujoco.mjtObj.mjOBJ_BODY, model.nbody))
    sites = _names(model, mujoco.mjtObj.mjOBJ_SITE, model.nsite)
    refs = [("root_body", config.root_body)]
    refs += [(f"fingers.{f}.contact_bodies", b) for f, cfg in config.fingers.items() for b in cfg.contact_bodies]
    refs += [("palm_contact_bodies", b) for b in config.palm_contact_bodies]
    refs += [(f"tactile_sensors.{i}.body", p.body) for i, p in enumerate(config.tactile_sensors)]
    for fld, body in refs:
        if body not in bodies:
            report.problems.append(f"{where}: field '{fld}': body {body!r} is not in the MJCF; its bodies are: {_body_list(model)}")
    for f, cfg in config.fingers.items():
        if cfg.tip_site not in sites:
            report.problems.append(
                f"{where}: field 'fingers.{f}.tip_site': site {cfg.tip_site!r} is not in the MJCF; its sites are: "
                f"{', '.join(sites) or 'none'} (add a <site> on the fingertip pad)"
            )
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, config.root_body)
    if root >= 0 and (model.body_parentid[root] != 0 or model.body_jntnum[root] != 0):
        report.problems.append(f"{where}: field 'root_body': {config.root_body!r} must be a child of the world with no joint")
    if not config.palm_contact_bodies:
        report.problems.append(f"{where}: field 'palm_contact_bodies' is empty; name the palm's body (power grasps touch it)")


def _check_joints(config: HandConfig, model, where: str, report: HandCheck) -> None:
    jids = _hand_joint_ids(model)
    mjcf_joints = [model.joint(j).name for j in jids]
    yaml_joints = [j.name for j in config.joints]
    missing = [n for n in yaml_joints if n not in mjcf_joints]
    extra = [n for n in mjcf_joints if n not in yaml_joints]
    if missing:
        report.problems.append(f"{where}: field 'joints': {missing} are not joints of the MJCF (it has {mjcf_joints})")
    if extra:
        report.problems.append(f"{where}: field 'joints': the MJCF joints {extra} are missing from hand.yaml; add them")
    if not missing and not extra and mjcf_joints != yaml_joints:
        report.problems.append(f"{where}: field 'joints': list them in MJCF (qpos) order: {mjcf_joints}")
    for i, limit in enumerate(config.joints):
        if limit.name not in mjcf_joints:
            continue
        jid = jids[mjcf_joints.index(limit.name)]
        if not model.jnt_limited[jid]:
            report.problems.append(f"{where}: joint {limit.name!r} has no range in the MJCF; give it range=")
            continue
        lo, hi = model.jnt_range[jid]
        if abs(lo - limit.lower) > LIMIT_TOLERANCE or abs(hi - limit.upper) > LIMIT_TOLERANCE:
            report.problems.append(
                f"{where}: field 'joints.{i}' ({limit.name}): limits [{limit.lower}, {limit.upper}] disagree with the "
                f"MJCF range [{lo:.4f}, {hi:.4f}]"
            )


def _colliders_of(model, body: int) -> list[int]:
    return [g for g in range(model.ngeom) if model.geom_bodyid[g] == body and model.geom_group[g] == COLLIDER_GROUP]


def _check_colliders(config: HandConfig, model, where: str, report: HandCheck) -> None:
    contact = [(f"fingers.{f}.contact_bodies", b) for f, cfg in config.fingers.items() for b in cfg.contact_bodies]
    contact += [("palm_contact_bodies", b) for b in config.palm_contact_bodies]
    for fld, name in contact:
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if bid < 0:
            continue
        geoms = _colliders_of(model, bid)
        if not geoms:
            others = sorted({int(model.geom_group[g]) for g in range(model.ngeom) if model.geom_bodyid[g] == bid})
            report.problems.append(
                f"{where}: field '{fld}': body {name!r} has no collider in geom group {COLLIDER_GROUP} "
                f"(its geoms are in groups {others or 'none'}); add a sphere/capsule/box with group=\"{COLLIDER_GROUP}\""
            )
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, config.root_body)
    for g in range(model.ngeom):
        if model.geom_group[g] != COLLIDER_GROUP or (root >= 0 and model.body_rootid[model.geom_bodyid[g]] != root):
            continue
        gname = model.geom(g).name or f"geom {g}"
        body = model.body(model.geom_bodyid[g]).name
        kind = int(model.geom_type[g])
        if kind not in PRIMITIVE_COLLIDERS:
            report.problems.append(
                f"collider {gname!r} on body {body!r} is a "
                f"{mujoco.mjtGeom(kind).name.removeprefix('mjGEOM_').lower()} collider; the geometry kernel and the "
                f"tactile proxies take sphere, capsule and box colliders only (replace it, keep meshes for visuals)"
            )
        if model.geom_contype[g] or model.geom_conaffinity[g]:
            report.warnings.append(
                f"collider {gname!r} on {body!r} has contype/conaffinity set; the scene assembly pairs hand and "
                f"object explicitly, so set both to 0 (self-collisions would otherwise act in the tests)"
            )


def _check_tip_sites(config: HandConfig, model, where: str, report: HandCheck) -> None:
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    for f, cfg in config.fingers.items():
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, cfg.tip_site)
        if sid < 0:
            continue
        body = int(model.site_bodyid[sid])
        distal = cfg.contact_bodies[-1]
        if model.body(body).name != distal:
            report.problems.append(
                f"{where}: field 'fingers.{f}.tip_site': {cfg.tip_site!r} is on body {model.body(body).name!r}, not on "
                f"the finger's last contact body {distal!r}"
            )
            continue
        geoms = _colliders_of(model, body)
        if not geoms:
            continue
        p = data.site_xpos[sid]
        best = None
        for g in geoms:
            d, axis_d, radius = _surface_distance(model, data, g, p)
            if best is None or abs(d) < abs(best[0]):
                best = (d, axis_d, radius, g)
        d, axis_d, radius, g = best
        if abs(d) > PAD_TOLERANCE:
            report.problems.append(
                f"{where}: field 'fingers.{f}.tip_site': {cfg.tip_site!r} is {d * 1e3:+.1f} mm from the surface of "
                f"{distal!r}'s collider (tolerance {PAD_TOLERANCE * 1e3:.1f} mm); put it on the fingertip pad"
            )
        elif axis_d is not None and axis_d < 0.5 * radius:
            report.problems.append(
                f"{where}: field 'fingers.{f}.tip_site': {cfg.tip_site!r} lies on the capsule's axis (at its end cap); "
                f"move it to the palmar side of the capsule, radius {radius * 1e3:.1f} mm off the axis: the pad normal "
                f"is read from the axis to the site"
            )


def _surface_distance(model, data, g: int, p: np.ndarray) -> tuple[float, float | None, float]:
    """Signed distance of ``p`` to collider ``g``; for a capsule also its distance to the axis."""
    R = data.geom_xmat[g].reshape(3, 3)
    local = R.T @ (p - data.geom_xpos[g])
    size = model.geom_size[g]
    kind = int(model.geom_type[g])
    if kind == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
        axis_d = float(np.linalg.norm(local[:2]))
        foot = np.array([0.0, 0.0, np.clip(local[2], -size[1], size[1])])
        return float(np.linalg.norm(local - foot) - size[0]), axis_d, float(size[0])
    if kind == int(mujoco.mjtGeom.mjGEOM_SPHERE):
        return float(np.linalg.norm(local) - size[0]), None, float(size[0])
    if kind == int(mujoco.mjtGeom.mjGEOM_BOX):
        q = np.abs(local) - size[:3]
        return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0)), None, 0.0
    return float("inf"), None, 0.0


def _check_palm_frame(config: HandConfig, model, where: str, report: HandCheck) -> None:
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, config.root_body)
    palm = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in config.palm_contact_bodies]
    geoms = [g for b in palm if b >= 0 for g in _colliders_of(model, b) if int(model.geom_type[g]) in PRIMITIVE_COLLIDERS]
    if root < 0 or not geoms:
        return
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    R_root, p_root = data.xmat[root].reshape(3, 3), data.xpos[root]
    R_palm = np.zeros(9)
    mujoco.mju_quat2Mat(R_palm, np.asarray(config.palm_frame.quat, float))
    origin = p_root + R_root @ np.asarray(config.palm_frame.pos, float)
    normal = R_root @ R_palm.reshape(3, 3)[:, 2]

    def dist(p):
        return min(_surface_distance(model, data, g, p)[0] for g in geoms)

    d0 = dist(origin)
    if abs(d0) > PALM_TOLERANCE:
        report.problems.append(
            f"{where}: field 'palm_frame.pos': {list(config.palm_frame.pos)} is {d0 * 1e3:+.1f} mm from the surface of "
            f"the palm colliders ({', '.join(config.palm_contact_bodies)}); put the grasp frame on the palm face "
            f"(tolerance {PALM_TOLERANCE * 1e3:.0f} mm)"
        )
    elif dist(origin + 0.01 * normal) < dist(origin - 0.01 * normal):
        report.problems.append(
            f"{where}: field 'palm_frame.quat': its +z points into the palm; it must point out of the palm face, "
            f"the side the fingers close toward"
        )


def _check_generator_fingers(config: HandConfig, where: str, report: HandCheck) -> None:
    others = [f for f in config.fingers if f != "thumb"]
    if "thumb" not in config.fingers or not others:
        report.problems.append(
            f"{where}: field 'fingers': the template generator (dexfactory templates make) needs a finger named thumb "
            f"(the one opposing the others) and at least one other (it has: {', '.join(config.fingers) or 'none'}); "
            "rename the opposing finger 'thumb'"
        )
        return
    roles = ", ".join(f"{f} as the {r}" for r, f in zip(GENERATOR_ROLES, others) if f != r)
    if roles:
        report.notes.append(f"the template generator poses {roles} (fingers in hand.yaml order)")
    extra = others[len(GENERATOR_ROLES):]
    if extra:
        report.notes.append(f"fingers {', '.join(extra)}: the template generator poses them as it poses the ring finger")
    missing = GENERATOR_ROLES[len(others):]
    if missing:
        report.notes.append(f"{len(others)} finger(s) besides the thumb: the template generator builds no pinch that "
                            f"needs a {' or '.join(missing)} finger, and closes the power grasps without one")


def _check_actuators(config: HandConfig, model, where: str, report: HandCheck) -> None:
    joints = [j.name for j in config.joints]
    if model.nu != len(joints):
        report.problems.append(
            f"{where}: the MJCF has {model.nu} actuators; it needs one position actuator per joint ({len(joints)}) "
            f"in hand.yaml joint order"
        )
    targets = []
    for a in range(model.nu):
        on_joint = int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT)
        target = model.joint(model.actuator_trnid[a, 0]).name if on_joint else None
        targets.append(target)
        if not on_joint:
            kind = mujoco.mjtTrn(int(model.actuator_trntype[a])).name.removeprefix("mjTRN_").lower()
            report.problems.append(
                f"actuator {model.actuator(a).name!r} drives a {kind}, not a joint; dexfactory drives each joint with "
                f"its own position actuator (model a tendon-driven coupling as an equality and declare it in 'couplings')"
            )
        elif a < len(joints) and target != joints[a]:
            report.problems.append(f"actuator {a} ({model.actuator(a).name!r}) drives {target!r}, expected {joints[a]!r}")
        # a position servo: gain kp, bias -kp * q
        if on_joint and not (model.actuator_gainprm[a, 0] > 0 and abs(model.actuator_biasprm[a, 1] + model.actuator_gainprm[a, 0]) < 1e-9):
            report.problems.append(f"actuator {model.actuator(a).name!r} is not a position servo; use <position>")
    act = config.actuator
    for what, col, value in (("kp", lambda a: model.actuator_gainprm[a, 0], act.kp),
                             ("forcerange", lambda a: np.max(np.abs(model.actuator_forcerange[a])), act.forcerange)):
        overwritten = {}
        for a, target in enumerate(targets):
            if target is None or target not in joints:
                continue
            own = getattr(act.per_joint.get(target), what, None) if target in act.per_joint else None
            mjcf_value = float(col(a))
            if own is None and mjcf_value > 0 and abs(mjcf_value - value) > 1e-9:
                overwritten[target] = mjcf_value
        if overwritten:
            shown = ", ".join(f"{j}: {v:g}" for j, v in list(overwritten.items())[:6])
            more = f" (+{len(overwritten) - 6} more)" if len(overwritten) > 6 else ""
            report.warnings.append(
                f"{where}: field 'actuator.{what}': {value:g} overwrites the MJCF's per-joint {what} ({shown}{more}); "
                f"list the ones to keep under actuator.per_joint"
            )


def _check_couplings(config: HandConfig, model, where: str, report: HandCheck) -> None:
    declared = {(c.joint, c.follows): c for c in config.couplings}
    held = {h.name for h in config.held_joints}
    seen = set()
    for j1, j2, coef in joint_equalities(model):
        if j2 is None:
            report.warnings.append(
                f"the MJCF holds joint {j1!r} at {coef[0]:g} with an equality; declare it in 'held_joints' so templates "
                f"and retargeting hold it too" if j1 not in held else f"joint {j1!r}: held twice (MJCF and held_joints)"
            )
            continue
        seen.add((j1, j2))
        if (j1, j2) in declared:
            report.notes.append(f"coupling {j1} = {coef[1]:g} * {j2} + {coef[0]:g}: modelled (MJCF equality, hand.yaml couplings)")
        else:
            report.problems.append(
                f"{where}: field 'couplings': the MJCF couples {j1} to {j2} (polycoef {list(np.round(coef, 4))}) with an "
                f"equality that hand.yaml does not declare; add {{joint: {j1}, follows: {j2}, ratio: {coef[1]:g}}}"
            )
    for (j1, j2) in declared:
        if (j1, j2) not in seen:
            report.problems.append(
                f"{where}: field 'couplings': {j1} follows {j2} in hand.yaml, but the MJCF has no equality for it; add "
                f'<equality><joint joint1="{j1}" joint2="{j2}" polycoef="0 1 0 0 0"/></equality>'
            )
    for e in range(model.neq):
        kind = int(model.eq_type[e])
        if kind != int(mujoco.mjtEq.mjEQ_JOINT):
            name = model.equality(e).name or f"equality {e}"
            report.warnings.append(
                f"MJCF {mujoco.mjtEq(kind).name.removeprefix('mjEQ_').lower()} equality {name!r}: kept in the simulated "
                f"model, but templates and retargeting do not know it"
            )
    for t in range(model.ntendon):
        name = model.tendon(t).name or f"tendon {t}"
        adr, num = int(model.tendon_adr[t]), int(model.tendon_num[t])
        joints = [model.joint(model.wrap_objid[w]).name for w in range(adr, adr + num)
                  if int(model.wrap_type[w]) == int(mujoco.mjtWrap.mjWRAP_JOINT)]
        driven = any(int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_TENDON) and model.actuator_trnid[a, 0] == t
                     for a in range(model.nu))
        report.warnings.append(
            f"MJCF tendon {name!r} (joints {', '.join(joints) or 'none'})"
            + (" is driven by an actuator" if driven else "")
            + ": kept in the simulated model, but templates and retargeting treat those joints as independent; "
            "model a fixed coupling as an equality (joint1 = ratio * joint2) and declare it in 'couplings'"
        )
