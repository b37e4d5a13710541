"""Physical validation: the six-direction disturbance test, the tabletop lift test, metrics."""

from dexfactory.protocol import ValidationProtocol
from dexfactory.validate.disturbance import (
    DIRECTION_NAMES,
    Grasps,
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
