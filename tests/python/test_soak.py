"""Soak: 2,000 `fmpy.simulate_fmu` calls in one Python process, as a batch of short runs does it.

Each call loads the FMU's library, instantiates, initializes, steps 5 ms at a 0.1 ms interval
(50 communication steps), terminates, frees the instance and unloads the library (fmpy unloads
at freeInstance; the library is linked with -z nodelete, so its code stays mapped). The runs
cycle through four scenarios (baseline, outer and inner 2 mm defects at two clearances, a
changed load). Asserted:
- every run succeeds and returns 51 rows of finite outputs;
- every repetition of a scenario is bit-identical to its first run (nothing carries over from
  one load/instantiate/free cycle to the next);
- the resident set size (VmRSS of /proc/self/status, after gc) grows by less than
  RSS_BOUND_MIB from the end of the warm-up (the first 200 runs) to the end.

Measured (fmpy 0.3.32, 2 shared cores): 2,000 runs in about 11 s; VmRSS grew by 0.43 MiB
(38,040 -> 38,484 KiB) over the 1,800 runs after the warm-up in a plain script and by 0.73 MiB
(55,908 -> 56,656 KiB) under pytest: Python's own allocator noise, flat after the first ~500
runs. The bound of 4 MiB is 5 times the larger figure and catches any leak of more than about
2.3 KiB per run (e.g. an unfreed instance, about 1 KiB, plus its logger and simulator).
BEARING_SOAK_RUNS overrides the number of runs (the warm-up stays 200 runs, or a tenth).
"""

from __future__ import annotations

import gc
import os
import time

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu

import fmu_helpers as H

RUNS = int(os.environ.get("BEARING_SOAK_RUNS", "2000"))
WARMUP = min(200, max(1, RUNS // 10))
RSS_BOUND_MIB = 4.0

SCENARIOS = [
    {},
    {"defect.kind": H.DEFECT_OUTER, "defect.width": 2.0e-3},
    {"defect.kind": H.DEFECT_INNER, "defect.width": 2.0e-3, "bearing.Pd": 60e-6},
    {"bearing.Pd": 0.0, "shaft.F_ext_x": 2000.0},
]


def vm_rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def test_two_thousand_simulate_fmu_calls_in_one_process(fmu_path, tmp_path):
    md = read_model_description(str(fmu_path))
    unzipdir = extract(str(fmu_path), unzipdir=str(tmp_path / "fmu"))
    first: dict[int, bytes] = {}
    started = time.perf_counter()
    rss_warm = None
    for i in range(RUNS):
        k = i % len(SCENARIOS)
        result = simulate_fmu(
            unzipdir,
            model_description=md,
            validate=False,
            start_time=0.0,
            stop_time=0.005,
            output_interval=1e-4,
            start_values=dict(SCENARIOS[k]),
        )
        assert len(result) == 51, f"run {i}: {len(result)} rows"
        for name in result.dtype.names:
            col = result[name]
            if col.dtype.kind == "f":
                assert np.all(np.isfinite(col)), f"run {i} ({SCENARIOS[k]}): {name} not finite"
        raw = result.tobytes()
        if k not in first:
            first[k] = raw
        else:
            assert raw == first[k], f"run {i} differs from the first run of {SCENARIOS[k]}"
        if i == WARMUP - 1:
            gc.collect()
            rss_warm = vm_rss_kib()
    gc.collect()
    rss_end = vm_rss_kib()
    elapsed = time.perf_counter() - started
    growth_mib = (rss_end - rss_warm) / 1024.0
    print(
        f"soak: {RUNS} simulate_fmu runs in {elapsed:.1f} s; VmRSS {rss_warm} KiB after "
        f"{WARMUP} warm-up runs, {rss_end} KiB at the end: growth {growth_mib:.2f} MiB "
        f"(bound {RSS_BOUND_MIB} MiB)"
    )
    assert len(first) == len(SCENARIOS)
    assert len(set(first.values())) == len(SCENARIOS), "the scenarios gave identical runs"
    assert growth_mib < RSS_BOUND_MIB, (
        f"resident memory grew by {growth_mib:.2f} MiB over {RUNS - WARMUP} runs "
        f"(bound {RSS_BOUND_MIB} MiB): a leak of about "
        f"{(rss_end - rss_warm) * 1024 / max(1, RUNS - WARMUP):.0f} bytes per run"
    )
