"""Stages import only downward: each folder of dexfactory/ imports only the stages listed for it
(docs/architecture.md, "Stages (folders) and what they import") and the package-top modules."""

import ast
from pathlib import Path

import dexfactory

PACKAGE = Path(dexfactory.__file__).parent
TOP = {"errors", "resources", "yamlconfig", "taxonomy", "protocol", "batching", "compile_cache", "progress", "cluster",
       "staging", "__version__"}
ALLOWED = {
    "data": set(),
    "scene": set(),
    "randomize": set(),
    "sim": {"randomize"},
    "tactile": {"scene", "data"},
    "validate": {"scene", "sim", "randomize", "data"},
    "viz": {"scene", "data"},
    "synth": {"validate", "tactile", "sim", "scene", "randomize", "data"},
    "episodes": {"validate", "tactile", "sim", "scene", "randomize", "data"},
    "real": {"tactile", "sim", "scene", "randomize", "data"},
    "mix": {"real", "validate", "scene", "data"},
    "learn": {"mix", "real", "synth", "validate", "sim", "scene", "data"},
    "rl": {"mix", "real", "validate", "tactile", "sim", "scene", "randomize", "data"},
}


def _imported_stages(path: Path) -> set[str]:
    """First component after ``dexfactory.`` of every import in a file (in functions too)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module == "dexfactory":
            names = [f"dexfactory.{a.name}" for a in node.names]  # from dexfactory import taxonomy
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module or ""]
        else:
            continue
        out |= {n.split(".")[1] for n in names if n.startswith("dexfactory.")}
    return out


def test_every_stage_imports_only_downward():
    stages = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert stages == set(ALLOWED), "a new stage folder: give it a row here and in docs/architecture.md"
    climbing = []
    for stage, allowed in ALLOWED.items():
        for path in sorted((PACKAGE / stage).rglob("*.py")):
            extra = _imported_stages(path) - allowed - TOP - {stage}
            climbing += [f"{path.relative_to(PACKAGE)} imports dexfactory.{s}" for s in sorted(extra)]
    assert not climbing, climbing


def test_package_top_modules_import_no_stage():
    for name in TOP - {"__version__"}:
        assert not (_imported_stages(PACKAGE / f"{name}.py") - TOP), name
