#!/usr/bin/env bash
# Whole-process real-time factors of the packaged bearing FMU on the paper's large outer defect
# (defect.kind = outer, defect.width = 2 mm at 0 degrees; 6206, 1500 rpm, 1000 N, from rest),
# an output row every 1e-4 s (10 kHz) with every output, for each solver: rk4 at 6 us (the
# paper's method, solver.method = 1) and dopri5 (the default, solver.method = 2):
#
#   (a) `bearing run-fmu`, the project's Rust FMI importer, for 1 s and 10 s simulated (so the
#       scaling with simulated time shows), writing CSV and Parquet (`--out FILE.parquet`):
#       process start, unzipping and loading the FMU, integration, every output at every
#       communication point, the file and its JSON sidecar;
#   (b) the same through fmpy, `fmpy.simulate_fmu` + `fmpy.util.write_csv` in a fresh Python
#       process (interpreter start and imports included), for 1 s simulated.
#
# Each command runs once untimed (warm-up: page cache, the FMU's extraction paths), then RUNS
# times. Prints a markdown table (median wall, min-max, real-time factor = simulated s per wall s
# at the median, max RSS) and a machine line for BENCHMARKS.md.
#
# Usage: scripts/bench_realtime.sh [RUNS]   (RUNS per row, default 5)
# Environment:
#   BEARING_FMU      the FMU (default fmu-out/DeepGrooveBallBearing.fmu)
#   BEARING          the CLI binary (default target/release/bearing)
#   STOP_TIMES       simulated seconds for run-fmu (default "1 10")
#   FMPY_STOP_TIMES  simulated seconds for fmpy (default "1"; empty to skip fmpy)
# Both the FMU and the binary come from `bash scripts/main.sh`; the script does not build them.
# fmpy runs in .venv-bench, created from requirements-bench.txt when missing or out of date
# (scripts/prereqs.sh's _venv). Uses hyperfine when installed, else date + /usr/bin/time.
set -euo pipefail

# shellcheck source=scripts/prereqs.sh
source "$(dirname "${BASH_SOURCE[0]}")/prereqs.sh"

RUNS="${1:-5}"
FMU="${BEARING_FMU:-$REPO_ROOT/fmu-out/DeepGrooveBallBearing.fmu}"
BEARING="${BEARING:-$REPO_ROOT/target/release/bearing}"
STOP_TIMES="${STOP_TIMES-1 10}"
FMPY_STOP_TIMES="${FMPY_STOP_TIMES-1}"
BENCH_VENV="$REPO_ROOT/.venv-bench"

if ! [[ "$RUNS" =~ ^[1-9][0-9]*$ ]]; then
    echo "usage: $0 [RUNS]  (RUNS a positive integer)" >&2
    exit 2
fi
missing=0
if [ ! -f "$FMU" ]; then
    echo "error: the FMU $FMU is missing (set BEARING_FMU, or build it)" >&2
    missing=1
fi
if [ ! -x "$BEARING" ]; then
    echo "error: the binary $BEARING is missing (set BEARING, or build it)" >&2
    missing=1
fi
if [ "$missing" -ne 0 ]; then
    echo "       run \`bash scripts/main.sh\` first: it builds target/release/bearing and packages fmu-out/DeepGrooveBallBearing.fmu" >&2
    exit 2
fi

if [ -n "$FMPY_STOP_TIMES" ]; then
    # The venv's chatter goes to stderr: stdout is the report.
    _venv "$BENCH_VENV" "$REPO_ROOT/requirements-bench.txt" >&2
fi

WORK="$(mktemp -d "${TMPDIR:-/tmp}/bearing-realtime.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT

load_before="$(cut -d' ' -f1-3 /proc/loadavg)"

# solver.method codes: rk4 = 1, dopri5 = 2.
method_code() { if [ "$1" = rk4 ]; then echo 1; else echo 2; fi; }

# The command line of one run (method, extension, stop time), quoted for bash -c.
cmd_run_fmu() {
    printf '%q run-fmu %q --set defect.kind=outer --set defect.width=2e-3 --set defect.angle=0 --set solver.method=%s --set solver.step=6e-6 --stop-time %s --output-interval 1e-4 --out %q' \
        "$BEARING" "$FMU" "$1" "$3" "$WORK/rust_$1_$3.$2"
}
FMPY_SNIPPET='import sys, fmpy, fmpy.util
r = fmpy.simulate_fmu(sys.argv[1], fmi_type="CoSimulation", stop_time=float(sys.argv[2]), output_interval=1e-4,
                      start_values={"defect.kind": 2, "defect.width": 2e-3, "defect.angle": 0.0,
                                    "solver.method": int(sys.argv[4]), "solver.step": 6e-6})
fmpy.util.write_csv(sys.argv[3], r)'
cmd_fmpy() {
    printf '%q -c %q %q %s %q %s' "$BENCH_VENV/bin/python" "$FMPY_SNIPPET" "$FMU" "$2" "$WORK/fmpy_$1_$2.csv" "$(method_code "$1")"
}

# "<wall s> <max RSS KB>" of one run: wall from date's nanoseconds, RSS from /usr/bin/time.
one_run() {
    local cmd="$1" t0 t1 rss=0
    t0="$(date +%s%N)"
    if [ -x /usr/bin/time ]; then
        /usr/bin/time -f '%M' -o "$WORK/rss" bash -c "exec $cmd" >/dev/null 2>"$WORK/stderr" ||
            { cat "$WORK/stderr" >&2; return 1; }
        rss="$(tail -n 1 "$WORK/rss")"
    else
        bash -c "exec $cmd" >/dev/null 2>"$WORK/stderr" || { cat "$WORK/stderr" >&2; return 1; }
    fi
    t1="$(date +%s%N)"
    awk -v a="$t0" -v b="$t1" -v r="$rss" 'BEGIN { printf "%.4f %d\n", (b - a) / 1e9, r }'
}

# "<median> <min> <max> <max RSS KB>" of RUNS timed runs after one warm-up run.
measure() {
    local cmd="$1" tag="$2"
    if command -v hyperfine >/dev/null 2>&1; then
        hyperfine --warmup 1 --runs "$RUNS" --style none --export-json "$WORK/h_$tag.json" "$cmd" >&2
        python3 -c 'import json, sys
r = json.load(open(sys.argv[1]))["results"][0]
print("%.4f %.4f %.4f 0" % (r["median"], r["min"], r["max"]))' "$WORK/h_$tag.json"
        return
    fi
    one_run "$cmd" >/dev/null
    local i
    for i in $(seq "$RUNS"); do
        one_run "$cmd"
    done | sort -n | awk '
        { w[NR] = $1; if ($2 > rss) rss = $2 }
        END {
            med = (NR % 2) ? w[(NR + 1) / 2] : (w[NR / 2] + w[NR / 2 + 1]) / 2
            printf "%.4f %.4f %.4f %d\n", med, w[1], w[NR], rss
        }'
}

rows=()
row() {
    local importer="$1" method="$2" stop="$3" file="$4" median min max rss size format
    read -r median min max rss <<<"$5"
    size="$(du -h "$file" | cut -f1)"
    format="${file##*.}"
    rows+=("$(awk -v i="$importer" -v m="$method" -v s="$stop" -v f="$format" -v sz="$size" -v med="$median" -v lo="$min" -v hi="$max" -v r="$rss" '
        BEGIN {
            rs = (r > 0) ? sprintf("%.0f MB", r / 1024) : "-"
            printf "| %s | %s | %s s | %s, %s | %.3f s | %.3f-%.3f s | %.1f | %s |", i, m, s, f, sz, med, lo, hi, s / med, rs
        }')")
}

timer="date + /usr/bin/time"
command -v hyperfine >/dev/null 2>&1 && timer="hyperfine $(hyperfine --version | cut -d' ' -f2)"
for method in rk4 dopri5; do
    for ext in csv parquet; do
        for stop in $STOP_TIMES; do
            echo "timing bearing run-fmu, $method, $ext, $stop s simulated ($RUNS runs) ..." >&2
            # An assignment, so that a failed run stops the script (set -e) instead of an empty row.
            result="$(measure "$(cmd_run_fmu "$method" "$ext" "$stop")" "rust_${method}_${ext}_$stop")"
            row "Rust importer (\`bearing run-fmu\`)" "$method" "$stop" "$WORK/rust_${method}_$stop.$ext" "$result"
        done
    done
done
[ -n "$FMPY_STOP_TIMES" ] && fmpy_version="$("$BENCH_VENV/bin/python" -c 'import fmpy; print(fmpy.__version__)')"
for method in rk4 dopri5; do
    for stop in $FMPY_STOP_TIMES; do
        echo "timing fmpy.simulate_fmu + write_csv, $method, $stop s simulated ($RUNS runs) ..." >&2
        result="$(measure "$(cmd_fmpy "$method" "$stop")" "fmpy_${method}_$stop")"
        row "fmpy $fmpy_version (\`simulate_fmu\` + \`write_csv\`)" "$method" "$stop" "$WORK/fmpy_${method}_$stop.csv" "$result"
    done
done

echo "Whole process, the packaged FMU on the paper's large outer defect (defect.kind = outer, width 2 mm at 0 degrees),"
echo "every output every 1e-4 s; rk4 at 6 us or dopri5 at its default tolerance; $RUNS runs each after one warm-up run (timer: $timer)."
echo
echo "| importer | solver | simulated | file | wall median | wall min-max | real-time factor | max RSS |"
echo "|---|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
echo
echo "Commands (FILE a temporary file; M = 1 for rk4, 2 for dopri5):"
echo
echo '```'
for stop in $STOP_TIMES; do
    echo "bearing run-fmu $(basename "$FMU") --set defect.kind=outer --set defect.width=2e-3 --set defect.angle=0 --set solver.method=M --set solver.step=6e-6 --stop-time $stop --output-interval 1e-4 --out FILE.csv|FILE.parquet"
done
for stop in $FMPY_STOP_TIMES; do
    echo "python -c '<snippet>' $(basename "$FMU") $stop FILE.csv M   # snippet:"
    sed 's/^/    /' <<<"$FMPY_SNIPPET"
done
echo '```'
echo
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1); $(date -u '+%Y-%m-%d %H:%M UTC');" \
    "load average $load_before before, $(cut -d' ' -f1 /proc/loadavg) after (1 min); binary $BEARING, FMU $FMU."
