"""Physical validation: the six-direction disturbance test, the tabletop lift test, metrics."""

from dexfactory.validate.disturbance import (
    DIRECTION_NAMES,
    Grasps,
    ValidationProtocol,
    ValidationResult,
    disturbance_test,
)
from dexfactory.validate.lift import LiftResult, lift_test

__all__ = [
    "DIRECTION_NAMES",
    "Grasps",
    "LiftResult",
    "ValidationProtocol",
    "ValidationResult",
    "disturbance_test",
    "lift_test",
]
