#!/usr/bin/env bash
# The load ramp's time compression, converged or not: the bench protocol at 66 N on the
# default ensemble (3 beds x 3 footprints), both entries, at compressions below the default
# x10 (docs/validation.md, "The load ramp's compression on the rigid wrist, and the two
# entries"). One `sinkenv bench` case a JSON, benchmarks/results/time_compression/
# ensemble_<slope>_<entry>_tc<K>.json; a case whose JSON exists is skipped, so a rerun resumes
# case by case. Two cases at a time, one thread each (2 cores), at nice 15 as Ray runs its
# workers, so that a foreground job (the tests, CI) takes the cores first.
#
#   bash benchmarks/compression_convergence.sh
#
# Cost (one thread, flat, a footprint to 66 N): x5 ~200 s, x2.5 ~400 s, x1.25 ~700 s; a case
# is 9 footprints, so the whole list is about 5 h on 2 cores.
set -uo pipefail
cd "$(dirname "$0")/.."
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}"
out=benchmarks/results/time_compression
mkdir -p "$out"

# slope entry compression, in the order they answer the question
cases=(
    "0 slow 2.5" "0 fast 2.5"
    "0 slow 1.25" "0 fast 1.25"
    "25 slow 2.5" "25 slow 1.25"
    "0 slow 5" "0 fast 5"
    "25 fast 2.5" "25 fast 1.25"
)

run_case() {
    local slope=$1 entry=$2 k=$3
    local json="$out/ensemble_${slope}_${entry}_tc${k}.json"
    if [ -f "$json" ]; then
        echo "== skip $json (done)"
        return 0
    fi
    echo "== $(date -u +%FT%TZ) start slope $slope, $entry entry, compression x$k"
    NUMBA_NUM_THREADS=1 nice -n 15 python -m sinkenv bench --entry "$entry" --slopes "$slope" \
        --time-compression "$k" --json "$json" --quiet \
        > "$out/ensemble_${slope}_${entry}_tc${k}.log" 2>&1
    echo "== $(date -u +%FT%TZ) end slope $slope, $entry entry, x$k: exit $?"
}

for ((i = 0; i < ${#cases[@]}; i += 2)); do
    run_case ${cases[i]} &
    if [ $((i + 1)) -lt ${#cases[@]} ]; then
        run_case ${cases[i + 1]} &
    fi
    wait
done
echo "== $(date -u +%FT%TZ) done"
