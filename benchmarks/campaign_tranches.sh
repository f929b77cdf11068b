#!/usr/bin/env bash
# The DEM campaign of issue 20, one tranche after another: each (soil, gravity) pair is its
# own table, benchmarks/results/campaign_<soil>_<gravity>.csv, with both entries, slopes 0 to
# 40 deg, the default ensemble of 4 beds x 3 footprints (3 beds until 2026-12-22: the
# Toyoura/Earth table's fourth bed is added to it), curves to 1.5 x the planet's bench peak.
#
# Every tranche resumes (finished rows are kept), so running this again after a stop, on the
# same code version, picks up where it was. Stop it with kill on its process group.
#
#   bash benchmarks/campaign_tranches.sh                 # every tranche, in order
#   bash benchmarks/campaign_tranches.sh regolith:moon   # one (or several) of them
#   PRIORITY="15,35:slow 25,35:fast" bash benchmarks/campaign_tranches.sh toyoura:earth
#       # those slopes and entries first (into the same table), then the rest of the tranche
#   SEEDS=0,1 bash benchmarks/campaign_tranches.sh regolith:earth
#       # the first two beds of every case only (a coarser table sooner; run it again
#       # without SEEDS later and the other beds' rows join the same table)
#
# Cost on 2 cores (2026-12, AMD EPYC) at the load law's default compression x5 (since
# 2026-12-21): about 10 min a row on a worker (2.5 x the x10 rows', whose tranche took 11.3 h
# of rows), 216 rows a tranche (162 at 3 beds), so about 18 h a tranche on 2 workers (several
# sessions: it resumes), plus ~50 min building its 40 beds where they are not cached.
set -euo pipefail
cd "$(dirname "$0")/.."

tranches=("$@")
if [ ${#tranches[@]} -eq 0 ]; then
    tranches=(toyoura:earth regolith:earth regolith:moon regolith:mars)
fi

# Run this checkout's code, whatever else is installed (a later `pip install .` elsewhere
# must not change the code a tranche resumes with), and say which code version it is.
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}"
here=$(python -c "import sinkenv, pathlib; print(pathlib.Path(sinkenv.__file__).resolve().parent)")
if [ "$here" != "$PWD/sinkenv" ]; then
    echo "sinkenv imports from $here, not this checkout ($PWD/sinkenv): stopping" >&2
    exit 1
fi

# One compile target for every machine kind. numba compiles the DEM kernels for the host CPU
# (fastmath contraction and reassociation: AVX-512 on one machine, AVX2 on the next give other
# bits), and numpy and OpenBLAS pick kernels by CPU too, so a bed built from one seed on two
# machine kinds is two beds, and the sweep refuses to extend a table's bed on another kind
# (<table>.other_beds.csv). Pinned to x86-64-v3 (AVX2 + FMA, what every machine lent so far
# has), with numpy's and OpenBLAS's AVX-512 kernels off and a bed cache of its own, any such
# machine builds the same bed. Cost on a znver3 host: ~6 % (benchmarks/dem_scaling.py, 30 000
# spheres, one thread: 4.95e6 against 5.25e6 particle-steps/s, beside the campaign).
pinned() {
    ( source benchmarks/pinned_env.sh && "$@" )  # a subshell: the pin ends with the command
}
# The Toyoura/Earth table's rows to 2026-12-22 ran on the host code of znver4 machines; their
# beds are extended only there, by a second pass on the host target (elsewhere it is skipped:
# a bed built on another host is refused after minutes of building it).
LEGACY_HOST=znver4
host=$(python -c "import llvmlite.binding as b; print(b.get_host_cpu_name())")

for tranche in "${tranches[@]}"; do
    soil=${tranche%%:*}
    gravity=${tranche##*:}
    version=$(python -c "from sinkenv.io import code_version; print(code_version('dem'))")
    echo "== $(date -u +%FT%TZ) tranche $soil / $gravity, code version $version"
    grid=(--soils "$soil" --gravities "$gravity" --seeds "${SEEDS:-0,1,2,3}" --footprints-mm=-30,0,30
          --peak-factor 1.5 --workers "${WORKERS:-2}"
          --out "benchmarks/results/campaign_${soil}_${gravity}.csv")
    passes=(pinned)
    if [ "$tranche" = "toyoura:earth" ] && [ "$host" = "$LEGACY_HOST" ]; then
        passes+=(env)  # `env CMD` runs CMD as it is: the host target
    fi
    for pass in "${passes[@]}"; do
        echo "== $(date -u +%FT%TZ) pass: $pass"
        for first in ${PRIORITY:-}; do
            echo "== $(date -u +%FT%TZ) first: slopes ${first%%:*}, entries ${first##*:}"
            "$pass" python -m sinkenv sweep --backend dem --slopes "${first%%:*}" \
                --entries "${first##*:}" "${grid[@]}"
        done
        "$pass" python -m sinkenv sweep --backend dem --slopes 0,5,10,15,20,25,30,35,40 \
            --entries slow,fast "${grid[@]}"
    done
done
echo "== $(date -u +%FT%TZ) done: ${tranches[*]}"
