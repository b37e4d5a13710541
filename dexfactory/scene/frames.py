"""Rigid-frame arithmetic (wxyz quaternions, as MuJoCo), batched over leading axes: every rotation
helper of the package lives here, numpy first and the JAX twins (``*_jax``) at the end.

Written out rather than taken from scipy because scipy's ``Rotation`` is xyzw, not batched over
arbitrary leading axes and not traceable by JAX; these are the few formulas every stage needs.
The JAX functions import JAX lazily, so ``scene/`` loads without it.
"""

from __future__ import annotations

import numpy as np


def _as(x, xp):
    return np.asarray(x, dtype=np.float64) if xp is np else xp.asarray(x)


def quat_to_mat(quat, xp=np):
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) wxyz (normalised first).

    Args:
      quat: (..., 4) wxyz quaternions.
      xp: the array module, ``numpy`` (float64) or ``jax.numpy`` (traceable, its default float).

    Returns:
      (..., 3, 3) rotation matrices.
    """
    q = _as(quat, xp)
    q = q / xp.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return xp.stack(
        [
            xp.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            xp.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            xp.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def quat_conj(quat: np.ndarray, xp=np) -> np.ndarray:
    """Conjugate (the inverse of a unit quaternion), (..., 4).

    Args:
      quat: (..., 4) wxyz quaternions.
      xp: the array module (``numpy`` or ``jax.numpy``).

    Returns:
      (..., 4) conjugates.
    """
    return _as(quat, xp) * np.array([1.0, -1.0, -1.0, -1.0])


def quat_mul(a: np.ndarray, b: np.ndarray, xp=np) -> np.ndarray:
    """Hamilton product a * b, (..., 4) wxyz.

    Args:
      a: (..., 4) wxyz quaternions.
      b: (..., 4) wxyz quaternions.
      xp: the array module (``numpy`` or ``jax.numpy``).

    Returns:
      (..., 4) products.
    """
    aw, ax, ay, az = xp.moveaxis(_as(a, xp), -1, 0)
    bw, bx, by, bz = xp.moveaxis(_as(b, xp), -1, 0)
    return xp.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        -1,
    )


def rotate(quat: np.ndarray, vec: np.ndarray) -> np.ndarray:
    """Vectors (..., 3) rotated by quaternions (..., 4).

    Args:
      quat: (..., 4) wxyz quaternions.
      vec: (..., 3) vectors.

    Returns:
      (..., 3) rotated vectors.
    """
    return np.einsum("...ij,...j->...i", quat_to_mat(quat), np.asarray(vec, dtype=np.float64))


def rotate_about(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """One vector turned about a unit axis (Rodrigues' formula on the vector).

    Args:
      v: (3,) vector.
      axis: (3,) unit axis.
      angle: rad.

    Returns:
      (3,) rotated vector.
    """
    return v * np.cos(angle) + np.cross(axis, v) * np.sin(angle) + axis * np.dot(axis, v) * (1 - np.cos(angle))


def unit_orthogonal(v: np.ndarray, n: np.ndarray) -> np.ndarray:
    """The part of ``v`` orthogonal to the unit vector ``n``, normalised.

    Args:
      v: (3,) vector, not parallel to n.
      n: (3,) unit vector.

    Returns:
      (3,) unit vector orthogonal to n.
    """
    v = np.asarray(v, dtype=np.float64)
    w = v - np.dot(v, n) * n
    return w / np.linalg.norm(w)


def frame_from_axes(axis: np.ndarray, hint: np.ndarray, axis_index: int = 2, hint_index: int = 1) -> np.ndarray:
    """Right-handed rotation (3, 3) whose column ``axis_index`` is ``axis`` and whose column
    ``hint_index`` is as close to ``hint`` as possible (Gram-Schmidt).

    Args:
      axis: (3,) direction of the first axis (normalised here).
      hint: (3,) preferred direction of the second, not parallel to ``axis``.
      axis_index: column of ``axis`` (0 x, 1 y, 2 z).
      hint_index: column of the hinted axis, another one.

    Returns:
      (3, 3) rotation matrix (columns: the frame's axes).
    """
    if axis_index == hint_index:
        raise ValueError("frame_from_axes: axis_index and hint_index must differ")
    cols = [None, None, None]
    cols[axis_index] = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    cols[hint_index] = unit_orthogonal(hint, cols[axis_index])
    k = 3 - axis_index - hint_index
    cols[k] = np.cross(cols[(k + 1) % 3], cols[(k + 2) % 3])  # x = y X z, y = z X x, z = x X y
    return np.stack(cols, axis=1)


def quat_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Shortest-arc rotation (4,) taking direction ``a`` (3,) onto direction ``b`` (3,).

    Args:
      a: (3,) direction.
      b: (3,) direction.

    Returns:
      (4,) unit wxyz quaternion; half a turn about a perpendicular axis when opposite.
    """
    a = np.asarray(a, dtype=np.float64) / np.linalg.norm(a)
    b = np.asarray(b, dtype=np.float64) / np.linalg.norm(b)
    c = float(np.dot(a, b))
    if c < -1 + 1e-9:  # opposite: half a turn about any perpendicular axis
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        return np.array([0.0, *(axis / np.linalg.norm(axis))])
    q = np.array([1.0 + c, *np.cross(a, b)])
    return q / np.linalg.norm(q)


def invert_pose(pos: np.ndarray, quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of rigid poses (..., 3) + (..., 4): ``(-R^T p, conj(q))``.

    Args:
      pos: (..., 3) positions.
      quat: (..., 4) wxyz orientations.

    Returns:
      ``(pos, quat)`` of the inverse poses.
    """
    inv_quat = quat_conj(quat)
    return -rotate(inv_quat, pos), inv_quat


def quat_angle_deg(quat: np.ndarray, xp=np) -> np.ndarray:
    """Rotation angle (deg) of quaternions (..., 4) from the identity.

    Args:
      quat: (..., 4) quaternions (any norm).
      xp: the array module (``numpy`` or ``jax.numpy``).

    Returns:
      (...,) angles in [0, 180] deg.
    """
    q = _as(quat, xp)
    w = xp.clip(xp.abs(q[..., 0]) / xp.maximum(xp.linalg.norm(q, axis=-1), 1e-12), 0.0, 1.0)
    return xp.degrees(2.0 * xp.arccos(w))


def angle_between_deg(quat_a: np.ndarray, quat_b: np.ndarray, xp=np) -> np.ndarray:
    """Angle (deg) of the rotation taking orientations ``quat_a`` to ``quat_b`` (..., 4).

    Args:
      quat_a: (..., 4) wxyz orientations.
      quat_b: (..., 4) wxyz orientations.
      xp: the array module (``numpy`` or ``jax.numpy``).

    Returns:
      (...,) angles in [0, 180] deg.
    """
    return quat_angle_deg(quat_mul(quat_conj(quat_a, xp), quat_b, xp), xp)


def mat_to_quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternions of rotation matrices (Shepperd's branches), sign fixed to w >= 0.

    Args:
      R: (..., 3, 3) rotation matrices.

    Returns:
      (..., 4) wxyz quaternions.
    """
    R = np.asarray(R, dtype=np.float64)
    flat = R.reshape(-1, 3, 3)
    out = np.empty((flat.shape[0], 4))
    for i, m in enumerate(flat):
        tr = np.trace(m)
        if tr > 0:
            s = np.sqrt(tr + 1.0) * 2
            q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
        elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
            s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
            q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
        elif m[1, 1] > m[2, 2]:
            s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
            q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
        else:
            s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
            q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
        q = np.asarray(q)
        out[i] = q / np.linalg.norm(q) * (1 if q[0] >= 0 else -1)
    return out.reshape(*R.shape[:-2], 4)


def axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices about axes by angles (Rodrigues).

    Args:
      axis: (..., 3) axes (normalised here).
      angle: (...,) angles, rad.

    Returns:
      (..., 3, 3) rotation matrices.
    """
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    K = np.zeros(axis.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -axis[..., 2], axis[..., 1]
    K[..., 1, 0], K[..., 1, 2] = axis[..., 2], -axis[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -axis[..., 1], axis[..., 0]
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def rotation_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Shortest-arc rotation matrices taking directions ``u`` onto ``v`` (batched :func:`quat_between`).

    Args:
      u: (N, 3) directions.
      v: (N, 3) directions.

    Returns:
      (N, 3, 3) rotations; antiparallel pairs turn half a turn about an axis orthogonal to u.
    """
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    v = v / np.linalg.norm(v, axis=-1, keepdims=True)
    c = np.sum(u * v, axis=-1)
    axis = np.cross(u, v)
    helper = np.where(np.abs(u[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    ortho = np.cross(u, helper)
    ortho /= np.linalg.norm(ortho, axis=-1, keepdims=True)
    s = np.linalg.norm(axis, axis=-1)
    axis = np.where(s[:, None] > 1e-9, axis / np.maximum(s, 1e-12)[:, None], ortho)
    angle = np.arctan2(s, c)
    return axis_angle(axis, angle)


# ---------------------------------------------------------------------------------------------
# JAX twins (traceable; float32 under jit)
# ---------------------------------------------------------------------------------------------


def quat_to_mat_jax(q):
    """JAX :func:`quat_to_mat`.

    Args:
      q: (..., 4) wxyz quaternions (normalised here).

    Returns:
      (..., 3, 3) rotation matrices.
    """
    import jax.numpy as jnp

    return quat_to_mat(q, xp=jnp)


def rotvec_to_mat_jax(w):
    """Rotation matrix of a rotation vector (Rodrigues), finite and differentiable at w = 0.

    Args:
      w: (3,) rotation vector (axis x angle, rad).

    Returns:
      (3, 3) rotation matrix (series expansion below |w|^2 = 1e-8, double-where for the gradient).
    """
    import jax.numpy as jnp

    theta2 = jnp.sum(w * w)
    small = theta2 < 1e-8
    safe2 = jnp.where(small, 1.0, theta2)
    theta = jnp.sqrt(safe2)
    a = jnp.where(small, 1.0 - theta2 / 6.0, jnp.sin(theta) / theta)
    b = jnp.where(small, 0.5 - theta2 / 24.0, (1.0 - jnp.cos(theta)) / safe2)
    K = jnp.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    return jnp.eye(3) + a * K + b * (K @ K)


def axis_angle_jax(axis: np.ndarray, angle):
    """Rotation matrix about a fixed unit axis by a traced angle (Rodrigues).

    Args:
      axis: (3,) unit axis (numpy, fixed).
      angle: scalar angle (rad), may be traced.

    Returns:
      (3, 3) rotation matrix.
    """
    import jax.numpy as jnp

    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return jnp.eye(3) + jnp.sin(angle) * k + (1 - jnp.cos(angle)) * (k @ k)
