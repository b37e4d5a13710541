"""Load YAML files into pydantic models with errors that name the file and the field; read
JSON-lines files with errors that name the line."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TypeVar

import pydantic
import yaml

from dexfactory.errors import ConfigError, DataError

M = TypeVar("M", bound=pydantic.BaseModel)

# libyaml's parser and emitter where PyYAML was built with it: about 5x faster than the pure-Python
# ones on a 1,000-object set (the same documents, the same safe types).
SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
SafeDumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def read_yaml(path: str | Path) -> dict:
    """Parse a YAML mapping, raising :class:`ConfigError` naming the file on any problem."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror}); check the path") from exc
    try:
        data = yaml.load(text, Loader=SafeLoader)  # noqa: S506 (a safe loader)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({exc}); fix the syntax") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a YAML mapping at the top level, got {type(data).__name__}")
    return data


def read_json_lines(path: str | Path, what: str, fix: str) -> list[dict]:
    """The JSON objects of a JSON-lines file, one per non-blank line.

    Args:
      path: the file.
      what: what a line is, for the error (``"trial row"``).
      fix: what to do about a bad line, for the error.

    Returns:
      The parsed lines, in order.

    Raises:
      DataError: a line is not JSON (``path:line`` named).
    """
    rows = []
    for n, line in enumerate(Path(path).read_text().splitlines(), 1):
        if line.strip():
            try:
                rows.append(json.loads(line))
            except ValueError as exc:
                raise DataError(f"{path}:{n}: not a JSON {what} ({exc}); {fix}") from exc
    return rows


def format_validation_error(source: str, exc: pydantic.ValidationError) -> str:
    """One readable message listing each bad field as ``file: field.path: problem``."""
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"]) or "<root>"
        lines.append(f"{source}: field '{loc}': {err['msg']}")
    return "\n".join(lines)


def load_model(path: str | Path, model: type[M], **overrides) -> M:
    """Read ``path`` as YAML, apply ``overrides`` (e.g. CLI flags) and validate as ``model``."""
    data = read_yaml(path)
    data.update({k: v for k, v in overrides.items() if v is not None})
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        raise ConfigError(format_validation_error(str(path), exc)) from exc
