"""``dexfactory objects ...``: generate procedural object sets, import a folder of user meshes.

Both write ordinary object-set YAMLs (``dexfactory synth --objects DIR/train.yaml`` loads them)
into ``--out`` all at once: the directory is absent, untouched or complete, never half-written.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console

from dexfactory.errors import ConfigError, DexfactoryError, print_user_error

app = typer.Typer(help="Object sets: procedural families, user meshes.", no_args_is_help=True)


def _fail(exc: DexfactoryError):
    print_user_error(exc)
    raise typer.Exit(2) from None


@app.command("generate")
def generate(
    out: Path = typer.Option(..., "--out", help="directory to write objects.yaml (or train.yaml + heldout.yaml) into"),
    n: int = typer.Option(1000, "--n", help="how many objects (dealt round-robin over the families)"),
    seed: int = typer.Option(0, help="the set's seed: the same seed, n and families give the same objects"),
    families: Optional[str] = typer.Option(None, help="comma-separated family names [all]; see `dexfactory objects families`"),
    holdout: Optional[float] = typer.Option(None, help="held-out share (e.g. 0.33): write train.yaml and heldout.yaml, "
                                                       "split by object-id hash"),
    overwrite: bool = typer.Option(False, "--overwrite", help="replace an existing --out"),
) -> None:
    """Generate procedural objects (superquadrics, cylinders, boxes, bars, T-handles, mugs, bottles, ellipsoids).

    With --holdout the held-out set is for measuring generalisation only: never tune templates or
    stage-1 settings on it.
    """
    from dexfactory.scene.families import FAMILIES, generate_objects, holdout_split
    from dexfactory.scene.objects import load_object_set, write_object_set
    from dexfactory.staging import staged_output

    console = Console(soft_wrap=True, highlight=False)
    try:
        names = [f.strip() for f in families.split(",") if f.strip()] if families else None
        objects = generate_objects(n, seed=seed, families=names)
        used = names or list(FAMILIES)
        about = "\n".join(f"  {f}: {FAMILIES[f].about}" for f in used)
        header = (f"Procedural object set: dexfactory objects generate --n {n} --seed {seed} --families {','.join(used)}"
                  + (f" --holdout {holdout}" if holdout is not None else "") + "\nFamilies (density x part volume = mass):\n" + about)
        if holdout is None:
            sets = {"objects": objects}
        else:
            train, held = holdout_split(objects, holdout)
            if not train or not held:
                raise ConfigError(f"--holdout {holdout}: with --n {n} one side of the split is empty; generate more objects")
            sets = {"train": train, "heldout": held}
        with staged_output(out, overwrite=overwrite) as stage:
            for name, objs in sets.items():
                what = {"objects": "", "train": " (train split)",
                        "heldout": " (held-out split: for measuring generalisation only, never tune on it)"}[name]
                path = write_object_set(stage / f"{name}.yaml", objs, name=f"proc-s{seed}-{name}",
                                        description=f"{len(objs)} procedural objects{what}.", header=header)
                load_object_set(path)  # what synth will load: fail here, not there
    except DexfactoryError as exc:
        _fail(exc)
    for name, objs in sets.items():
        console.print(f"wrote {out / f'{name}.yaml'}: {len(objs)} objects over {len({o['category'] for o in objs})} categories")


@app.command("families")
def list_families() -> None:
    """List the procedural families, their dimension ranges and densities."""
    from dexfactory.scene.families import FAMILIES

    console = Console(soft_wrap=True, highlight=False)
    for fam in FAMILIES.values():
        console.print(f"{fam.name}: {fam.about}")


@app.command("import")
def import_cmd(
    folder: Path = typer.Argument(..., help="folder of mesh files (OBJ/STL/GLB/PLY; subfolders too)"),
    units: str = typer.Option(..., "--units", help="the unit the files are in: mm | cm | m"),
    out: Path = typer.Option(..., "--out", help="set directory to write objects.yaml, report.md and report.json into"),
    category: str = typer.Option("user", help="every object's category"),
    density: Optional[float] = typer.Option(None, help="kg/m^3: mass = density x mesh volume [500]"),
    max_parts: Optional[int] = typer.Option(None, "--max-parts", help="most convex parts per object (CoACD merges down to it) [16]"),
    overwrite: bool = typer.Option(False, "--overwrite", help="replace an existing --out"),
) -> None:
    """Import a folder of user meshes as an object set (convex parts by CoACD) with a report of what was rejected and why.

    Exit 0 when at least one file imported (rejected files are named), 2 when none did or the
    arguments are wrong (then nothing is written).
    """
    from dexfactory.scene.meshes import DEFAULT_DENSITY, DEFAULT_MAX_PARTS, import_folder
    from dexfactory.scene.objects import load_object_set, write_object_set
    from dexfactory.staging import staged_output

    console = Console(soft_wrap=True, highlight=False)
    err = Console(stderr=True, soft_wrap=True, highlight=False)
    try:
        if out.exists() and not overwrite:  # before minutes of CoACD
            raise ConfigError(f"{out}: already exists; choose another --out or pass --overwrite")
        result = import_folder(folder, units, category, density=DEFAULT_DENSITY if density is None else density,
                               max_parts=DEFAULT_MAX_PARTS if max_parts is None else max_parts,
                               on_file=lambda p: console.print(f"importing {p}"))
        for rej in result.rejected:
            err.print(f"rejected {folder / rej['file']}: {rej['reason']}: {rej['message']}")
        if not result.objects:
            raise ConfigError(f"{folder}: no mesh imported ({len(result.rejected)} rejected, reasons above); nothing written")
        with staged_output(out, overwrite=overwrite) as stage:
            path = write_object_set(stage / "objects.yaml", result.objects, name=out.name,
                                    description=f"{len(result.objects)} mesh{'es' if len(result.objects) != 1 else ''} imported from {folder}.",
                                    header=f"dexfactory objects import {folder} --units {units} --category {category}")
            load_object_set(path)
            (stage / "report.json").write_text(json.dumps(result.report(), indent=1))
            (stage / "report.md").write_text(result.report_markdown())
    except DexfactoryError as exc:
        _fail(exc)
    console.print(f"wrote {out / 'objects.yaml'}: {len(result.objects)} imported, {len(result.rejected)} rejected "
                  f"(see {out / 'report.md'})")
