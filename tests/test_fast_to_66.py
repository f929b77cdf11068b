"""``benchmarks/fast_to_66.py`` pairs the bench protocol's fast entry with the slow one and with
the campaign's fast rows, footprint by footprint: on the committed flat-ground runs it gives the
figures docs/validation.md quotes."""
from script_loader import ROOT, load_script


def test_the_flat_fast_entry_against_slow_and_against_the_campaigns_rise(capsys):
    script = load_script("benchmarks/fast_to_66.py")
    assert script.main(["--runs", str(ROOT / "benchmarks/results/time_compression/fp")]) == 0
    out = capsys.readouterr().out
    assert "against the slow entry: +0.6 +- 7.6 % (9 pairs on 3 beds; 12.98 -> 13.05 mm)" in out
    assert "read on the rise to 99 N: +4.4 +- 5.8 % (9 pairs on 3 beds; 12.50 -> 13.05 mm)" in out
