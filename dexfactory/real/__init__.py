"""Real-robot collection: hardware interfaces and adapters, the MuJoCo stand-in, safety,
teleoperation sources, retargeting, the recorder, QA, session plans and coverage.

Modules (imported on use; hardware SDKs only load inside their adapters):
``interfaces`` (HandDriver / Camera / TactileSensor protocols), ``adapters`` (LEAP, Allegro V4,
DIGIT, RealSense), ``sim`` (SimRig stand-in), ``safety``, ``teleop``, ``kinematics``,
``retarget``, ``recorder``, ``qa``, ``sessions``, ``collect``, ``profiles``, ``cli``.
"""
