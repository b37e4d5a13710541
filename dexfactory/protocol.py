"""The validation protocol: every number of the physics and the disturbance test, in one object.

:class:`ValidationProtocol` (with its :class:`PhysicsOptions`) is the one source of the
protocol's numbers (DESIGN.md; after Dexonomy / DexGraspBench). Everything else derives from it:

- ``scene.assemble`` builds the hand-object contact pairs from ``physics`` (condim, friction,
  solref/solimp) and the object mass;
- ``randomize.nominal``/``draw`` default to ``physics.friction[0]`` and ``physics.object_mass``;
- stage 1's friction-cone QP (``synth.align``) uses :meth:`PhysicsOptions.qp_friction`, stage 2's
  (``synth.refine``) the same of its scene's physics;
- ``validate.disturbance`` and ``validate.lift`` run the test with it;
- ``synth.config.SynthConfig.protocol`` carries it, so it is part of a job's config hash.

Why here, at the package top and not in ``validate/``: stages import only downward, and the
lowest stage that needs the numbers is ``scene/`` (the contact pairs of every model), below
``randomize/``, ``sim/`` and ``validate/``. Like ``taxonomy.py``, this module imports no stage.
"""

from __future__ import annotations

from typing import Literal

import pydantic


class PhysicsOptions(pydantic.BaseModel):
    """MuJoCo options and hand-object contact parameters of the protocol's worlds."""

    model_config = pydantic.ConfigDict(extra="forbid")
    timestep: float = 0.004
    gravity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    integrator: Literal["implicitfast", "euler", "rk4", "implicit"] = "implicitfast"
    cone: Literal["elliptic", "pyramidal"] = "elliptic"
    impratio: float = 10.0
    solver: Literal["newton", "cg"] = "newton"
    # Newton stops early once converged; far fewer iterations leave elliptic cones with impratio
    # 10 unconverged and eject grasped objects (docs/architecture.md, "Protocol").
    iterations: int = 100
    ls_iterations: int = 50
    condim: int = 4
    friction: tuple[float, float, float] = (0.6, 0.02, 0.0001)  # sliding, torsional (m), rolling
    # Contact softness of hand-object pairs, as Dexonomy's hand (solref time constant raised to
    # 2*dt, the value MuJoCo would clamp 0.005 to at dt = 4 ms).
    solref: tuple[float, float] = (0.008, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.5, 0.99, 0.0001, 0.5, 2.0)
    object_mass: float = 0.1
    # The weld that roots the hand on its mocap body: as stiff as the time step allows.
    root_solref: tuple[float, float] = (0.008, 1.0)
    root_solimp: tuple[float, float, float, float, float] = (0.99, 0.999, 0.0001, 0.5, 2.0)

    def qp_friction(self) -> tuple[float, float]:
        """The friction of the contact-force QPs (stage 1 and stage 2).

        Returns:
          ``(mu, torsional)``: sliding coefficient and torsional friction (m) of the pairs.
        """
        return float(self.friction[0]), float(self.friction[1])


def within_limits(translation, rotation_deg, max_translation: float, max_rotation_deg: float):
    """``translation < max_translation`` and ``rotation_deg < max_rotation_deg``, elementwise:
    :meth:`ValidationProtocol.holds` with the limits given (for rules that carry them as fields).

    Args:
      translation, rotation_deg: arrays of one shape (numpy or ``jax.numpy``).
      max_translation: m; max_rotation_deg: degrees.

    Returns:
      Booleans of that shape.
    """
    return (translation < max_translation) & (rotation_deg < max_rotation_deg)


class ValidationProtocol(pydantic.BaseModel):
    """Numbers of the disturbance test (defaults: DESIGN.md, after DexGraspBench)."""

    model_config = pydantic.ConfigDict(extra="forbid")
    physics: PhysicsOptions = PhysicsOptions()
    grasp_steps: int = 100  # pregrasp -> grasp, 0.4 s at dt = 4 ms
    squeeze_steps: int = 100  # grasp -> squeeze, 0.4 s
    # Push = object mass x this acceleration (DexGraspBench's 10 m): 1 N on the 0.1 kg protocol
    # object, and proportionally more on a heavier (randomised) one.
    push_accel: float = 10.0
    push_steps: int = 500  # 2 s
    check_every: int = 50  # 0.2 s
    max_translation: float = 0.05  # m
    max_rotation_deg: float = 15.0
    hard: bool = False  # halves sliding friction, torsional x0.1 (Dexonomy's hard mode)
    # Stop a push world once it failed (engines with cheap_resize); in a randomised replica,
    # whose label alone is kept, stop its other five pushes too.
    early_stop: bool = True
    # ...and once it has settled (with early_stop). The pushes hold every input constant, so an
    # object at rest stays at rest; held grasps mostly creep at a fraction of a mm/s instead.
    # A world stops as passed after ``settle_checks`` checks in a row at which, over the last
    # check interval, its object moved slower than ``settle_speed`` and turned slower than
    # ``settle_spin_deg`` (and does so at that instant), moved no faster than in the interval
    # before (creep that speeds up is a slip on its way), and its hand joints are still, and
    # when creeping at those rates to the end of the push would keep it within the limits
    # (how often it changes a label: docs/architecture.md, "Protocol").
    settle_stop: bool = True
    settle_speed: float = 0.0003  # m/s
    settle_spin_deg: float = 0.3  # deg/s
    settle_joint_speed: float = 0.01  # rad/s, every hand joint (a closing finger changes the grip)
    settle_checks: int = 2  # consecutive settled checks before a world stops

    def holds(self, translation, rotation_deg):
        """The test's pass rule for one push (or a lift): the object moved less than both limits.

        The one home of the rule: the push loop (:class:`~dexfactory.validate.disturbance.PushChecks`,
        traced under JAX too), the labels and the lift test all call it.

        Args:
          translation: the largest object translation, m (any shape; numpy or ``jax.numpy``).
          rotation_deg: the largest object rotation, degrees (same shape).

        Returns:
          Booleans of that shape: True where the push held.
        """
        return within_limits(translation, rotation_deg, self.max_translation, self.max_rotation_deg)

    def effective_physics(self) -> PhysicsOptions:
        """The physics the test runs: ``physics``, with hard mode's lower friction applied.

        Returns:
          :class:`PhysicsOptions` (``physics`` itself when not ``hard``).
        """
        if not self.hard:
            return self.physics
        f = self.physics.friction
        return self.physics.model_copy(update={"friction": (f[0] * 0.5, f[1] * 0.1, f[2])})
