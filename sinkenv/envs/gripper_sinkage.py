"""``GripperSinkage-v0``: choose footholds, predict the foot's sinkage, choose the step speed.

The environment never touches MuJoCo (nor numba-compiled code) while it is constructed or
stepped with the default ``bekker`` backend: a step is a closed-form pressure-sinkage
evaluation. MuJoCo is imported the first time :meth:`GripperSinkageEnv.render` is called.
"""

from __future__ import annotations

import math
import os
import sys

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from sinkenv.backends import FOOTSTEP_BACKENDS, check_backend_restraint, footstep_model
from sinkenv.constants import (BENCH_PEAK_LOAD, GRAVITY, LEGS_IN_STANCE, PRELOAD, ROBOT_MASS,
                               gravity_value)
from sinkenv.validation import check_finite, check_range

#: soils the environment knows (the same as :data:`sinkenv.soils.SOILS`, which imports numba)
SOIL_CHOICES = ("toyoura", "regolith")
#: the hard limits of the pressure-sinkage model (:mod:`sinkenv.terramechanics.bekker`)
LOAD_LIMIT_N = 1000.0
GRAVITY_LIMIT = (0.1, 100.0)
#: slopes the environment accepts, deg (the fast model's domain)
SLOPE_LIMIT_DEG = (0.0, 45.0)
#: the soil-ratio statistic only counts steps on slopes up to this, deg (see the class docstring)
RATIO_SLOPE_MAX_DEG = 30.0
#: footsteps' random numbers drawn at once: the first block after a seeded reset, the largest
_FIRST_BLOCK, _BLOCK = 8, 256


def _human_render_available() -> bool:
    """A window can open: macOS, Windows, or an X11/Wayland display."""
    return sys.platform in ("darwin", "win32") or bool(
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _check_int(name: str, value, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    v = int(value)
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return v


def _check_pair(name: str, value, lo: float, hi: float, unit: str = "") -> tuple[float, float]:
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high) within [{lo:g}, {hi:g}] {unit}, "
                         f"got {value!r}") from None
    a = check_range(f"{name}[0]", a, lo, hi, unit)
    b = check_range(f"{name}[1]", b, lo, hi, unit)
    if a > b:
        raise ValueError(f"{name} must have low <= high, got {value!r}")
    return a, b


def _check_flag(name: str, value, allow_none: bool = False):
    if value is None and allow_none:
        return None
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False{' or None' if allow_none else ''}, got {value!r}")
    return bool(value)


#: the fast models the env's nominal sinkage and its planners' helpers can use
NOMINAL_MODELS = ("bekker", "distilled")


class _FastSinkage:
    """The env's fast model of one soil (``kind`` ``"bekker"`` or ``"distilled"``): the sinkage
    in mm before the scatter, ``inf`` where that soil's slope fails. Microseconds a call."""

    def __init__(self, kind: str, soil: str):
        self.soil = soil
        if kind == "bekker":
            model = footstep_model("bekker", soil).model
            self.check = model.check  # warns outside Bekker's fitted range

            def mm(load, slope, g, speed):
                if model.fails(slope):
                    return math.inf
                return 1e3 * model.sinkage(load, slope, g, speed, check=False)

            def row(load, slopes, g):
                return [mm(load, x, g, 0.0) for x in slopes]
        else:
            from sinkenv.distilled import load_distilled

            model = load_distilled()
            self.check = None  # the env checks the campaign's domain when it is made

            def mm(load, slope, g, speed):
                z, _, failed = model.sinkage(load, slope, g, speed, soil, check=False)
                return math.inf if failed else 1e3 * z

            def row(load, slopes, g):
                return model.slow_row_mm(load, slopes, g, soil)
        self.mm = mm
        #: the slow-entry sinkage of several slopes at one load and gravity, mm (the
        #: observation's per-candidate nominal sinkage)
        self.slow_row_mm = row


class GripperSinkageEnv(gym.Env, EzPickle):
    r"""
    ## Description
    A hexapod space robot (SCAR-E, 20 kg, a soft gripper as its foot) walks over a strip of
    granular terrain, one footstep per environment step. Before each footstep its perception
    offers ``n_candidates`` footholds ahead with their slopes; the gait planner must pick one,
    state the depth it will assume the foot settles at (its *expected sinkage*), and choose the
    entry speed of the step. The sinkage backend (the closed-form Reece-Bekker model with the
    slope law by default, or the MuJoCo gripper on the RFT or DEM bed) simulates the step: the
    foot sinks, or the slope fails when it is at or beyond the soil's peak friction angle
    (Toyoura sand 40.5 deg, lunar regolith 42 deg: :mod:`sinkenv.terramechanics.strength`).
    A gait absorbs only a few millimetres of misprediction (``gait_tolerance_mm``): predicting
    sinkage is the task.

    The soil can be hidden (``soil="random"``, the default: Toyoura or regolith drawn per
    episode, not observed). Regolith sinks about 30 % less than Toyoura (Bekker at the two
    peak friction angles; the DEM bench: 36 % less), so a planner that assumes one soil errs on
    the other, and fails where the error exceeds the gait's tolerance; a good policy takes a
    careful first step and infers the soil from the sinkage it measures (the observation carries a running
    measured-to-nominal sinkage ratio for that purpose). Gravity (Earth, Moon, Mars, a value or
    random) is observed by default; it sets the load and the bed's strength.

    The load on the foot is ``robot_mass * g / legs_in_stance`` (65.4 N on Earth), times a
    per-step payload factor uniform in ``1 +- load_jitter``. The step's sinkage is the
    backend's times a lognormal scatter ``exp(sinkage_noise * N(0, 1))`` (the DEM bed's
    footprint scatter is about 5 %), drawn from the environment's ``np_random``.

    ## Action Space
    The action space is a `Box(-1, 1, (3,), float32)`. Actions outside [-1, 1] are clipped
    (Gymnasium's convention); a NaN or infinite entry, or a wrong shape, raises ValueError.

    | Num | Action                  | Min | Max | Mapping                                                                   | Unit |
    |-----|-------------------------|-----|-----|---------------------------------------------------------------------------|------|
    | 0   | foothold                | -1  | 1   | candidate ``min(floor((a + 1) / 2 * K), K - 1)``; -1 is candidate 0, the nearest (straight ahead) | index |
    | 1   | expected sinkage        | -1  | 1   | ``(a + 1) / 2 * max_expected_mm``                                          | mm   |
    | 2   | step (entry) speed      | -1  | 1   | ``lo + (a + 1) / 2 * (hi - lo)`` of ``step_speed_range``; 0 is the bench's slow (quasi-static) entry, 1 its fast entry (``rft``/``dem``: the fast entry from 0.5) | - |

    :meth:`action_for` builds the action for a candidate, an expected depth (mm) and a speed.

    ## Observation Space
    The observation space is a `Box(low, high, (K + 11,), float32)` with ``K = n_candidates``
    (16 by default; ``2 K + 11`` with ``observe_nominal``). Lengths are normalised by ``max_expected_mm`` (60 mm by default), slopes
    by 45 deg, the load by the bench's 66 N, gravity by Earth's 9.81 m/s^2. The "previous"
    entries are 0 at the start of an episode.

    | Num       | Observation                                                              | Min | Max | Unit (before normalising) |
    |-----------|--------------------------------------------------------------------------|-----|-----|---------------------------|
    | 0 .. K-1  | slope of candidate foothold k, / 45                                      | 0   | 1   | deg                       |
    | K         | load the foot will carry this step, / 66                                 | 0   | 16  | N                         |
    | K+1       | gravity, / 9.81 (0 when not observed)                                    | 0   | 11  | m/s^2                     |
    | K+2       | soil is Toyoura (one-hot; 0 when not observed)                           | 0   | 1   | -                         |
    | K+3       | soil is regolith (one-hot; 0 when not observed)                          | 0   | 1   | -                         |
    | K+4       | previous measured sinkage, / max_expected_mm (clipped)                   | 0   | 2   | mm                        |
    | K+5       | previous expected sinkage, / max_expected_mm                             | 0   | 1   | mm                        |
    | K+6       | previous error ``expected - measured``, / gait_tolerance_mm (clipped)    | -10 | 10  | mm                        |
    | K+7       | previous slope stepped on, / 45                                          | 0   | 1   | deg                       |
    | K+8       | previous step speed                                                      | 0   | 1   | -                         |
    | K+9       | soil ratio: geometric mean of measured / nominal sinkage so far (clipped)| 0   | 10  | -                         |
    | K+10      | fraction of the episode elapsed, ``t / max_steps``                       | 0   | 1   | -                         |
    | K+11 ..   | with ``observe_nominal``: nominal sinkage of candidate k at the slow entry, / max_expected_mm (clipped; 2 where Toyoura fails) | 0 | 2 | mm |

    The *nominal* sinkage (:meth:`nominal_sinkage_mm`) is the fast model named by ``nominal``
    (Reece-Bekker, or the distilled DEM campaign) of Toyoura sand at the true gravity, load and
    speed: what a model-based planner that does not know the soil would expect. An agent
    trained with one nominal model must be scored with the same one (on any backend: its
    soil-ratio input is measured against it). The soil ratio averages ``log(measured / nominal)`` over the steps
    so far on slopes up to 30 deg (steeper, the nominal model nears its failure asymptote and
    the ratio says little), each ratio clipped to [0.1, 10]; it is about 1 on Toyoura and
    0.3 on regolith, and 0 until such a step was taken. On a slope failure the previous
    sinkage and error entries are 0 (the episode ends there).

    ## Rewards
    The reward of a step is the sum of the terms below, each returned in ``info``:

    - *reward_progress*: ``progress_reward`` (1) for a footstep completed within the gait
      tolerance, 0 otherwise. Without it, ending an episode early would be the best way to
      stop paying the costs.
    - *reward_error*: ``-|expected - measured| / error_scale_mm`` (5 mm), the sinkage error.
    - *reward_depth*: ``-depth_cost * measured`` (0.02 per mm): deep sinkage costs energy and
      clearance.
    - *reward_slow*: ``-slow_cost * (1 - speed)`` (0.05): slow steps cost time.
    - *reward_failure*: ``-failure_penalty`` (10) when the foot goes onto a slope that fails, or
      when ``|expected - measured| > gait_tolerance_mm`` (8 mm), else 0.

    Sinkage in the reward is capped at ``2 * max_expected_mm`` (near its friction angle the
    model's sinkage grows without bound). On a failed slope the error and depth terms are 0.
    A faster entry sinks a little more on steep slopes (up to 10 % at the friction angle), so
    speed trades ``reward_slow`` against ``reward_depth`` and the foothold's risk.

    ## Starting State
    Per episode: the soil (``soil="random"``: Toyoura or regolith, uniform) and the gravity
    (``gravity="random"``: Earth, Moon or Mars, uniform), unless ``reset(options=...)`` sets
    them (``{"soil": "regolith", "gravity": "moon"}``). Per footstep: ``K`` candidate slopes
    uniform in ``slope_range`` and the payload factor. All from ``np_random``: the environment
    is deterministic for a seed of ``reset(seed=...)`` (a reset without a seed continues the
    random stream). ``info`` of ``reset``: ``soil``, ``gravity``, ``backend``, ``load_N`` and
    ``candidate_slopes_deg``.

    ## Episode End
    ### Termination
    When the chosen foothold's slope fails (at or beyond the soil's peak friction angle), or the
    sinkage error exceeds ``gait_tolerance_mm`` (the gait cannot absorb it).

    ### Truncation
    After ``max_steps`` footsteps (50 by default), by the environment itself: the
    registration has no ``max_episode_steps`` of its own, so ``gym.make(...,
    max_steps=N)`` is all it takes to change the episode length.

    ## Arguments
    | Parameter           | Type               | Default         | Description |
    |---------------------|--------------------|-----------------|-------------|
    | `backend`           | str                | `"bekker"`      | sinkage backend: `"bekker"` (closed form, microseconds), `"distilled"` (the DEM campaign looked up, microseconds, with its uncertainty; needs `models/distilled_model.json`), `"rft"` or `"dem"` (the MuJoCo gripper on a resistive-force or DEM bed; seconds to minutes a step) |
    | `mount`             | str                | `"turret"`      | how the `rft`/`dem` gripper is held across the load axis: `"turret"` (the bench's) or `"free"` (nothing but the ground holds it sideways, as under a walking robot's foot); README, "How the load is held" |
    | `wrist`             | str                | `"rigid"`       | how the `rft`/`dem` palm hangs from the turret: `"rigid"` (welded, the bench as built) or `"universal"` (the study's universal joint at the palm centre) |
    | `pivot_height_mm`   | float              | `0`             | with `wrist="universal"`: the joint this far above the palm centre, [0, 250] mm (`rft`/`dem`) |
    | `wrist_stiffness`   | float              | `0`             | with `wrist="universal"`: a torsional spring on each wrist hinge, [0, 1e5] N m/rad (`rft`/`dem`; 0: the joint free) |
    | `bed_seed`          | int or None        | `None`          | with `backend="dem"`: the DEM bed's seed (None: 0, a bed of the campaign; a DEM-truth evaluation of the distilled model takes another); its footsteps are kept on disk, so a long evaluation resumes |
    | `nominal`           | str                | `"bekker"`      | the fast model of the nominal sinkage and of :meth:`model_sinkage_mm`: `"bekker"` or `"distilled"` (needs `models/distilled_model.json`, and the campaign to hold this env's soils, gravities, slopes, loads and speeds) |
    | `soil`              | str                | `"random"`      | `"toyoura"`, `"regolith"` or `"random"` (drawn per episode) |
    | `gravity`           | str or float       | `"earth"`       | `"earth"`, `"moon"`, `"mars"`, a value in [0.1, 100] m/s^2, or `"random"` (a preset per episode) |
    | `slope_range`       | (float, float)     | `(0, 40)`       | candidate slopes, deg, within [0, 45] |
    | `robot_mass`        | float              | `20`            | robot mass, kg |
    | `legs_in_stance`    | int                | `3`             | legs sharing the load, 1 .. 6 |
    | `load_jitter`       | float              | `0.1`           | payload factor per step, uniform in 1 +- this, [0, 0.5] |
    | `step_speed_range`  | (float, float)     | `(0, 1)`        | entry speeds the action maps to, within [0, 1] |
    | `max_steps`         | int                | `50`            | footsteps per episode (truncation) |
    | `n_candidates`      | int                | `5`             | candidate footholds per step, 1 .. 8 |
    | `max_expected_mm`   | float              | `60`            | largest expected sinkage an action can state, mm |
    | `gait_tolerance_mm` | float              | `8`             | largest sinkage error the gait absorbs, mm |
    | `sinkage_noise`     | float              | `0.05`          | sigma of the lognormal sinkage scatter, [0, 1] |
    | `observe_soil`      | bool or None       | `None`          | show the soil one-hot; None: shown unless `soil="random"` |
    | `observe_gravity`   | bool               | `True`          | show the gravity |
    | `observe_nominal`   | bool               | `False`         | append each candidate's nominal sinkage (slow entry) to the observation |
    | `error_scale_mm`    | float              | `5`             | sinkage error costing 1, mm |
    | `depth_cost`        | float              | `0.02`          | cost per mm of sinkage |
    | `slow_cost`         | float              | `0.05`          | cost of the slowest step |
    | `progress_reward`   | float              | `1`             | reward per footstep within tolerance |
    | `failure_penalty`   | float              | `10`            | penalty of a failed slope or an error beyond tolerance |
    | `render_mode`       | str or None        | `None`          | `"rgb_array"`, or `"human"` where a display is available |
    | `width`, `height`   | int                | `480`, `360`    | size of rendered frames, pixels |

    ``info`` of each step: ``sinkage_mm`` (``inf`` on a failed slope), ``expected_mm``,
    ``error_mm`` (``expected - measured``; ``-inf`` on a failed slope), ``slope_deg``,
    ``speed``, ``load_N``, ``candidate``, ``failed`` (slope failure), ``gait_exceeded``,
    ``soil`` (the true one), ``gravity``, ``backend``, ``step_wall_s`` (the simulation's wall
    time; 0 for bekker and distilled), the reward terms, and where the backend states one (``distilled``)
    ``sinkage_uncertainty_mm``, its own 95 % half-width of the sinkage before the scatter
    (absent on a failed slope).

    Helpers (through ``env.unwrapped``): :meth:`oracle_sinkage_mm` (the backend's sinkage on
    the true soil before the scatter), :meth:`model_sinkage_mm` (the fast model of a named
    soil), :meth:`informed_sinkage_mm` (of the true soil), :meth:`nominal_sinkage_mm` (of
    Toyoura), :meth:`action_for` and its inverse :meth:`decode_action`.

    ## Rendering
    ``rgb_array`` frames show the MuJoCo gripper on the last footstep's slope, lowered by its
    sinkage into the ground plane (sand-coloured for Toyoura, grey for regolith, red where the
    slope failed). The MuJoCo scene is built on the first :meth:`render` call.

    ## Version History
    * v0: Initial version.
    """

    metadata = {"render_modes": ["rgb_array"] + (["human"] if _human_render_available() else []),
                "render_fps": 4}

    def __init__(self, backend: str = "bekker", mount: str = "turret", pivot_height_mm: float = 0.0,
                 wrist_stiffness: float = 0.0, wrist: str = "rigid", bed_seed: int | None = None,
                 nominal: str = "bekker",
                 soil: str = "random", gravity: str | float = "earth",
                 slope_range: tuple[float, float] = (0.0, 40.0), robot_mass: float = ROBOT_MASS,
                 legs_in_stance: int = LEGS_IN_STANCE, load_jitter: float = 0.1,
                 step_speed_range: tuple[float, float] = (0.0, 1.0), max_steps: int = 50,
                 n_candidates: int = 5, max_expected_mm: float = 60.0,
                 gait_tolerance_mm: float = 8.0, sinkage_noise: float = 0.05,
                 observe_soil: bool | None = None, observe_gravity: bool = True,
                 observe_nominal: bool = False,
                 error_scale_mm: float = 5.0, depth_cost: float = 0.02, slow_cost: float = 0.05,
                 progress_reward: float = 1.0, failure_penalty: float = 10.0,
                 render_mode: str | None = None, width: int = 480, height: int = 360):
        EzPickle.__init__(
            self, backend=backend, mount=mount, pivot_height_mm=pivot_height_mm,
            wrist_stiffness=wrist_stiffness, wrist=wrist, bed_seed=bed_seed, nominal=nominal, soil=soil,
            gravity=gravity, slope_range=slope_range,
            robot_mass=robot_mass, legs_in_stance=legs_in_stance, load_jitter=load_jitter,
            step_speed_range=step_speed_range, max_steps=max_steps, n_candidates=n_candidates,
            max_expected_mm=max_expected_mm, gait_tolerance_mm=gait_tolerance_mm,
            sinkage_noise=sinkage_noise, observe_soil=observe_soil, observe_gravity=observe_gravity,
            observe_nominal=observe_nominal,
            error_scale_mm=error_scale_mm, depth_cost=depth_cost, slow_cost=slow_cost,
            progress_reward=progress_reward, failure_penalty=failure_penalty,
            render_mode=render_mode, width=width, height=height)

        # -- arguments ------------------------------------------------------------------
        if not isinstance(backend, str) or backend not in FOOTSTEP_BACKENDS:
            raise ValueError(f"backend must be one of {FOOTSTEP_BACKENDS}, got {backend!r}")
        if not isinstance(nominal, str) or nominal not in NOMINAL_MODELS:
            raise ValueError(f"nominal must be one of {NOMINAL_MODELS}, got {nominal!r}")
        if not isinstance(soil, str) or soil not in SOIL_CHOICES + ("random",):
            raise ValueError(f"soil must be one of {SOIL_CHOICES + ('random',)}, got {soil!r}")
        if isinstance(gravity, str) and gravity.strip().lower() == "random":
            self._gravity_choices = tuple(GRAVITY.values())
        else:
            g = check_range("gravity", gravity_value(gravity), *GRAVITY_LIMIT, "m/s^2")
            self._gravity_choices = (g,)
        self.backend = backend
        self.nominal = nominal
        pivot, stiffness = check_backend_restraint(backend, mount, wrist, pivot_height_mm or None,
                                                   wrist_stiffness or None,
                                                   pivot_name="pivot_height_mm", pivot_unit="mm",
                                                   pivot_scale=1e-3)
        self.mount, self.wrist = mount, wrist
        if bed_seed is not None:
            if backend != "dem":
                raise ValueError(f"bed_seed is the dem backend's bed, got backend {backend!r}")
            bed_seed = _check_int("bed_seed", bed_seed, 0, 2**31 - 1)
        self.bed_seed = bed_seed
        self.pivot_height_mm = 0.0 if pivot is None else 1e3 * pivot
        self._pivot_height = pivot  # None: the design's palm centre
        self.wrist_stiffness = 0.0 if stiffness is None else stiffness
        self.soil = soil
        self.gravity = gravity
        self.slope_range = _check_pair("slope_range", slope_range, *SLOPE_LIMIT_DEG, "deg")
        self.robot_mass = check_range("robot_mass", robot_mass, 1e-3, 1e4, "kg")
        self.legs_in_stance = _check_int("legs_in_stance", legs_in_stance, 1, 6)
        self.load_jitter = check_range("load_jitter", load_jitter, 0.0, 0.5)
        self.step_speed_range = _check_pair("step_speed_range", step_speed_range, 0.0, 1.0)
        self.max_steps = _check_int("max_steps", max_steps, 1, 10**9)
        self.n_candidates = _check_int("n_candidates", n_candidates, 1, 8)
        self.max_expected_mm = check_range("max_expected_mm", max_expected_mm, 1.0, 1000.0, "mm")
        self.gait_tolerance_mm = check_range("gait_tolerance_mm", gait_tolerance_mm, 0.01, 1000.0, "mm")
        self.sinkage_noise = check_range("sinkage_noise", sinkage_noise, 0.0, 1.0)
        observe_soil = _check_flag("observe_soil", observe_soil, allow_none=True)
        self.observe_soil = (soil != "random") if observe_soil is None else observe_soil
        self.observe_gravity = _check_flag("observe_gravity", observe_gravity)
        self.observe_nominal = _check_flag("observe_nominal", observe_nominal)
        self.error_scale_mm = check_range("error_scale_mm", error_scale_mm, 1e-3, 1e6, "mm")
        self.depth_cost = check_range("depth_cost", depth_cost, 0.0, 1e3, "per mm")
        self.slow_cost = check_range("slow_cost", slow_cost, 0.0, 1e3)
        self.progress_reward = check_range("progress_reward", progress_reward, 0.0, 1e3)
        self.failure_penalty = check_range("failure_penalty", failure_penalty, 0.0, 1e6)
        if render_mode is not None and render_mode not in ("rgb_array", "human"):
            raise ValueError(f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} needs a display (DISPLAY or "
                             "WAYLAND_DISPLAY is unset); use render_mode='rgb_array'")
        self.render_mode = render_mode
        self.width = _check_int("width", width, 16, 4096)
        self.height = _check_int("height", height, 16, 4096)

        # the foot load must lie within the model's domain at every gravity the env may use
        j = self.load_jitter
        base = [self.robot_mass * g / self.legs_in_stance for g in self._gravity_choices]
        if min(base) * (1.0 - j) < PRELOAD:
            raise ValueError(
                f"robot_mass {self.robot_mass:g} kg on legs_in_stance {self.legs_in_stance} at "
                f"{min(self._gravity_choices):g} m/s^2 puts {min(base) * (1 - j):.3g} N on the foot "
                f"(with load_jitter {j:g}): it must be at least the {PRELOAD:g} N preload")
        if max(base) * (1.0 + j) > LOAD_LIMIT_N:
            raise ValueError(
                f"robot_mass {self.robot_mass:g} kg on legs_in_stance {self.legs_in_stance} puts "
                f"{max(base) * (1 + j):.4g} N on the foot: it must be at most {LOAD_LIMIT_N:g} N")

        self._check_distilled_domain(self._gravity_choices, "gravity")

        # -- sinkage models (no MuJoCo here: bench backends run only when stepped) --------
        self._bekker = backend == "bekker"
        self._lookup = backend == "distilled"  # microseconds, no simulation
        if self._lookup:  # its domain was checked above, once: no warning per step
            from sinkenv.distilled import load_distilled

            self._distilled = load_distilled()
        self._models = {s: _FastSinkage(nominal, s) for s in SOIL_CHOICES}
        self._nominal_mm = self._models["toyoura"].mm
        self._nominal_row = self._models["toyoura"].slow_row_mm
        if self._models["toyoura"].check is not None:
            for g in self._gravity_choices:  # warns once here (not per step) outside the fitted range
                self._models["toyoura"].check(max(base) * (1.0 + j), 0.0, g, 0.0)
        self._bekker_models = ({s: footstep_model("bekker", s).model for s in SOIL_CHOICES}
                               if self._bekker else None)

        # -- spaces ---------------------------------------------------------------------
        k = self.n_candidates
        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        n_obs = k + 11 + (k if self.observe_nominal else 0)
        low = np.zeros(n_obs, dtype=np.float32)
        high = np.ones(n_obs, dtype=np.float32)
        high[k], high[k + 1] = 16.0, 11.0
        high[k + 4] = 2.0
        low[k + 6], high[k + 6] = -10.0, 10.0
        high[k + 9] = 10.0
        high[k + 11:] = 2.0
        self.observation_space = spaces.Box(low, high, dtype=np.float32)

        # precomputed constants of the hot path
        self._k = k
        self._exp_scale = 0.5 * self.max_expected_mm
        self._s_lo, self._s_span = self.step_speed_range[0], self.step_speed_range[1] - self.step_speed_range[0]
        self._cap_mm = 2.0 * self.max_expected_mm
        self._inv_exp = 1.0 / self.max_expected_mm
        self._inv_tol = 1.0 / self.gait_tolerance_mm
        self._inv_err = 1.0 / self.error_scale_mm
        self._inv_steps = 1.0 / self.max_steps
        self._lo_ratio, self._hi_ratio = math.log(0.1), math.log(10.0)

        # -- state (set by reset) -------------------------------------------------------
        self._t = -1
        self._soil = SOIL_CHOICES[0] if soil == "random" else soil
        self._g = self._gravity_choices[0]
        self._model = self._bekker_models[self._soil] if self._bekker else None
        self._slopes: list[float] = [0.0] * k
        self._load = 0.0
        self._scatter = 1.0
        self._slope_lo, self._slope_span = self.slope_range[0], self.slope_range[1] - self.slope_range[0]
        self._blk_n = 0
        self._last = (self.slope_range[0], 0.0, False)  # (slope, sinkage m, failed) for render
        self._scene = None
        self._viewer = None

    def _check_distilled_domain(self, gravities, gravity_name: str,
                                soil: str | None = None) -> None:
        """Refuse, naming the parameter, settings whose steps may leave the distilled campaign's
        domain: its soils (the backend's; Toyoura for the nominal model), ``gravities``, the
        slope range, the foot loads and the entry speeds. Checked once (construction, or a
        reset that sets the gravity or the soil: ``soil``), so that no step needs to warn."""
        if "distilled" not in (self.backend, self.nominal):
            return
        from sinkenv.distilled import load_distilled

        # the backend's soils and the nominal one (Toyoura); model_sinkage_mm of a soil the
        # campaign lacks is refused when it is asked, naming the soil
        soil_name = "soil" if soil is None or soil == self.soil else "options['soil']"
        soil = self.soil if soil is None else soil
        soils = (set(SOIL_CHOICES if soil == "random" else (soil,))
                 if self.backend == "distilled" else set())
        soils |= {"toyoura"} if self.nominal == "distilled" else set()
        j = self.load_jitter
        for s in sorted(soils):
            for g in gravities:
                base = self.robot_mass * g / self.legs_in_stance
                load = (base * (1.0 - j), base * (1.0 + j))
                load_distilled().check_domain(
                    s, (g,), self.slope_range, load, self.step_speed_range,
                    warn_hold=False,  # the class docstring states the hold
                    names={"gravity": gravity_name, "soil": soil_name,
                           "load": f"the foot load (robot_mass {self.robot_mass:g} kg, "
                                   f"legs_in_stance {self.legs_in_stance}, load_jitter "
                                   f"{self.load_jitter:g})"})

    # -- episode --------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        options = {} if options is None else dict(options)
        unknown = set(options) - {"soil", "gravity"}
        if unknown:
            raise ValueError(f"options may set 'soil' and 'gravity', got {sorted(unknown)}")
        if "soil" in options:
            if options["soil"] not in SOIL_CHOICES:
                raise ValueError(f"options['soil'] must be one of {SOIL_CHOICES}, got {options['soil']!r}")
            soil = options["soil"]
        elif self.soil == "random":
            soil = SOIL_CHOICES[int(rng.integers(len(SOIL_CHOICES)))]
        else:
            soil = self.soil
        if "gravity" in options:
            g = check_range("options['gravity']", gravity_value(options["gravity"]),
                            *GRAVITY_LIMIT, "m/s^2")
        elif len(self._gravity_choices) > 1:
            g = self._gravity_choices[int(rng.integers(len(self._gravity_choices)))]
        else:
            g = self._gravity_choices[0]
        if g not in self._gravity_choices or self.soil not in ("random", soil):
            # a reset into a gravity or soil the env was not made for: the same domain check
            self._check_distilled_domain(
                (g,), "options['gravity']" if "gravity" in options else "gravity", soil)
        self._soil, self._g = soil, g
        self._model = self._bekker_models[self._soil] if self._bekker else None
        self._base_load = self.robot_mass * self._g / self.legs_in_stance
        if not (PRELOAD <= self._base_load * (1.0 - self.load_jitter)
                and self._base_load * (1.0 + self.load_jitter) <= LOAD_LIMIT_N):
            raise ValueError(f"options['gravity'] {self._g:g} m/s^2 puts a load outside "
                             f"[{PRELOAD:g}, {LOAD_LIMIT_N:g}] N on the foot")
        soil_obs = (1.0 if self._soil == "toyoura" else 0.0, 1.0 if self._soil == "regolith" else 0.0)
        self._soil_obs = soil_obs if self.observe_soil else (0.0, 0.0)
        self._g_obs = self._g / 9.81 if self.observe_gravity else 0.0
        self._t = 0
        self._prev = (0.0, 0.0, 0.0, 0.0, 0.0)  # measured, expected, error, slope, speed (normalised)
        self._log_ratio_sum = 0.0
        self._n_ratio = 0
        self._ratio = 0.0
        if seed is not None or self._blk_n == 0:
            self._draw_block(_FIRST_BLOCK)  # else the episode continues the random stream
        self._next_footstep()
        self._last = (self._slopes[0], 0.0, False)
        info = {"soil": self._soil, "gravity": self._g, "backend": self.backend,
                "load_N": self._load, "candidate_slopes_deg": tuple(self._slopes)}
        if self.render_mode == "human":
            self.render()
        return self._obs(), info

    def _draw_block(self, n: int) -> None:
        """Random numbers of the next ``n`` footsteps, in two numpy calls."""
        rng = self.np_random
        self._blk_u = rng.random(n * (self._k + 1)).tolist()  # K slopes, the payload factor
        self._blk_z = rng.standard_normal(n).tolist()  # the sinkage scatter
        self._blk_i, self._blk_n = 0, n

    def _next_footstep(self) -> None:
        i = self._blk_i
        if i >= self._blk_n:  # blocks grow, so short episodes draw little and long ones rarely
            self._draw_block(min(2 * self._blk_n, _BLOCK))
            i = 0
        k = self._k
        b = i * (k + 1)
        u = self._blk_u
        lo, span = self._slope_lo, self._slope_span
        self._slopes = [lo + span * x for x in u[b:b + k]]
        self._load = self._base_load * (1.0 + self.load_jitter * (2.0 * u[b + k] - 1.0))
        self._scatter = math.exp(self.sinkage_noise * self._blk_z[i])
        self._blk_i = i + 1
        if self.observe_nominal:  # each candidate's nominal sinkage, slow entry (2: it fails)
            inv = self._inv_exp
            self._nom_obs = [min(z * inv, 2.0) for z in
                             self._nominal_row(self._load, self._slopes, self._g)]

    def _obs(self) -> np.ndarray:
        s = self._slopes
        return np.array([x / 45.0 for x in s] + [
            self._load / BENCH_PEAK_LOAD, self._g_obs, self._soil_obs[0], self._soil_obs[1],
            *self._prev, self._ratio, self._t * self._inv_steps]
            + (self._nom_obs if self.observe_nominal else []), dtype=np.float32)

    def step(self, action):
        if self._t < 0:
            raise RuntimeError("call reset() before step()")
        a = action
        if type(a) is not np.ndarray or a.dtype.kind != "f":
            try:
                a = np.asarray(action, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"action must be 3 finite numbers, got {action!r}") from None
        if a.shape != (3,):
            raise ValueError(f"action must have shape (3,), got shape {a.shape}")
        a0, a1, a2 = a.tolist()
        if not (math.isfinite(a0) and math.isfinite(a1) and math.isfinite(a2)):
            raise ValueError(f"action must be finite (no NaN or inf), got {action!r}")
        # clip to the action space (Gymnasium's convention for Box actions)
        a0 = -1.0 if a0 < -1.0 else (1.0 if a0 > 1.0 else a0)
        a1 = -1.0 if a1 < -1.0 else (1.0 if a1 > 1.0 else a1)
        a2 = -1.0 if a2 < -1.0 else (1.0 if a2 > 1.0 else a2)
        k = self._k
        idx = int((a0 + 1.0) * 0.5 * k)
        if idx >= k:
            idx = k - 1
        expected = (a1 + 1.0) * self._exp_scale
        speed = self._s_lo + (a2 + 1.0) * 0.5 * self._s_span
        slope = self._slopes[idx]
        load = self._load
        g = self._g

        # -- the footstep --------------------------------------------------------------
        wall, unc = 0.0, math.nan
        if self._bekker:
            model = self._model
            failed = model.fails(slope)
            z = math.inf if failed else 1e3 * model.sinkage(load, slope, g, speed, check=False)
        elif self._lookup:
            z_m, u_m, failed = self._distilled.sinkage(load, slope, g, speed, self._soil,
                                                       check=False)
            z, unc = (math.inf, math.nan) if failed else (1e3 * z_m, 1e3 * u_m)
        else:
            fs = self._footstep(self._soil).footstep(load, slope, g, speed)
            failed = fs.failed
            wall = fs.wall_s  # a simulation's wall time
            z = math.inf if failed else 1e3 * fs.sinkage_m
            unc = 1e3 * fs.uncertainty_m
        self._t += 1

        if failed:
            err = -math.inf
            r_err = r_depth = 0.0
            gait_exceeded = False
            self._prev = (0.0, expected * self._inv_exp, 0.0, slope / 45.0, speed)
        else:
            z *= self._scatter
            err = expected - z
            aerr = err if err >= 0.0 else -err
            cap = self._cap_mm
            r_err = -(aerr if aerr < cap else cap) * self._inv_err
            r_depth = -self.depth_cost * (z if z < cap else cap)
            gait_exceeded = aerr > self.gait_tolerance_mm
            # the soil statistic: log of measured over nominal sinkage on moderate slopes
            if slope <= RATIO_SLOPE_MAX_DEG:
                zn = self._nominal_mm(load, slope, g, speed)
                if 0.0 < zn < math.inf and z > 0.0:
                    lr = math.log(z / zn)
                    lr = self._lo_ratio if lr < self._lo_ratio else (self._hi_ratio if lr > self._hi_ratio else lr)
                    self._log_ratio_sum += lr
                    self._n_ratio += 1
                    self._ratio = math.exp(self._log_ratio_sum / self._n_ratio)
            zn_obs = z * self._inv_exp
            en = err * self._inv_tol
            self._prev = (zn_obs if zn_obs < 2.0 else 2.0, expected * self._inv_exp,
                          -10.0 if en < -10.0 else (10.0 if en > 10.0 else en), slope / 45.0, speed)
        terminated = failed or gait_exceeded
        r_prog = 0.0 if terminated else self.progress_reward
        r_fail = -self.failure_penalty if terminated else 0.0
        r_slow = -self.slow_cost * (1.0 - speed)
        reward = r_prog + r_err + r_depth + r_slow + r_fail
        truncated = (not terminated) and self._t >= self.max_steps
        self._last = (slope, 0.0 if failed else 1e-3 * z, failed)
        info = {"sinkage_mm": z, "expected_mm": expected, "error_mm": err, "slope_deg": slope,
                "speed": speed, "load_N": load, "candidate": idx, "failed": failed,
                "gait_exceeded": gait_exceeded, "soil": self._soil, "gravity": g,
                "backend": self.backend, "step_wall_s": wall,
                "reward_progress": r_prog, "reward_error": r_err, "reward_depth": r_depth,
                "reward_slow": r_slow, "reward_failure": r_fail}
        if unc == unc:  # the backend states its uncertainty (not nan)
            info["sinkage_uncertainty_mm"] = unc
        self._next_footstep()
        if self.render_mode == "human":
            self.render()
        return self._obs(), reward, terminated, truncated, info

    # -- helpers for planners and baselines -----------------------------------------------
    def _candidate(self, candidate_index: int, speed: float) -> tuple[float, float]:
        if self._t < 0:
            raise RuntimeError("call reset() first")
        i = _check_int("candidate_index", candidate_index, 0, self._k - 1)
        s = check_range("speed", speed, 0.0, 1.0)
        return self._slopes[i], s

    def _footstep(self, soil: str):
        """The ``rft``/``dem`` footstep backend on ``soil``, held by this env's mount, pivot and
        wrist spring."""
        return footstep_model(self.backend, soil, self.mount, self._pivot_height,
                              self.wrist_stiffness or None, self.wrist, self.bed_seed)

    def oracle_sinkage_mm(self, candidate_index: int, speed: float) -> float:
        """Sinkage (mm) the backend gives this step on candidate ``candidate_index`` at entry
        ``speed`` (0 .. 1), on the true (possibly hidden) soil, before the scatter;
        ``inf`` where the slope fails. Runs the backend (MuJoCo for ``rft``/``dem``)."""
        slope, s = self._candidate(candidate_index, speed)
        if self._bekker:
            if self._model.fails(slope):
                return math.inf
            return 1e3 * self._model.sinkage(self._load, slope, self._g, s, check=False)
        if self._lookup:  # the domain was checked when the env was made: no warning here
            z, _, failed = self._distilled.sinkage(self._load, slope, self._g, s, self._soil,
                                                   check=False)
            return math.inf if failed else 1e3 * z
        fs = self._footstep(self._soil).footstep(self._load, slope, self._g, s)
        return math.inf if fs.failed else 1e3 * fs.sinkage_m

    def model_sinkage_mm(self, candidate_index: int, speed: float, soil: str) -> float:
        """Sinkage (mm) of the env's fast model (``nominal``: Reece-Bekker or the distilled
        campaign) of ``soil`` at the true gravity and this step's load, on candidate
        ``candidate_index`` at entry ``speed`` (0 .. 1), before the scatter; ``inf`` where that
        soil's slope would fail. Where the backend is that model and ``soil`` the true one this
        is :meth:`oracle_sinkage_mm`; on ``rft``/``dem`` it is the oracle's microsecond stand-in."""
        if soil not in self._models:
            raise ValueError(f"soil must be one of {SOIL_CHOICES}, got {soil!r}")
        slope, s = self._candidate(candidate_index, speed)
        return self._models[soil].mm(self._load, slope, self._g, s)

    def informed_sinkage_mm(self, candidate_index: int, speed: float) -> float:
        """:meth:`model_sinkage_mm` of the true (possibly hidden) soil: what a planner that knows
        the soil and trusts the env's fast model expects. On the ``rft``/``dem`` backends it
        is the oracle's microsecond stand-in (the oracle itself runs the simulation for every
        candidate)."""
        return self.model_sinkage_mm(candidate_index, speed, self._soil)

    def nominal_sinkage_mm(self, candidate_index: int, speed: float) -> float:
        """:meth:`model_sinkage_mm` of Toyoura sand, the nominal soil: what a model-based
        planner that does not know the soil expects (``inf`` where Toyoura would fail)."""
        return self.model_sinkage_mm(candidate_index, speed, "toyoura")

    def decode_action(self, action) -> tuple[int, float, float]:
        """(candidate index, expected sinkage mm, speed) that ``action`` means (clipped to the
        action space, as :meth:`step` reads it)."""
        a0, a1, a2 = (min(max(float(x), -1.0), 1.0) for x in np.asarray(action, dtype=float))
        idx = min(int((a0 + 1.0) * 0.5 * self._k), self._k - 1)
        return idx, (a1 + 1.0) * self._exp_scale, self._s_lo + (a2 + 1.0) * 0.5 * self._s_span

    def action_for(self, candidate_index: int, expected_mm: float, speed: float) -> np.ndarray:
        """The action choosing ``candidate_index``, expecting ``expected_mm`` (clipped to
        [0, max_expected_mm]; ``inf`` allowed) at entry ``speed`` (clipped to
        ``step_speed_range``)."""
        i = _check_int("candidate_index", candidate_index, 0, self._k - 1)
        e = float(expected_mm)
        if math.isnan(e):
            raise ValueError(f"expected_mm must be a number (inf is clipped), got {expected_mm!r}")
        e = min(max(e, 0.0), self.max_expected_mm)
        s = min(max(check_finite("speed", speed), self.step_speed_range[0]), self.step_speed_range[1])
        a0 = -1.0 + (2.0 * i + 1.0) / self._k
        a1 = 2.0 * e / self.max_expected_mm - 1.0
        a2 = 2.0 * (s - self._s_lo) / self._s_span - 1.0 if self._s_span > 0 else 0.0
        return np.array([a0, a1, a2], dtype=np.float32)

    @property
    def candidate_slopes_deg(self) -> tuple[float, ...]:
        """Slopes (deg) of this step's candidate footholds."""
        return tuple(self._slopes)

    @property
    def true_soil(self) -> str:
        """The soil of the episode (hidden from the observation when ``observe_soil`` is False)."""
        return self._soil

    # -- rendering ------------------------------------------------------------------------
    def _build_scene(self):
        import mujoco

        from sinkenv.model import GripperIndex, bench_model

        model = bench_model(0.0, self._g, check_timestep=False)
        data = mujoco.MjData(model)
        index = GripperIndex.of(model)
        floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        mat = int(model.geom_matid[floor])
        if hasattr(model, "geom_sameframe"):
            # the floor was compiled untilted, in its body's frame: MuJoCo would then copy the
            # world frame to it and ignore a new geom_quat; make it compute the geom's frame
            model.geom_sameframe[floor] = 0
        self._scene = {"model": model, "data": data, "index": index, "floor": floor, "mat": mat,
                       "renderer": None}
        return self._scene

    def _pose(self) -> None:
        """Tilt the floor to the last foothold's slope and lower the gripper into it."""
        import mujoco

        from sinkenv.model import ground_quat

        sc = self._scene or self._build_scene()
        m, d, index = sc["model"], sc["data"], sc["index"]
        slope, sinkage_m, failed = self._last
        m.geom_quat[sc["floor"]] = ground_quat(slope)
        tint = {"toyoura": (1.0, 1.0, 1.0, 1.0), "regolith": (0.62, 0.62, 0.66, 1.0)}[self._soil]
        m.mat_rgba[sc["mat"]] = (1.0, 0.45, 0.4, 1.0) if failed else tint
        d.qpos[:] = m.qpos0
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        fromto = np.zeros(6)
        gap = min(mujoco.mj_geomDistance(m, d, int(g), sc["floor"], 1.0, fromto)
                  for g in index.collision_geoms)
        d.qpos[index.slide_qpos] -= gap + sinkage_m
        mujoco.mj_forward(m, d)

    def render(self):
        """``rgb_array``: an ``(height, width, 3)`` uint8 frame; ``human``: update the viewer."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; "
                            "use gym.make('GripperSinkage-v0', render_mode='rgb_array')")
            return None
        import mujoco

        from sinkenv.render import palm_camera

        self._pose()
        sc = self._scene
        m, d = sc["model"], sc["data"]
        if self.render_mode == "human":
            if self._viewer is None:
                import mujoco.viewer

                try:
                    self._viewer = mujoco.viewer.launch_passive(m, d)
                except Exception as exc:
                    raise RuntimeError(f"render_mode='human' could not open MuJoCo's viewer: {exc}") from exc
            self._viewer.sync()
            return None
        if sc["renderer"] is None:
            try:
                sc["renderer"] = mujoco.Renderer(m, height=self.height, width=self.width)
            except Exception as exc:
                raise RuntimeError(
                    "offscreen rendering needs OpenGL: set MUJOCO_GL=egl (Debian: libegl1 "
                    f"libegl-mesa0) or MUJOCO_GL=osmesa; MuJoCo said: {exc}") from exc
            opt = mujoco.MjvOption()
            opt.geomgroup[:] = 0
            opt.geomgroup[0] = 1  # the floor
            opt.geomgroup[2] = 1  # the gripper's visual geoms
            sc["option"] = opt
        renderer = sc["renderer"]
        renderer.update_scene(d, camera=palm_camera(m, d), scene_option=sc["option"])
        return renderer.render().copy()

    def close(self):
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        if self._scene is not None and self._scene.get("renderer") is not None:
            self._scene["renderer"].close()
        self._scene = None
        super().close()
