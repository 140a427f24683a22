#!/usr/bin/env bash
# Whole-process timing of the native CLI: `bearing simulate` of the default scenario (6206,
# 1500 rpm, 1000 N, no defect, 6 us RK4) for 1 s and 10 s of simulated time with a CSV row every
# 1e-4 s, i.e. start-up + integration + CSV formatting + writing the file. Prints the wall time and
# the simulated seconds per wall second. Figures are recorded in BENCHMARKS.md.
#
# Usage: scripts/bench_whole_process.sh [RUNS]   (RUNS per duration, default 3)
# Uses hyperfine when it is installed, else /usr/bin/time (or bash's `time`). Builds the release
# binary first if it is missing (set BEARING=path/to/bearing to time another build).
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
RUNS="${1:-3}"
BEARING="${BEARING:-$REPO_ROOT/target/release/bearing}"

if [ ! -x "$BEARING" ]; then
    echo "building $BEARING (cargo build --release --bin bearing)" >&2
    (cd "$REPO_ROOT" && cargo build --release --bin bearing)
fi

WORK="$(mktemp -d "${TMPDIR:-/tmp}/bearing-bench.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT

echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1)"
echo "date:    $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "binary:  $BEARING"
echo "load:    $(cut -d' ' -f1-3 /proc/loadavg) (1/5/15 min load average before the runs)"
echo

cmd_for() {
    printf '%q simulate --stop-time %s --output-interval 1e-4 --out %q --no-progress' \
        "$BEARING" "$1" "$WORK/run_$1.csv"
}

# "<wall seconds> <max RSS KB>" of one run: /usr/bin/time (wall to 10 ms), else date (no RSS).
wall_of_run() {
    local stop="$1"
    if [ -x /usr/bin/time ]; then
        # time's line comes last, after the child's own stderr.
        { /usr/bin/time -f '%e %M' bash -c "exec $(cmd_for "$stop")" 2>&1 >/dev/null; } | tail -n 1
    else
        local t0 t1
        t0="$(date +%s.%N)"
        bash -c "$(cmd_for "$stop")" 2>/dev/null
        t1="$(date +%s.%N)"
        awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f 0\n", b - a }'
    fi
}

for stop in 1 10; do
    echo "== bearing simulate --stop-time $stop --output-interval 1e-4 ($RUNS runs)"
    if command -v hyperfine >/dev/null 2>&1; then
        hyperfine --warmup 1 --runs "$RUNS" --export-json "$WORK/h_$stop.json" "$(cmd_for "$stop")"
        mean="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["results"][0]["mean"])' "$WORK/h_$stop.json" 2>/dev/null || true)"
        if [ -n "$mean" ]; then
            awk -v s="$stop" -v w="$mean" \
                'BEGIN { printf "mean wall %.3f s -> %.3f simulated s per wall s\n", w, s / w }'
        fi
    else
        walls=()
        for _ in $(seq "$RUNS"); do
            walls+=("$(wall_of_run "$stop")")
        done
        printf '%s\n' "${walls[@]}" | sort -n | awk -v s="$stop" '
            { w[NR] = $1; if ($2 > rss) rss = $2 }
            END {
                med = (NR % 2) ? w[(NR + 1) / 2] : (w[NR / 2] + w[NR / 2 + 1]) / 2
                printf "wall (s): min %.2f  median %.2f  max %.2f   max RSS %.1f MB\n", w[1], med, w[NR], rss / 1024
                printf "simulated s per wall s: %.3f (median), %.3f (best)\n", s / med, s / w[1]
            }'
    fi
    rows="$(($(wc -l <"$WORK/run_$stop.csv") - 1))"
    size="$(du -h "$WORK/run_$stop.csv" | cut -f1)"
    echo "CSV: $rows rows, $size"
    echo
done
