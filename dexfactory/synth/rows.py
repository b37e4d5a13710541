"""A chunk's grasp rows: stage 2, validation and tactile results -> the grasp record
(``dexfactory.data.record``), through its builder, so the job writes only declared columns."""

from __future__ import annotations

import mujoco
import numpy as np

from dexfactory import __version__
from dexfactory.data.record import build_record
from dexfactory.synth.refine import RefineResult
from dexfactory.synth.templates import Template, template_id
from dexfactory.validate.disturbance import ValidationResult

CODE_VERSION = __version__
LOST = 1e3  # stored displacement / rotation of a push whose object was lost (non-finite)


def body_names(model: mujoco.MjModel, bodies: np.ndarray) -> np.ndarray:
    """Names of body ids (any shape; -1 = padding -> ``""``).

    Args:
      model: the scene model the ids index.
      bodies: integer body ids.

    Returns:
      A ``str`` array of the same shape.
    """
    flat = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(b)) or "" if b >= 0 else "" for b in bodies.ravel()]
    return np.array(flat, dtype=object).reshape(bodies.shape).astype(str)


def grasp_rows(*, hand: str, obj, scale: float, grasp_type: np.ndarray, templates: list[Template],
               ref: RefineResult, val: ValidationResult | None, depth: np.ndarray, contact: np.ndarray,
               seed: int, replicas: int, model: mujoco.MjModel) -> dict[str, np.ndarray]:
    """The record rows of one chunk's accepted candidates.

    Args:
      hand: hand name.
      obj: the object asset of the chunk.
      scale: its scale.
      grasp_type: (N,) Feix ids.
      templates: (N,) the template each grasp was refined from.
      ref: stage 2's result, rows of the accepted candidates only (``RefineResult.take``).
      val: the validation of those rows, or None when there are none.
      depth: (N, S, H, W) tactile depth ((N, 0, 0, 0) without tactile).
      contact: (N, S, H, W) tactile contact maps.
      seed: the job seed.
      replicas: randomised replicas per grasp (the width of ``replica_success``).
      model: the refinement scene's model (names the measured contact bodies).

    Returns:
      ``{column: array}`` of every record column (``data.record.RECORD``).
    """
    n = len(grasp_type)
    if val is None:
        val = ValidationResult(success=np.zeros(0, bool), soft_success=np.zeros(0), disp=np.zeros((0, 6)),
                               rot_deg=np.zeros((0, 6)), replica_success=np.zeros((0, replicas), bool), params={})
    return build_record(
        n,
        hand=hand, object_id=obj.id, object_category=obj.category, object_scale=scale,
        grasp_type=grasp_type,
        root_pos=ref.root_pos, root_quat=ref.root_quat,
        pregrasp_q=ref.pregrasp_q, grasp_q=ref.grasp_q, squeeze_q=ref.squeeze_q,
        success=val.success, soft_success=val.soft_success,
        disp=np.where(np.isfinite(val.disp), val.disp, LOST), rot_deg=np.where(np.isfinite(val.rot_deg), val.rot_deg, LOST),
        q1=ref.q1, n_contacts=ref.n_contacts, finger_contacts=ref.finger_contacts,
        max_penetration=ref.max_penetration, qp_residual=ref.qp_residual,
        tactile_depth=depth, tactile_contact=contact,
        seed=seed,
        template_id=np.array([template_id(t) for t in templates], dtype=str).reshape(n),
        generation=np.array([t.generation for t in templates], dtype=np.int32).reshape(n),
        code_version=CODE_VERSION,
        contact_body=body_names(model, ref.contact_body), contact_pos=ref.contact_pos, contact_normal=ref.contact_normal,
        pregrasp_clearance=ref.pregrasp_clearance,
        replica_success=val.replica_success,
    )
