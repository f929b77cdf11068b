"""Bad input on every surface (CLI, Gymnasium env, Python API) is refused early and clearly.

Issue 8: wrong types, out-of-range slope, load, gravity or particle size, unknown names, NaN or
inf must give a message naming the parameter and, where there is one, its allowed range; the
CLI exits non-zero without a traceback.

Each row of :data:`CASES` is ``(surface, call, parameter regex, range regex or None)``:

- ``surface == "cli"``: ``call`` is an argv list for :func:`sinkenv.cli.main`, run in-process
  (argparse refuses with ``SystemExit(2)``; the command's own checks return 2); the message
  is what went to stderr;
- ``surface`` ``"api"`` or ``"env"``: ``call`` is a function of no argument that must raise
  ValueError; the message is the exception's.

Every case must be refused before any simulation starts: the autouse fixture makes each
simulation entry point (a bench case's run, the bench's load protocols, bed preparation, the
repose test) fail the test if it is reached, and each case must take under
:data:`MAX_CASE_S`.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
import pytest

import sinkenv  # noqa: F401  (registers GripperSinkage-v0)
from sinkenv import cli
from sinkenv.backends import footstep_model
from sinkenv.beds import BedSpec
from sinkenv.bench import BenchCase, DEMSettings
from sinkenv.terramechanics.bekker import BekkerModel

#: a refused input costs milliseconds; a started simulation seconds to minutes
MAX_CASE_S = 5.0

NAN, INF = float("nan"), float("inf")


class SimulationStarted(AssertionError):
    """Raised by the patched simulation entry points: the bad input got past validation."""


@pytest.fixture(autouse=True)
def _no_simulation(monkeypatch):
    """Any simulation entry point reached during a case fails it (not caught by the CLI,
    which turns only ValueError, RuntimeError and FileNotFoundError into an exit status)."""
    import sinkenv.beds
    import sinkenv.bench.simulation
    import sinkenv.repose

    def boom(name):
        def f(*args, **kwargs):
            raise SimulationStarted(f"{name} was reached: the bad input was not refused up front")
        return f

    for owner, attr in [(BenchCase, "run"), (BenchCase, "simulate"), (BenchCase, "ground"),
                        (BenchCase, "closed_form"),
                        (sinkenv.bench.simulation.GripperBench, "run_fast"),
                        (sinkenv.bench.simulation.GripperBench, "run_slow"),
                        (sinkenv.beds, "prepare_bed"), (sinkenv.beds, "build_bed"),
                        (sinkenv.repose, "repose_angle"), (sinkenv.repose, "lifting_cylinder"),
                        (sinkenv.repose, "calibrate_rolling_friction")]:
        monkeypatch.setattr(owner, attr, boom(f"{getattr(owner, '__name__', owner)}.{attr}"))


def _env(**kw):
    return gym.make("GripperSinkage-v0", **kw)


def _stepped(action, **kw):
    env = _env(**kw)
    env.reset(seed=0)
    return env.step(action)


def _bekker():
    return BekkerModel.calibrated("toyoura")


def _cli_message(argv: list[str], capsys) -> str:
    """stderr of ``sinkenv.cli.main(argv)``; fails unless it exited non-zero without a traceback."""
    capsys.readouterr()
    try:
        rc = cli.main(argv)
    except SystemExit as exc:  # argparse
        rc = exc.code
    err = capsys.readouterr().err
    assert rc not in (0, None), f"sinkenv {' '.join(argv)} exited {rc!r} (accepted); stderr: {err!r}"
    assert "Traceback" not in err, err
    assert err.strip(), f"sinkenv {' '.join(argv)} exited {rc} with nothing on stderr"
    return err


def _api_message(call) -> str:
    """The ValueError message of ``call()``; fails if it returns or raises anything else."""
    try:
        out = call()
    except ValueError as exc:
        return str(exc)
    raise AssertionError(f"no ValueError: the input was accepted (returned {out!r})")


def _message(surface, call, capsys) -> str:
    return _cli_message(call, capsys) if surface == "cli" else _api_message(call)


def _check(msg: str, param: str, allowed: str | None) -> None:
    assert re.search(param, msg), f"message does not name the parameter /{param}/: {msg!r}"
    if allowed is not None:
        assert re.search(allowed, msg), f"message does not show the allowed /{allowed}/: {msg!r}"


def xfail(*values, id, reason):
    return pytest.param(*values, id=id, marks=pytest.mark.xfail(strict=True, reason=reason))


R_SLOPE = r"\[0, 45\] deg"
R_GRAVITY = r"\(0, 100\] m/s\^2"
R_GRAVITY_NAMES = r"earth.*mars.*moon"
R_SOILS = r"toyoura.*regolith"
FINITE = r"finite"

CASES = [
    # -- CLI (in-process) ---------------------------------------------------------------------
    pytest.param("cli", ["bench", "--slopes", "90"], r"slope_deg", R_SLOPE,
                 id="cli-slope-out-of-range"),
    pytest.param("cli", ["bench", "--slopes", "0,-5"], r"slope_deg", R_SLOPE,
                 id="cli-slope-negative-in-list"),
    pytest.param("cli", ["bench", "--slopes", "nan"], r"slope_deg", FINITE, id="cli-slope-nan"),
    pytest.param("cli", ["bench", "--pivot-height-mm", "500"], r"pivot_height",
                 r"\[0, 0\.25\] m", id="cli-pivot-height-too-high"),
    pytest.param("cli", ["bench", "--slopes", "inf", "--backend", "bekker"], r"slope_deg", FINITE,
                 id="cli-slope-inf"),
    pytest.param("cli", ["bench", "--slopes", "steep"], r"--slopes", r"numbers", id="cli-slope-not-a-number"),
    pytest.param("cli", ["bench", "--slopes", "", "--backend", "bekker"], r"--slopes", None,
                 id="cli-slope-empty-list"),
    pytest.param("cli", ["bench", "--gravity", "inf"], r"gravity", R_GRAVITY, id="cli-gravity-inf"),
    pytest.param("cli", ["bench", "--gravity", "nan"], r"gravity", R_GRAVITY, id="cli-gravity-nan"),
    pytest.param("cli", ["bench", "--gravity", "jupiter"], r"gravity", R_GRAVITY_NAMES,
                 id="cli-gravity-unknown-name"),
    pytest.param("cli", ["bench", "--gravity", "0"], r"gravity", R_GRAVITY, id="cli-gravity-zero"),
    pytest.param("cli", ["bench", "--gravity", "-9.81"], r"gravity", R_GRAVITY, id="cli-gravity-negative"),
    pytest.param("cli", ["bench", "--gravity", "0.05"], r"gravity", r"at least 0\.1 m/s\^2",
                 id="cli-gravity-below-sand-minimum"),
    pytest.param("cli", ["bench", "--radius-mm", "50"], r"radius", r"\[0\.001, 0\.01\] m",
                 id="cli-radius-out-of-range"),
    pytest.param("cli", ["bench", "--radius-mm", "nan", "--backend", "bekker"], r"radius", FINITE,
                 id="cli-radius-nan"),
    pytest.param("cli", ["bench", "--soil", "sand"], r"--soil", R_SOILS, id="cli-soil-unknown"),
    pytest.param("cli", ["bench", "--backend", "fem"], r"--backend", r"dem.*rft.*bekker.*rigid",
                 id="cli-backend-unknown"),
    pytest.param("cli", ["bench", "--entry", "medium"], r"--entry", r"slow.*fast", id="cli-entry-unknown"),
    pytest.param("cli", ["bench", "--peak-load=-1"], r"peak_load", r"\[0\.1, 1000\] N",
                 id="cli-peak-load-negative"),
    pytest.param("cli", ["bench", "--peak-load", "4"], r"peak_load", r"exceed the preload \(5 N",
                 id="cli-peak-load-below-preload"),
    pytest.param("cli", ["bench", "--preload=-1"], r"preload", r"\[0\.01, 1000\] N",
                 id="cli-preload-negative"),
    pytest.param("cli", ["bench", "--gravity", "moon", "--preload", "12"], r"peak_load",
                 r"exceed the preload \(12 N\), got 10\.9 N", id="cli-preload-above-the-moon-peak"),
    pytest.param("cli", ["bench", "--peak-load", "nan"], r"peak_load", FINITE, id="cli-peak-load-nan"),
    pytest.param("cli", ["bench", "--peak-load", "heavy"], r"--peak-load", r"float",
                 id="cli-peak-load-not-a-number"),
    pytest.param("cli", ["bench", "--backend", "bekker", "--rate=-1"], r"\brate\b", r"\[0\.01, 100000\] N/s",
                 id="cli-rate-negative"),
    pytest.param("cli", ["bench", "--timestep=-1"], r"timestep", r"\[1e-06, 0\.05\] s",
                 id="cli-timestep-negative"),
    pytest.param("cli", ["bench", "--backend", "bekker", "--fill-friction", "nan"], r"fill_friction", FINITE,
                 id="cli-fill-friction-nan"),
    pytest.param("cli", ["bench", "--young-scale", "0"], r"young_scale", r"\[0\.01, 1\]",
                 id="cli-young-scale-zero"),
    pytest.param("cli", ["bench", "--seed", "1.5"], r"--seed", r"int", id="cli-seed-not-an-integer"),
    pytest.param("cli", ["render", "--out", "unused.png", "--slope", "90"], r"slope_deg", r"\[0, 60\] deg",
                 id="cli-render-slope-out-of-range"),
    pytest.param("cli", ["repose", "--radius-mm", "50"], r"--radius-mm", r"\[0\.5, 20\] mm",
                 id="cli-repose-radius-out-of-range"),
    pytest.param("cli", ["fly"], r"command", r"bench", id="cli-command-unknown"),
    # -- Python API: BenchCase, DEMSettings, BedSpec ------------------------------------------
    pytest.param("api", lambda: BenchCase(slope_deg=-5), r"slope_deg", R_SLOPE,
                 id="api-benchcase-slope-negative"),
    pytest.param("api", lambda: BenchCase(slope_deg="steep"), r"slope_deg", FINITE,
                 id="api-benchcase-slope-wrong-type"),
    pytest.param("api", lambda: BenchCase(slope_deg=INF), r"slope_deg", FINITE, id="api-benchcase-slope-inf"),
    pytest.param("api", lambda: BenchCase(peak_load=NAN), r"peak_load", FINITE,
                 id="api-benchcase-peak-load-nan"),
    pytest.param("api", lambda: BenchCase(preload=NAN), r"preload", FINITE,
                 id="api-benchcase-preload-nan"),
    pytest.param("api", lambda: BenchCase(gravity="moon", peak_load=0.5), r"peak_load",
                 r"exceed the preload \(0\.826 N at this gravity\)",
                 id="api-benchcase-peak-below-the-moon-preload"),
    pytest.param("api", lambda: BenchCase(peak_load=-1), r"peak_load", r"\[0\.1, 1000\] N",
                 id="api-benchcase-peak-load-negative"),
    pytest.param("api", lambda: BenchCase(gravity=1e4), r"gravity", R_GRAVITY,
                 id="api-benchcase-gravity-too-large"),
    pytest.param("api", lambda: BenchCase(gravity=None), r"gravity", R_GRAVITY,
                 id="api-benchcase-gravity-wrong-type"),
    pytest.param("api", lambda: BenchCase(gravity="jupiter"), r"gravity", R_GRAVITY_NAMES,
                 id="api-benchcase-gravity-unknown-name"),
    pytest.param("api", lambda: BenchCase(soil="clay"), r"soil", R_SOILS, id="api-benchcase-soil-unknown"),
    pytest.param("api", lambda: BenchCase(entry="medium"), r"entry", r"slow.*fast",
                 id="api-benchcase-entry-unknown"),
    pytest.param("api", lambda: BenchCase(backend="fem"), r"backend", r"dem.*rft.*bekker.*rigid",
                 id="api-benchcase-backend-unknown"),
    pytest.param("api", lambda: BenchCase(rate=-1.0), r"\brate\b", r"\[0\.01, 100000\] N/s",
                 id="api-benchcase-rate-negative"),
    pytest.param("api", lambda: BenchCase(timestep=1.0), r"timestep", r"\[1e-06, 0\.05\] s",
                 id="api-benchcase-timestep-too-large"),
    pytest.param("api", lambda: BenchCase(backend="rft", rft_xi=NAN), r"rft_xi", FINITE,
                 id="api-benchcase-rft-xi-nan"),
    pytest.param("api", lambda: BenchCase(dem={"radius": 0.004}), r"\bdem\b", r"DEMSettings",
                 id="api-benchcase-dem-wrong-type"),
    pytest.param("api", lambda: BenchCase(mount="gantry"), r"\bmount\b", r"turret.*free",
                 id="api-benchcase-mount-unknown"),
    pytest.param("api", lambda: BenchCase(backend="bekker", mount="free"), r"\bmount\b",
                 r"dem, rft\s+or rigid", id="api-benchcase-mount-free-on-bekker"),
    pytest.param("api", lambda: BenchCase(pivot_height=-0.01), r"pivot_height",
                 r"\[0, 0\.25\] m", id="api-benchcase-pivot-height-negative"),
    pytest.param("api", lambda: BenchCase(backend="bekker", pivot_height=0.05), r"pivot_height",
                 r"wrist='universal'", id="api-benchcase-pivot-height-on-the-rigid-wrist"),
    pytest.param("api", lambda: BenchCase(backend="bekker", wrist="universal"), r"\bwrist\b",
                 r"dem, rft or rigid", id="api-benchcase-universal-wrist-on-bekker"),
    pytest.param("api", lambda: BenchCase(wrist="ball"), r"\bwrist\b", r"rigid.*universal",
                 id="api-benchcase-wrist-unknown"),
    pytest.param("api", lambda: BenchCase(wrist_stiffness=-1.0), r"wrist_stiffness",
                 r"\[0, 100000\] N m/rad", id="api-benchcase-wrist-stiffness-negative"),
    pytest.param("api", lambda: BenchCase(wrist_stiffness=NAN), r"wrist_stiffness", FINITE,
                 id="api-benchcase-wrist-stiffness-nan"),
    pytest.param("api", lambda: BenchCase(backend="bekker", wrist_stiffness=1e4),
                 r"wrist_stiffness", r"wrist='universal'", id="api-benchcase-wrist-spring-on-bekker"),
    pytest.param("api", lambda: DEMSettings(radius=0.0001), r"radius", r"\[0\.001, 0\.01\] m",
                 id="api-demsettings-radius-too-small"),
    pytest.param("api", lambda: DEMSettings(radius=NAN), r"radius", FINITE, id="api-demsettings-radius-nan"),
    pytest.param("api", lambda: DEMSettings(footprints=()), r"footprints", r"at least one",
                 id="api-demsettings-footprints-empty"),
    pytest.param("api", lambda: DEMSettings(footprints=0.03), r"footprints", r"\[-0\.06, 0\.06\] m",
                 id="api-demsettings-footprints-not-a-sequence"),
    pytest.param("api", lambda: DEMSettings(footprints=(0.0, 0.5)), r"footprints", r"\[-0\.06, 0\.06\] m",
                 id="api-demsettings-footprint-out-of-range"),
    pytest.param("api", lambda: DEMSettings(substeps=2.5), r"substeps", r"integer in \[1, 100\]",
                 id="api-demsettings-substeps-not-an-integer"),
    pytest.param("api", lambda: DEMSettings(seeds=("a",)), r"seeds", r"integer", id="api-demsettings-seed-wrong-type"),
    pytest.param("api", lambda: DEMSettings(seeds=()), r"seeds", r"at least one", id="api-demsettings-no-seeds"),
    pytest.param("api", lambda: DEMSettings(seeds=(1, 1)), r"seeds", r"distinct", id="api-demsettings-seeds-repeated"),
    pytest.param("cli", ["bench", "--seeds", "0,x"], r"--seeds", r"integers", id="cli-seeds-not-integers"),
    pytest.param("api", lambda: DEMSettings(fill_friction=-1.0), r"fill_friction", r"\[0, 5\]",
                 id="api-demsettings-fill-friction-negative"),
    pytest.param("api", lambda: DEMSettings(box=0.3), r"\bbox\b", r"pair", id="api-demsettings-box-wrong-type"),
    pytest.param("api", lambda: BedSpec(radius=0.1), r"radius", r"\[0\.0005, 0\.02\] m",
                 id="api-bedspec-radius-too-large"),
    pytest.param("api", lambda: BedSpec(radius=-0.004), r"radius", r"\[0\.0005, 0\.02\] m",
                 id="api-bedspec-radius-negative"),
    pytest.param("api", lambda: BedSpec(soil="mud"), r"\bsoil\b", R_SOILS, id="api-bedspec-soil-unknown"),
    pytest.param("api", lambda: BedSpec(gravity="venus"), r"gravity", R_GRAVITY_NAMES,
                 id="api-bedspec-gravity-unknown-name"),
    pytest.param("api", lambda: BedSpec(seed="x"), r"seed", r"integer", id="api-bedspec-seed-wrong-type"),
    # -- Python API: the Bekker model and the footstep interface ------------------------------
    pytest.param("api", lambda: _bekker().sinkage(load=-3), r"\bload\b", r"\[5, 1000\] N",
                 id="api-bekker-load-negative"),
    pytest.param("api", lambda: _bekker().sinkage(load=NAN), r"\bload\b", FINITE, id="api-bekker-load-nan"),
    pytest.param("api", lambda: _bekker().sinkage(load=30, slope_deg=50), r"slope_deg", R_SLOPE,
                 id="api-bekker-slope-out-of-range"),
    pytest.param("api", lambda: _bekker().sinkage(load=30, gravity=0), r"gravity", r"\[0\.1, 100\] m/s\^2",
                 id="api-bekker-gravity-zero"),
    pytest.param("api", lambda: _bekker().sinkage(load=30, speed=2), r"speed", r"\[0, 1\]",
                 id="api-bekker-speed-out-of-range"),
    pytest.param("api", lambda: BekkerModel.calibrated("mud"), r"soil", R_SOILS, id="api-bekker-soil-unknown"),
    pytest.param("api", lambda: _bekker().curve([]), r"\bloads\b", None, id="api-bekker-curve-no-loads"),
    pytest.param("api", lambda: footstep_model("fem"), r"backend", r"bekker.*rft.*dem",
                 id="api-footstep-backend-unknown"),
    pytest.param("api", lambda: footstep_model(["bekker"]), r"backend", r"bekker.*rft.*dem",
                 id="api-footstep-backend-wrong-type"),
    pytest.param("api", lambda: footstep_model("bekker", "mud"), r"soil", R_SOILS,
                 id="api-footstep-soil-unknown"),
    pytest.param("api", lambda: footstep_model("rft", mount="gantry"), r"\bmount\b", r"turret.*free",
                 id="api-footstep-mount-unknown"),
    pytest.param("api", lambda: footstep_model("rft", pivot_height=1.0), r"pivot_height",
                 r"\[0, 0\.25\] m", id="api-footstep-pivot-height-too-high"),
    pytest.param("api", lambda: footstep_model("bekker", mount="free"), r"\bmount\b",
                 r"simulated gripper", id="api-footstep-free-mount-on-bekker"),
    pytest.param("api", lambda: footstep_model("rft", wrist_stiffness=1e6), r"wrist_stiffness",
                 r"\[0, 100000\] N m/rad", id="api-footstep-wrist-stiffness-too-stiff"),
    pytest.param("cli", ["bench", "--wrist-stiffness", "inf"], r"wrist_stiffness", FINITE,
                 id="cli-wrist-stiffness-inf"),
    pytest.param("api", lambda: footstep_model("bekker").footstep(30.0, 90.0), r"slope_deg", R_SLOPE,
                 id="api-footstep-slope-out-of-range"),
    pytest.param("api", lambda: footstep_model("bekker").footstep(30.0, INF), r"slope_deg", FINITE,
                 id="api-footstep-slope-inf"),
    pytest.param("api", lambda: footstep_model("bekker").footstep(-3.0, 40.0), r"\bload\b", r"\[5, 1000\] N",
                 id="api-footstep-load-negative-on-failing-slope"),
    pytest.param("api", lambda: footstep_model("rft").footstep(30.0, 10.0, gravity=-1.0), r"gravity",
                 R_GRAVITY, id="api-footstep-rft-gravity-negative"),
    # -- Gymnasium env ------------------------------------------------------------------------
    pytest.param("env", lambda: _env(nominal="rft"), r"nominal", r"\('bekker', 'distilled'\)",
                 id="env-nominal-unknown"),
    pytest.param("env", lambda: _env(bed_seed=3), r"bed_seed", r"the dem backend's bed",
                 id="env-bed-seed-not-dem"),
    pytest.param("env", lambda: _env(backend="dem", bed_seed=-1), r"bed_seed",
                 r"integer in \[0, 2147483647\]", id="env-bed-seed-negative"),
    pytest.param("env", lambda: _env(slope_range=(0, 60)), r"slope_range", R_SLOPE,
                 id="env-slope-range-out-of-range"),
    pytest.param("env", lambda: _env(slope_range=(0, NAN)), r"slope_range", FINITE, id="env-slope-range-nan"),
    pytest.param("env", lambda: _env(slope_range=(30, 10)), r"slope_range", r"low <= high",
                 id="env-slope-range-reversed"),
    pytest.param("env", lambda: _env(slope_range=30), r"slope_range", r"pair.*\[0, 45\] deg",
                 id="env-slope-range-wrong-type"),
    pytest.param("env", lambda: _stepped(np.array([0.0, np.nan, 0.0], dtype=np.float32)), r"action",
                 r"finite", id="env-action-nan"),
    pytest.param("env", lambda: _stepped([0.0, 0.0, math.inf]), r"action", r"finite", id="env-action-inf"),
    pytest.param("env", lambda: _stepped([0.0, 0.0]), r"action", r"\(3,\)", id="env-action-wrong-shape"),
    pytest.param("env", lambda: _stepped("go"), r"action", r"3 finite numbers", id="env-action-wrong-type"),
    pytest.param("env", lambda: _env(robot_mass=-1), r"robot_mass", r"\[0\.001, 10000\] kg",
                 id="env-robot-mass-negative"),
    pytest.param("env", lambda: _env(robot_mass=1000), r"robot_mass", r"at most 1000 N",
                 id="env-robot-mass-overloads-foot"),
    pytest.param("env", lambda: _env(gravity="venus"), r"gravity", R_GRAVITY_NAMES,
                 id="env-gravity-unknown-name"),
    pytest.param("env", lambda: _env(gravity=0.01), r"gravity", r"\[0\.1, 100\] m/s\^2", id="env-gravity-too-small"),
    pytest.param("env", lambda: _env(gravity=INF), r"gravity", R_GRAVITY, id="env-gravity-inf"),
    pytest.param("env", lambda: _env(backend="fem"), r"backend", r"bekker.*rft.*dem", id="env-backend-unknown"),
    pytest.param("env", lambda: _env(soil="mud"), r"soil", r"toyoura.*regolith.*random", id="env-soil-unknown"),
    pytest.param("env", lambda: _env(n_candidates=2.5), r"n_candidates", r"integer in \[1, 8\]",
                 id="env-n-candidates-not-an-integer"),
    pytest.param("env", lambda: _env(legs_in_stance=True), r"legs_in_stance", r"integer in \[1, 6\]",
                 id="env-legs-in-stance-bool"),
    pytest.param("env", lambda: _env(load_jitter=0.9), r"load_jitter", r"\[0, 0\.5\]",
                 id="env-load-jitter-out-of-range"),
    pytest.param("env", lambda: _env(sinkage_noise=NAN), r"sinkage_noise", FINITE, id="env-sinkage-noise-nan"),
    pytest.param("env", lambda: _env(observe_soil="yes"), r"observe_soil", r"True or False",
                 id="env-observe-soil-wrong-type"),
    pytest.param("env", lambda: _env().reset(options={"soil": "mud"}), r"options\['soil'\]", R_SOILS,
                 id="env-reset-soil-unknown"),
    pytest.param("env", lambda: _env().reset(options={"gravity": 0}), r"gravity", R_GRAVITY,
                 id="env-reset-gravity-zero"),
]


@pytest.mark.parametrize("surface, call, param, allowed", CASES)
def test_bad_input_is_refused_clearly(surface, call, param, allowed, capsys):
    t0 = time.perf_counter()
    msg = _message(surface, call, capsys)
    wall = time.perf_counter() - t0
    _check(msg, param, allowed)
    assert wall < MAX_CASE_S, f"refusing took {wall:.1f} s: a simulation may have started first"


def test_table_covers_every_surface():
    surfaces = [p.values[0] for p in CASES]
    assert len(CASES) >= 24
    assert {"cli", "api", "env"} <= set(surfaces)
    assert min(surfaces.count(s) for s in ("cli", "api", "env")) >= 8
    ids = [p.id for p in CASES]
    assert len(set(ids)) == len(ids)


@pytest.mark.parametrize("argv, param, allowed", [
    pytest.param(["bench", "--slopes", "90"], r"slope_deg", R_SLOPE, id="subprocess-slope-out-of-range"),
    pytest.param(["bench", "--gravity", "jupiter"], r"gravity", R_GRAVITY_NAMES,
                 id="subprocess-gravity-unknown-name"),
    pytest.param(["bench", "--backend", "fem"], r"--backend", r"bekker", id="subprocess-backend-unknown"),
])
def test_cli_subprocess_exits_nonzero_without_traceback(argv, param, allowed):
    proc = subprocess.run([sys.executable, "-m", "sinkenv", *argv], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode != 0, proc.stdout
    assert "Traceback" not in proc.stderr, proc.stderr
    _check(proc.stderr, param, allowed)


# -- the checks themselves can fail -------------------------------------------------------------
def test_harness_fails_on_accepted_input(capsys):
    with pytest.raises(AssertionError, match="accepted"):
        _api_message(lambda: BenchCase(slope_deg=10.0, backend="bekker"))
    with pytest.raises(AssertionError, match="accepted"):
        _cli_message(["bench", "--help"], capsys)


def test_harness_fails_on_a_message_without_the_parameter_or_range():
    with pytest.raises(AssertionError, match="parameter"):
        _check("value out of range", r"slope_deg", None)
    with pytest.raises(AssertionError, match="allowed"):
        _check("slope_deg is wrong", r"slope_deg", R_SLOPE)


def test_harness_fails_when_a_simulation_starts():
    with pytest.raises(SimulationStarted):
        BenchCase(slope_deg=10.0, backend="bekker").run()
