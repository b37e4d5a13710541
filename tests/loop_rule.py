"""A small feedback rule for the engine tests: a spring pulls the free object toward a target
(applied wrench from the object's position), the hand's targets follow its joints plus an
offset, and the hand root steps along a per-world direction; the carry counts the blocks."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PullObject:
    object_qpos_adr: int
    object_body: int
    hand_qpos_adr: tuple
    nbody: int
    gain: float = 2.0

    reads = ("qpos",)
    writes = ("ctrl", "xfrc", "mocap_pos")

    def __call__(self, xp, k, data, inputs, carry):
        a = self.object_qpos_adr
        force = self.gain * (inputs["target"] - data["qpos"][:, a : a + 3])
        onehot = np.zeros((self.nbody, 6, 3))
        onehot[self.object_body, np.arange(3), np.arange(3)] = 1.0  # the force rows of the object body
        xfrc = xp.einsum("bkj,nj->nbk", onehot, force)
        ctrl = data["qpos"][:, list(self.hand_qpos_adr)] + inputs["offset"]
        root = carry["root"] + inputs["step"]
        return {"ctrl": ctrl, "xfrc": xfrc, "mocap_pos": root[:, None, :]}, {"root": root, "blocks": carry["blocks"] + 1}


def loop_case(scene, w=2):
    """``(rule, state, inputs, carry)`` of a short PullObject loop on a free-object ``scene``."""
    from dexfactory.sim import State

    q = np.zeros((w, scene.dof))
    root = np.tile([0.0, 0.0, 0.5], (w, 1))
    state = State.initial(scene.model, scene.initial_qpos(q, root_pos=root[0]), ctrl=q, mocap_pos=root[:, None])
    rule = PullObject(int(scene.object_qpos_adr), int(scene.object_body), tuple(map(int, scene.hand_qpos_adr)),
                      int(scene.model.nbody))
    inputs = {"target": np.array([[0.02, 0.0, 0.0], [0.0, -0.01, 0.01]])[:w],
              "offset": np.linspace(0.0, 0.05, w)[:, None] * np.ones((w, scene.dof)),
              "step": np.array([[0.0, 0.0, 0.002], [0.001, 0.0, 0.0]])[:w]}
    carry = {"root": root, "blocks": np.zeros(w)}
    return rule, state, inputs, carry
