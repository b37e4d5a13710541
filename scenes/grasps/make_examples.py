"""Regenerate ``examples.yaml``: a few validated example grasps per hand, for the quick start.

Method ("close until caged", a simple baseline, not the synthesis pipeline): place the object
just above the palm at a grid of offsets, close every flexion joint toward 70–90 % of its range
with the thumb opposed, let the object settle, and take the settled configuration as the grasp
(``root`` pose re-expressed in the settled object frame, ``squeeze`` = grasp + 0.15 rad toward
closing). Each is then run through the six-direction test; the first passing ones are kept, plus
one open-hand grasp (expected to fail) per hand as a negative example.

    python scenes/grasps/make_examples.py
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import yaml

from dexfactory.scene.assemble import assemble
from dexfactory.scene.frames import quat_conj, rotate
from dexfactory.scene.hands import load_hand
from dexfactory.scene.objects import get_object
from dexfactory.sim import Phase, Schedule, State, make_backend
from dexfactory.validate import Grasps, disturbance_test

PAIRS = {"allegro": ["tennis_ball", "baseball", "cube_5cm"], "leap": ["tennis_ball", "baseball", "cube_5cm"]}
KEEP = 3


def caged_candidates(hand, obj):
    scene = assemble(hand, obj)
    lo, hi = hand.safe_lower, hand.safe_upper
    palm = np.array(hand.config.palm_frame.pos)
    thumb = [hand.joint_names.index(j) for j in hand.config.fingers["thumb"].joints]
    abduction = [hand.joint_names.index(f.joints[0]) for n, f in hand.config.fingers.items() if n != "thumb"]
    half_height = float(obj.trimesh().bounds[1, 2])
    rows = []
    for dx, dy, close, t0, t1 in itertools.product([0.0, 0.02, 0.04, 0.06], [-0.01, 0.0, 0.01], [0.7, 0.9], [0.5, 0.8, 1.0], [0.2, 0.6]):
        pre = np.clip(np.zeros(hand.dof), lo, hi)
        pre[thumb[0]] = lo[thumb[0]] + t0 * (hi[thumb[0]] - lo[thumb[0]])
        target = lo + close * (hi - lo)
        target[abduction] = np.clip(0.0, lo[abduction], hi[abduction])
        target[thumb[0]] = pre[thumb[0]]
        target[thumb[1]] = lo[thumb[1]] + t1 * (hi[thumb[1]] - lo[thumb[1]])
        rows.append((pre, np.clip(target, lo, hi), -(palm + np.array([dx, dy, half_height + 0.003]))))
    pre, target, root = (np.array(x) for x in zip(*rows))
    n = len(rows)
    state = State.initial(scene.model, scene.initial_qpos(pre, root_pos=root), ctrl=pre, mocap_pos=root[:, None], mocap_quat=np.tile([1.0, 0, 0, 0], (n, 1, 1)))
    settled = make_backend("cpu").run(scene, Schedule((Phase("close", 200, ctrl=target), Phase("hold", 100))), state).final
    a = scene.object_qpos_adr
    opos, oquat = settled.qpos[:, a : a + 3], settled.qpos[:, a + 3 : a + 7]
    root_pos = np.array([rotate(quat_conj(oquat[i]), root[i] - opos[i]) for i in range(n)])
    root_quat = np.array([quat_conj(oquat[i]) for i in range(n)])
    grasp = settled.qpos[:, scene.hand_qpos_adr]
    squeeze = np.clip(grasp + 0.15 * np.sign(target - pre), lo, hi)
    return Grasps(root_pos, root_quat, pre, grasp, squeeze), np.linalg.norm(opos, axis=1)


def main() -> None:
    out = []
    for hand_name, objects in PAIRS.items():
        hand = load_hand(hand_name)
        for object_id in objects:
            obj = get_object(object_id)
            grasps, moved = caged_candidates(hand, obj)
            res = disturbance_test(hand, obj, grasps, engine="cpu", replicas=0)
            # Keep grasps that pass with margin (at most half of either threshold), so the
            # stored (rounded) numbers still pass on any machine.
            margin = np.maximum(res.disp.max(axis=1) / 0.05, res.rot_deg.max(axis=1) / 15.0)
            good = np.flatnonzero(res.success & (moved < 0.03) & (margin < 0.5))
            order = good[np.argsort(margin[good])][:KEEP]
            print(f"{hand_name}/{object_id}: {len(good)} of {len(grasps)} candidates pass with margin; keeping {len(order)}")
            for i in order:
                out.append(_record(hand_name, object_id, grasps, i, True))
        # A negative example: the first kept grasp of the first object with the fingers left open.
        first = next(r for r in out if r["hand"] == hand_name)
        open_grasp = dict(first, grasp_q=first["pregrasp_q"], squeeze_q=first["pregrasp_q"], expected_success=False, note="fingers left open")
        out.append(open_grasp)
    path = Path(__file__).with_name("examples.yaml")
    header = "# Example grasps for the quick start (`dexfactory validate`), made by make_examples.py.\n"
    path.write_text(header + yaml.safe_dump({"grasps": out}, sort_keys=False, default_flow_style=None, width=200))
    print(f"wrote {len(out)} grasps to {path}")


def _record(hand, object_id, g: Grasps, i: int, expected: bool) -> dict:
    r = lambda x: [round(float(v), 5) for v in x]  # noqa: E731
    return {
        "hand": hand,
        "object": object_id,
        "object_scale": 1.0,
        "root_pos": r(g.root_pos[i]),
        "root_quat": r(g.root_quat[i]),
        "pregrasp_q": r(g.pregrasp_q[i]),
        "grasp_q": r(g.grasp_q[i]),
        "squeeze_q": r(g.squeeze_q[i]),
        "expected_success": expected,
    }


if __name__ == "__main__":
    main()
