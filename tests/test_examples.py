"""The examples run, at a size the suite can afford."""

import numpy as np
from script_loader import load_script


def _load(name: str):
    return load_script(f"examples/{name}.py")


def test_the_disc_punch_example_fills_strikes_and_punches_a_small_bed(tmp_path):
    """400 grains in an 80 x 60 mm box, struck off at 30 mm, a 40 mm disc pushed 6 mm down:
    the strike-off leaves fewer grains, the force is zero in the air and positive once the
    disc is in the sand, and it grows with depth."""
    out = _load("disc_punch").main([
        "--n", "400", "--box-mm", "80,60", "--fill-top-mm", "120", "--strike-mm", "30",
        "--disc-mm", "40", "--speed-mm-s", "30", "--time", "0.2", "--settle", "0.3,0.05",
        "--plot", str(tmp_path / "punch.png")])
    assert 0 < out["n"] < 400
    force = out["force_N"]
    assert np.all(np.isfinite(force))
    assert force[0] == 0.0, "the disc starts above every grain"
    assert force[-20:].mean() > 0.2, "no force once the disc is in the sand"
    assert force[-20:].mean() > force[: len(force) // 2].mean()
    assert (tmp_path / "punch.png").is_file()
