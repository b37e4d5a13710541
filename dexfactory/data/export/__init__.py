"""Exporters from an episode directory to the formats policies train on, one module per format.

``lerobot`` (LeRobot v3.0: parquet + MP4 + ``meta/``), ``rlds`` (RLDS in TFDS format with a
``dof``-joint action), ``robomimic`` (one HDF5 of ``data/demo_N``). Each reads episodes through
:mod:`dexfactory.data.episodes` only, so sim and real episodes export alike, and writes its output
directory all at once (a staging directory renamed when complete). The consumers' libraries are
optional extras, imported when an exporter runs.
"""

from dexfactory.data.export.common import EpisodeSet, open_episode_set, staged_output, task_text

FORMATS = ("lerobot", "rlds", "robomimic")


EXTRA_MODULES = {"lerobot": ("pyarrow", "pandas", "av"), "rlds": ("tensorflow", "tensorflow_datasets"),
                 "robomimic": ()}


def export(fmt: str, episodes_dir, out, **kwargs):
    """Export ``episodes_dir`` to ``out`` in format ``fmt`` (one of :data:`FORMATS`).

    Args:
        fmt: ``lerobot``, ``rlds`` or ``robomimic``.
        episodes_dir: a directory of episode HDF5 files and their ``normalization.json``.
        out: the output directory (must not exist unless ``overwrite=True``).
        **kwargs: the format's own options (see each ``export_<fmt>``).

    Returns:
        The written dataset path.
    """
    import importlib.util  # noqa: PLC0415

    from dexfactory.errors import ConfigError  # noqa: PLC0415

    missing = [m for m in EXTRA_MODULES.get(fmt, ()) if importlib.util.find_spec(m) is None]
    if missing:
        raise ConfigError(f"export {fmt}: needs {', '.join(missing)}; install them with pip install 'dexfactory[{fmt}]'")
    if fmt == "lerobot":
        from dexfactory.data.export.lerobot import export_lerobot as fn  # noqa: PLC0415
    elif fmt == "rlds":
        from dexfactory.data.export.rlds import export_rlds as fn  # noqa: PLC0415
    elif fmt == "robomimic":
        from dexfactory.data.export.robomimic import export_robomimic as fn  # noqa: PLC0415
    else:
        from dexfactory.errors import UnknownNameError  # noqa: PLC0415

        raise UnknownNameError(f"export format {fmt!r}: choose one of {', '.join(FORMATS)}")
    return fn(episodes_dir, out, **kwargs)


__all__ = ["FORMATS", "EpisodeSet", "export", "open_episode_set", "staged_output", "task_text"]
