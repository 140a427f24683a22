#!/usr/bin/env bash
# Instruction counts of the solver, free of timing noise: valgrind's cachegrind (no cache
# simulation) counts the instructions of `bearing simulate` on the paper's large outer defect
# (6206, 1500 rpm, 1000 N, 2 mm at 0 degrees) for two stop times, and the difference is the cost
# of the extra simulated time alone (start-up, the K procedure and the CSV header cancel). One
# output column (housing.ax) every 1e-4 s, so the CSV costs little. Per method: instructions per
# simulated second and per solver step (the steps from the CLI's own count).
#
# Usage: scripts/bench_instructions.sh   (BEARING=path/to/bearing to measure another build)
# Needs valgrind (scripts/prereqs.sh installs it for the leak check). Figures: BENCHMARKS.md.
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BEARING="${BEARING:-$REPO_ROOT/target/release/bearing}"
SHORT=0.05
LONG=0.25

if ! command -v valgrind >/dev/null 2>&1; then
    echo "error: valgrind is not installed (apt-get install valgrind)" >&2
    exit 2
fi
if [ ! -x "$BEARING" ]; then
    echo "error: $BEARING is missing: build it with 'bash scripts/main.sh' or 'cargo build --release'" >&2
    exit 2
fi

WORK="$(mktemp -d "${TMPDIR:-/tmp}/bearing-instr.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT

echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1)"
echo "date:    $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "binary:  $BEARING"
echo "valgrind: $(valgrind --version)"
echo

# "<instructions> <solver steps>" of one run.
count() {
    local method="$1" stop="$2"
    local out="$WORK/run.csv" log="$WORK/cg.log" stderr="$WORK/stderr"
    valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
        --log-file="$log" "$BEARING" simulate \
        --set defect.kind=outer --set defect.width=2mm --set "solver.method=$method" \
        --stop-time "$stop" --output-interval 1e-4 --outputs housing.ax \
        --out "$out" --no-sidecar --no-progress >/dev/null 2>"$stderr"
    local ir steps
    ir="$(sed -n 's/.*I *refs: *\([0-9,]*\).*/\1/p' "$log" | tr -d ',')"
    steps="$(sed -n 's/.* \([0-9]*\) solver steps.*/\1/p' "$stderr")"
    if [ -z "$ir" ] || [ -z "$steps" ]; then
        echo "error: could not read the counts (valgrind log $log, stderr: $(cat "$stderr"))" >&2
        exit 1
    fi
    echo "$ir $steps"
}

printf '| method | instructions, %s s | instructions, %s s | steps, %s s | steps, %s s | instructions per simulated s | per solver step |\n' "$SHORT" "$LONG" "$SHORT" "$LONG"
printf '|---|---|---|---|---|---|---|\n'
for method in rk4 dopri5; do
    read -r ir_short steps_short < <(count "$method" "$SHORT")
    read -r ir_long steps_long < <(count "$method" "$LONG")
    awk -v m="$method" -v a="$ir_short" -v b="$ir_long" -v sa="$steps_short" -v sb="$steps_long" \
        -v ta="$SHORT" -v tb="$LONG" 'BEGIN {
        d = b - a; ds = sb - sa;
        printf "| %s | %d | %d | %d | %d | %.4g | %.0f |\n", m, a, b, sa, sb, d / (tb - ta), d / ds
    }'
done
