#!/usr/bin/env bash
# Instructions per simulated sample of the user workloads, measured with valgrind/callgrind
# (docs/PERFORMANCE.md, "Instruction counts"). Load-independent, unlike CPU time.
#
#   scripts/workload_instructions.sh [FILTER ...]   # default: every workload
#
# Builds the release example `workloads` of haptic-iss and runs each FILTER under
# callgrind with 1 and with 3 repetitions (each after one warm-up run), then prints
# (Ir(3) − Ir(1)) / (2 · samples): process start and the example's own set-up cancel,
# everything one run of the workload does (for `sweep_default` and `faults_default`:
# scenarios, controllers, every simulation and the verdicts) stays in.
#
# FILTER is the example's: a substring of the workload names, so `paper/c3` also runs
# `paper/c3-foh`; samples are then summed over every matched workload and the figure is
# their mean (paper/c3 alone = 2 · mean(paper/c3) − paper/c3-foh, both having 9500 samples).
# Environment: CARGO_TARGET_DIR (as for cargo), KEEP=1 keeps the callgrind output files.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v valgrind >/dev/null; then
    echo "error: valgrind not found; install it (e.g. apt-get install valgrind)" >&2
    exit 1
fi
cargo build --release -q -p haptic-iss --example workloads
bin=${CARGO_TARGET_DIR:-target}/release/examples/workloads
if [[ ! -x "$bin" ]]; then
    echo "error: $bin was not built (run: cargo build --release -p haptic-iss --example workloads)" >&2
    exit 1
fi

filters=("$@")
if (( ${#filters[@]} == 0 )); then
    filters=(sweep_default faults_default paper/ moving_hand_60s/)
fi
out=$(mktemp -d)
trap '[[ "${KEEP:-0}" == 1 ]] || rm -rf "$out"' EXIT

# Total instructions (Ir) of one callgrind run of the example.
ir() {
    local name=$1 filter=$2 repeats=$3
    valgrind --tool=callgrind --callgrind-out-file="$out/$name.$repeats.out" "$bin" "$filter" "$repeats" \
        >/dev/null 2>"$out/$name.$repeats.err"
    sed -n 's/^\(summary\|totals\): *\([0-9]*\).*/\2/p' "$out/$name.$repeats.out" | head -n 1
}

for filter in "${filters[@]}"; do
    # The workloads the filter matches, one at a time when it names a family (ends in /).
    if [[ "$filter" == */ ]]; then
        mapfile -t names < <("$bin" "$filter" 1 | sed 's/:.*//')
    else
        names=("$filter")
    fi
    for name in "${names[@]}"; do
        samples=$("$bin" "$name" 1 | sed -n 's/^[^:]*: \([0-9]*\) samples.*/\1/p' | paste -sd+ | bc)
        tag=${name//\//_}
        i1=$(ir "$tag" "$name" 1)
        i3=$(ir "$tag" "$name" 3)
        echo "$name: $samples samples per run, $(echo "scale=1; ($i3 - $i1) / (2 * $samples)" | bc) instructions per simulated sample"
    done
done
