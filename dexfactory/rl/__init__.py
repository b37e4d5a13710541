"""Closed-loop grasp-and-lift: MJX environments in the brax / Playground interface, brax PPO, rollouts.

``grasp_lift.py`` is the environment (one file per environment), ``config.py`` its and the
trainer's pydantic configs, ``train.py`` brax PPO with metrics, checkpoints and resume,
``rollout.py`` a trained policy's episodes in the episode HDF5 format, ``cli.py`` the
``dexfactory rl`` commands. brax comes with the ``rl`` extra; nothing here imports it at the top.
"""
