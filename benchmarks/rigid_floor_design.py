"""The gripper's own travel on the rigid floor (5 N to 66 N, slow entry, the palm held on the
turret), for changed designs: which unpublished dimension sets the slope part of the sinkage?

    python benchmarks/rigid_floor_design.py [--set NAME=VALUE ...] [--slopes 0,15,25]
        [--entry slow] [--json PATH]

    # e.g. the fingers' opening stop at the relaxed pose, and a more curled finger:
    python benchmarks/rigid_floor_design.py --set phalanx_range=0,40
    python benchmarks/rigid_floor_design.py --set relaxed_pitch=60,45,30,15

Each ``--set`` replaces one field of :class:`sinkenv.gripper_design.GripperDesign` (a tuple
as comma-separated numbers); the phalanx length follows from the 250 mm diameter as always.
The gripper's MJCF is generated from that design into a scratch folder beside a copy of
``scene_bench.xml`` and the rigid-floor case (``BenchCase(backend="rigid")``) runs on it, so
nothing in the package or its code version changes. On the rigid floor the sinkage is the
gripper's alone: with the palm held level on a slope its uphill fingers meet the ground
first and give, which is most of the DEM's slope sinkage (docs/validation.md, "The wrist held
level"). Seconds a slope; deterministic.
"""
from __future__ import annotations

import argparse
import dataclasses
import tempfile
from contextlib import contextmanager
from pathlib import Path

from sinkenv.io import provenance, write_json_atomic


def parse_setting(text: str, design) -> tuple[str, object]:
    """``NAME=VALUE`` as (field, value) of the design's type; refuses an unknown field by name."""
    name, sep, value = text.partition("=")
    names = [f.name for f in dataclasses.fields(design)]
    if not sep or name not in names:
        raise ValueError(f"--set needs NAME=VALUE with NAME one of {names}, got {text!r}")
    current = getattr(design, name)
    if isinstance(current, tuple):
        return name, tuple(float(x) for x in value.split(","))
    return name, type(current)(value)


@contextmanager
def design_in_use(design):
    """While inside, the bench's MJCF is ``design``'s (a scratch copy of the scene beside it)."""
    import sinkenv.model as model
    from sinkenv.mjcf_build import gripper_xml

    original = model.mjcf_path
    with tempfile.TemporaryDirectory(prefix="sinkenv_design_") as tmp:
        folder = Path(tmp)
        (folder / "gripper.xml").write_text(gripper_xml(design, "turret"))
        (folder / "scene_bench.xml").write_text(original("scene_bench.xml").read_text())
        model.mjcf_path = lambda name="gripper.xml": folder / name
        try:
            yield
        finally:
            model.mjcf_path = original


def travel_mm(design, slopes: list[float], entry: str = "slow") -> dict[float, float]:
    """The palm's travel from the preload to 66 N on the rigid floor at each slope, mm."""
    from sinkenv.bench import BenchCase

    with design_in_use(design):
        return {s: 1e3 * BenchCase(backend="rigid", slope_deg=s, entry=entry).run().sinkage_m
                for s in slopes}


def main(argv=None) -> None:
    from sinkenv.gripper_design import DEFAULT_DESIGN

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--slopes", default="0,15,25")
    ap.add_argument("--entry", choices=("slow", "fast"), default="slow")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    try:
        changes = dict(parse_setting(s, DEFAULT_DESIGN) for s in a.set)
        design = dataclasses.replace(DEFAULT_DESIGN, **changes)
    except ValueError as err:
        ap.error(str(err))
    slopes = [float(s) for s in a.slopes.split(",")]
    base = travel_mm(DEFAULT_DESIGN, slopes, a.entry)
    changed = travel_mm(design, slopes, a.entry) if changes else base
    label = ", ".join(f"{k}={v}" for k, v in changes.items()) or "the design as it is"
    print(f"rigid floor, {a.entry} entry, palm held on the turret; {label}")
    print("| slope, deg | design, mm | changed, mm |")
    print("|---|---|---|")
    for s in slopes:
        print(f"| {s:g} | {base[s]:.2f} | {changed[s]:.2f} |")
    if a.json:
        write_json_atomic(a.json, {"changes": {k: v for k, v in changes.items()},
                                   "entry": a.entry, "design_mm": base, "changed_mm": changed,
                                   "provenance": provenance()})


if __name__ == "__main__":
    main()
