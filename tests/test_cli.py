"""The ``sinkenv`` command line: bench output, render, and clear errors on bad input."""

import json
import subprocess
import sys

import pytest

from sinkenv.bench.cases import DEFAULT_BED_SEEDS
from sinkenv.cli import main


def test_bench_prints_table_and_writes_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--backend", "rigid", "--slopes", "0,15", "--json", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "sinkage mm" in text and "12.98" not in text  # the bench measured the slow entry only
    assert main(["bench", "--backend", "rigid", "--slopes", "0", "--entry", "slow", "--quiet"]) == 0
    assert "12.98" in capsys.readouterr().out  # the reference column at 0 deg, slow entry
    cases = json.loads(out.read_text())["cases"]
    assert [c["slope_deg"] for c in cases] == [0.0, 15.0]
    for c in cases:
        assert c["entry"] == "fast" and c["backend"] == "rigid"
        assert len(c["curve"]["load_N"]) == len(c["curve"]["sinkage_mm"]) > 100
        assert c["sinkage_mm"] == pytest.approx(c["curve"]["sinkage_mm"][-1])
        assert c["peak_load_N"] == pytest.approx(66.0)


def test_bench_plot_is_written(tmp_path):
    png = tmp_path / "curves.png"
    assert main(["bench", "--backend", "rigid", "--slopes", "0", "--plot", str(png), "--quiet"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args,needle", [
    (["bench", "--slopes", "90"], "slope_deg"),
    (["bench", "--gravity", "pluto"], "gravity"),
    (["bench", "--gravity", "-3"], "gravity"),
    (["bench", "--peak-load", "nan"], "peak_load"),
    (["bench", "--backend", "rigid", "--timestep", "0.01"], "timestep"),
    (["bench", "--young-scale", "5"], "young_scale"),
    (["bench", "--radius-mm", "0.1"], "radius"),
    (["bench", "--time-compression", "0"], "time_compression"),
])
def test_bad_input_exits_nonzero_with_a_message(args, needle, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_slopes_all_means_every_bench_slope():
    from sinkenv.cli import build_parser

    args = build_parser().parse_args(["bench", "--slopes", "all"])
    assert args.slopes == [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0]
    assert args.backend == "dem"


def test_a_list_that_starts_with_a_negative_number_is_read_as_the_option_value(tmp_path, capsys):
    # the README writes `--footprints-mm -30,0,30`; argparse alone takes "-30,0,30" for an option
    out = tmp_path / "b.json"
    assert main(["bench", "--backend", "bekker", "--entry", "slow", "--footprints-mm", "-30,0,30",
                 "--quiet", "--json", str(out)]) == 0
    from sinkenv.cli import _attach_negative_lists

    assert _attach_negative_lists(["sweep", "--footprints-mm", "-30,0,30", "--slopes", "0,5"]) == [
        "sweep", "--footprints-mm=-30,0,30", "--slopes", "0,5"]
    assert _attach_negative_lists(["--peak-load", "-5"]) == ["--peak-load", "-5"]  # argparse's own


def test_console_entry_point_runs_as_module():
    p = subprocess.run([sys.executable, "-m", "sinkenv", "bench", "--slopes", "abc"],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "--slopes" in p.stderr


def test_render_writes_an_image_of_the_gripper(tmp_path):
    import matplotlib.image

    png = tmp_path / "rest.png"
    assert main(["render", "--out", str(png), "--width", "320", "--height", "240"]) == 0
    img = matplotlib.image.imread(png)[..., :3]
    assert img.shape == (240, 320, 3)
    # the white phalanges stand out against the sand-coloured floor and the dark sky
    white = (img > 0.85).all(axis=-1)
    assert 0.002 < white.mean() < 0.3
    assert img.std() > 0.05


def test_repose_command_prints_and_writes_json(tmp_path, capsys):
    out, png = tmp_path / "repose.json", tmp_path / "heap.png"
    assert main(["repose", "--soil", "regolith", "--tube-radius-factor", "10", "--fill-ratio", "1.5",
                 "--json", str(out), "--plot", str(png), "--quiet"]) == 0
    assert "angle of repose" in capsys.readouterr().out
    d = json.loads(out.read_text())
    assert d["soil"] == "regolith" and d["particle_radius_mm"] == 4.0
    assert 0.0 < d["angle_deg"] < 60.0 and d["wall_s"] > 0.0
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_a_first_dem_bench_off_a_terminal_logs_each_phase_in_at_most_30_lines(
        tmp_path, monkeypatch, capsys):
    """`sinkenv bench 2>&1 | cat` on a fresh machine: the kernels, each bed built, each
    footprint, then the table; a line each, not a bar's hundreds (the DEM is stood in for)."""
    import sinkenv.beds as beds
    from sinkenv.bench import BenchCase
    from sinkenv.bench.simulation import BenchResult, LoadCurve

    built = []

    def fake_prepare(spec, cache_dir=None, progress=False):
        built.append(spec.seed)
        return beds.Bed(spec, *[__import__("numpy").zeros((1, 3))] * 3,
                        __import__("numpy").full(1, spec.radius), {"packing_bulk": 0.55})

    def fake_simulate(self, progress=False, offset=0.0, seed=None):
        z = 0.012 + 0.001 * (seed or 0) + 0.1 * offset
        curve = LoadCurve(time_s=[0.0, 1.0], load_N=[5.0, 66.0], sinkage_m=[0.0, z])
        return None, BenchResult(self.slope_deg, self.entry, self.gravity, "dem", 66.0, z, curve,
                                 0.0, 0.0, 0.0, 1.0, 1.0, extras={"packing_bulk": 0.55})

    monkeypatch.setattr(beds, "cache_path", lambda spec, cache_dir=None: tmp_path / "none.npz")
    monkeypatch.setattr(beds, "prepare_bed", fake_prepare)
    monkeypatch.setattr(BenchCase, "simulate", fake_simulate)
    assert main(["bench"]) == 0
    out = capsys.readouterr()
    lines = (out.err + out.out).strip().splitlines()
    assert len(lines) <= 30, "\n".join(lines)
    beds_n = len(DEFAULT_BED_SEEDS)  # the default ensemble: its beds x 3 footprints
    assert built == list(DEFAULT_BED_SEEDS)
    assert sum(ln.startswith("bed ") and "1/1 built" in ln for ln in lines) == beds_n
    assert sum("footprint" in ln or f"/{3 * beds_n} " in ln for ln in lines) >= 3 * beds_n
    assert any(ln.startswith("DEM kernels: 1/1 ready") for ln in lines)
    assert "settle t=" not in out.err + out.out


def test_a_first_dem_bench_on_a_terminal_shows_one_bar_per_phase(tmp_path, monkeypatch):
    """On a terminal: a bar for the kernels, one per bed built, one over the footprints."""
    import numpy as np

    import sinkenv.beds as beds
    import sinkenv.progress as progress
    from sinkenv.bench import BenchCase
    from sinkenv.bench.simulation import BenchResult, LoadCurve

    bars = []

    class Recorded(progress.tqdm):
        def __init__(self, *a, **kw):
            super().__init__(*a, **kw)
            bars.append(self)

    def fake_simulate(self, progress=False, offset=0.0, seed=None):
        curve = LoadCurve(time_s=[0.0, 1.0], load_N=[5.0, 66.0], sinkage_m=[0.0, 0.012])
        return None, BenchResult(self.slope_deg, self.entry, self.gravity, "dem", 66.0, 0.012,
                                 curve, 0.0, 0.0, 0.0, 1.0, 1.0)

    monkeypatch.setattr(progress, "interactive", lambda: True)
    monkeypatch.setattr(progress, "tqdm", Recorded)
    monkeypatch.setattr(beds, "cache_path", lambda spec, cache_dir=None: tmp_path / "none.npz")
    monkeypatch.setattr(beds, "prepare_bed", lambda spec, **kw: beds.Bed(
        spec, *[np.zeros((1, 3))] * 3, np.full(1, spec.radius), {}))
    monkeypatch.setattr(BenchCase, "simulate", fake_simulate)
    assert main(["bench"]) == 0
    descs = [b.desc for b in bars]
    assert descs[0] == "DEM kernels"
    assert sum(d.startswith("bed ") for d in descs) == len(DEFAULT_BED_SEEDS)
    assert sum(d.startswith("0 deg, ") for d in descs) == 1
    assert all(b.n == b.total for b in bars), [(b.desc, b.n, b.total) for b in bars]


def test_default_dem_cases_get_the_campaigns_pooled_ci_beside_their_own(tmp_path, monkeypatch,
                                                                       capsys):
    """Where the campaign's scatter record covers a case (default settings but the seeds, its
    soil, gravity, entry, slope range and footprints a bed), `sinkenv bench` adds the CI that
    scatter gives its beds; a setting that changes the scatter gets none (the DEM stood in for)."""
    import numpy as np
    from scipy import stats

    import sinkenv.beds as beds
    import sinkenv.cli as cli
    from sinkenv.bench import BenchCase
    from sinkenv.bench.simulation import BenchResult, LoadCurve

    def fake_simulate(self, progress=False, offset=0.0, seed=None):
        z = 0.012 + 0.001 * (seed or 0) + 0.1 * offset
        curve = LoadCurve(time_s=[0.0, 1.0], load_N=[5.0, 66.0], sinkage_m=[0.0, z])
        return None, BenchResult(self.slope_deg, self.entry, self.gravity, "dem", 66.0, z, curve,
                                 0.0, 0.0, 0.0, 1.0, 1.0)

    monkeypatch.setattr(beds, "cache_path", lambda spec, cache_dir=None: tmp_path / "none.npz")
    monkeypatch.setattr(beds, "prepare_bed", lambda spec, **kw: beds.Bed(
        spec, *[np.zeros((1, 3))] * 3, np.full(1, spec.radius), {}))
    monkeypatch.setattr(BenchCase, "simulate", fake_simulate)
    rec = {"soil": "toyoura", "gravity": "earth", "entries": ["fast", "slow"],
           "slopes_deg": [0.0, 35.0], "footprints_per_bed": 3, "sd": 0.05, "df": 20,
           "n_cases": 10, "bartlett_p": 0.5, "level": 0.95, "table": "t.csv", "rows": 90,
           "date": "2026-12-22"}
    monkeypatch.setattr(cli, "pooled_ci_record", lambda path=None: rec)
    out = tmp_path / "b.json"
    assert main(["bench", "--quiet", "--json", str(out)]) == 0
    (case,) = json.loads(out.read_text())["cases"]
    beds_n = len(DEFAULT_BED_SEEDS)
    assert case["n_beds"] == beds_n
    want = stats.t.ppf(0.975, 20) * 0.05 / beds_n ** 0.5 * case["sinkage_mm"]
    assert case["sinkage_ci_pooled_mm"] == pytest.approx(want)
    assert case["ci_pooled"]["df"] == 20 and "sinkage_ci_mm" in case  # its own CI kept too
    assert f"+- {want:.2f} mm" in capsys.readouterr().out
    # a softer grain scatters otherwise: no pooled CI; nor a soil the record has not measured
    for extra in (["--young-scale", "0.2"], ["--soil", "regolith"], ["--footprints-mm", "0"]):
        other = tmp_path / f"{extra[0][2:]}.json"
        assert main(["bench", "--quiet", "--json", str(other), *extra]) == 0
        assert "sinkage_ci_pooled_mm" not in json.loads(other.read_text())["cases"][0], extra


def test_bench_says_when_the_pooled_scatter_is_of_fewer_rows_than_its_table(tmp_path):
    from sinkenv.campaign_table import COLUMNS, write_results
    from sinkenv.cli import _stale_scatter_note

    rows = [dict(dict.fromkeys(COLUMNS, ""), key=f"dem|toyoura|earth|0|slow|4|{s}|x0|peak1.5",
                 status="ok", finished_at="2026-12-22T12:00:00", code_version="v1")
            for s in range(3)]
    write_results(tmp_path / "t.csv", rows)
    note = _stale_scatter_note({"table": "t.csv", "rows": 2}, root=tmp_path)
    assert "of 2 rows of t.csv, which holds 3 now" in note and "--scatter-json" in note
    assert _stale_scatter_note({"table": "t.csv", "rows": 3}, root=tmp_path) is None
    assert _stale_scatter_note({"table": "gone.csv", "rows": 3}, root=tmp_path) is None
