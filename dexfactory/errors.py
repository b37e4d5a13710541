"""Errors for bad input.

Every error a user can fix derives from :class:`DexfactoryError`. The message names the file
or field at fault and what to do; the CLI prints it and exits with status 2, no traceback.
"""

from __future__ import annotations


class DexfactoryError(Exception):
    """Base class: a problem the user can fix (bad file, unknown name, bad range)."""


class ConfigError(DexfactoryError):
    """A YAML/JSON configuration file is missing, malformed or fails validation."""


class AssetError(DexfactoryError):
    """A hand, object, mesh or template asset is missing or unusable."""


class UnknownNameError(DexfactoryError):
    """A name (hand, object set, preset, grasp type) is not known."""


class SimulationError(DexfactoryError):
    """Physics went wrong in a way the user must fix (NaN state, model does not compile)."""


class DataError(DexfactoryError):
    """A dataset file (shard, manifest, episode) is missing, corrupt or incompatible."""


def print_user_error(exc: DexfactoryError) -> None:
    """The CLI's report of ``exc``: one ``error:`` line on stderr. Never wrapped (rich would
    break it at 80 columns off a TTY): the message names paths that users copy."""
    from rich.console import Console

    Console(stderr=True, soft_wrap=True).print(f"[bold red]error:[/] {exc}", highlight=False)
