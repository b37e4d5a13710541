"""dexfactory: a MuJoCo/MJX sim-to-real data factory for dexterous hands."""

__version__ = "0.1.0"

