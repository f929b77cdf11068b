#!/usr/bin/env bash
# The load ramp's time compression, converged or not: the bench protocol at 66 N on the
# default ensemble (3 beds x 3 footprints), both entries, at compressions below the default
# (docs/validation.md, "The load ramp's compression on the rigid wrist, and the two entries").
# One `sinkenv bench` run a footprint, its own JSON,
# benchmarks/results/time_compression/fp/<slope>_<entry>_tc<K>_s<bed>_x<mm>.json; a footprint
# whose JSON exists is skipped, so a rerun (a new session) resumes footprint by footprint and
# loses at most the two runs in flight. Two lanes at a time, one thread each (2 cores), at
# nice 15 as Ray runs its workers, so that a foreground job (the tests, CI) takes the cores
# first. `python benchmarks/compression_summary.py` pools the footprints (mean +- 95 % CI over
# beds, fast against slow paired by footprint).
#
#   bash benchmarks/compression_convergence.sh            # the whole list, in order
#   bash benchmarks/compression_convergence.sh "0 slow 5" "0 fast 5"   # the named cases only
#
# Cost (one thread, flat, a footprint to 66 N): x10 ~100 s, x5 ~250 s, x2.5 ~450 s,
# x1.25 ~700 s; a case is 9 footprints.
set -uo pipefail
cd "$(dirname "$0")/.."
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}"
out=benchmarks/results/time_compression/fp
mkdir -p "$out"

# slope entry compression, in the order they answer the question; the two lanes run the
# even and the odd entries of this list
cases=(
    "0 slow 5" "0 fast 5"
    "0 slow 2.5" "0 fast 2.5"
    "25 slow 5" "25 fast 5"
    "0 slow 1.25" "0 fast 1.25"
    "25 slow 2.5" "25 fast 2.5"
)
if [ $# -gt 0 ]; then cases=("$@"); fi
seeds=(0 1 2)
footprints=(-30 0 30)

run_footprint() {
    local slope=$1 entry=$2 k=$3 seed=$4 x=$5
    local stem="$out/${slope}_${entry}_tc${k}_s${seed}_x${x}"
    [ -f "$stem.json" ] && return 0
    echo "== $(date -u +%FT%TZ) start slope $slope $entry x$k bed $seed footprint $x mm"
    NUMBA_NUM_THREADS=1 nice -n 15 python -m sinkenv bench --entry "$entry" --slopes "$slope" \
        --time-compression "$k" --seeds "$seed" --footprints-mm "$x" --json "$stem.json" \
        --quiet > "$stem.log" 2>&1
    echo "== $(date -u +%FT%TZ) end slope $slope $entry x$k bed $seed footprint $x mm: exit $?"
}

lane() {  # every other case of the list, starting at $1
    local i s x
    for ((i = $1; i < ${#cases[@]}; i += 2)); do
        for s in "${seeds[@]}"; do
            for x in "${footprints[@]}"; do
                run_footprint ${cases[i]} "$s" "$x"
            done
        done
    done
}

lane 0 &
lane 1 &
wait
echo "== $(date -u +%FT%TZ) done"
