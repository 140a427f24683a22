"""The native CLI and the FMU under fmpy are the same model: same communication points, same
numbers.

Comparison: for every output column, |a - b| <= 1e-12 * max(|a|, |b|, 1e-3 * scale), where scale
is the column's largest magnitude over both runs. Both paths run the same Rust code with the same
step sizes, so they are expected to agree to the last bits; 1e-12 relative leaves room only for
round-off in how a step size is formed, nothing physical. The floor 1e-3*scale (i.e. an absolute
tolerance of 1e-15 of the column's own range) exists only for samples near a zero crossing of an
oscillating output (housing.ax, bearing.Fy, ...), where a relative test on a value of 1e-20 would
demand more than the column's round-off can give. A column that is identically zero must match
exactly; Integer and Boolean outputs (n_loaded, defect.engaged) must match exactly too (their
values are small integers, below any non-zero tolerance). The time column must be identical: both
form t_n = t0 + n*dt.

The step sizes matter as much as the points: fmpy calls fmi2DoStep(t_n, t_{n+1} - t_n), and
t_{n+1} - t_n differs from dt in the last bits (0.0009999999999999992 for n = 9, dt = 1e-3), so
t_n + h differs from t_n + dt. A native run that integrates from t_n to t_n + dt parts from the
FMU at the 1e-18 s level at the first such step, and the contact dynamics amplify that to ~1e-12
over a second: the native stepping must form h the way the host does.
"""

from __future__ import annotations

import numpy as np

import fmu_helpers as H

RTOL = 1e-12
FLOOR = 1e-3


def test_cli_header_is_time_and_outputs_in_model_description_order(outer_cli, model_description):
    header, _ = outer_cli
    assert header == ["time"] + H.output_names(model_description)


def test_native_cli_matches_fmpy(outer_cli, outer_fmpy, model_description):
    header, cli = outer_cli
    fm = outer_fmpy
    assert set(fm) == set(header)
    n = round(H.OUTER_STOP / H.OUTER_DT) + 1
    assert cli["time"].size == fm["time"].size == n
    np.testing.assert_array_equal(cli["time"], fm["time"])

    discrete = {
        v.name for v in model_description.modelVariables if v.type in ("Integer", "Enumeration", "Boolean")
    }
    bad = []
    identical = 0
    total = 0
    for name in header[1:]:
        a, b = cli[name], fm[name]
        assert np.all(np.isfinite(a)) and np.all(np.isfinite(b)), name
        total += a.size
        identical += int(np.sum(a == b))
        if name in discrete:
            ok = a == b
        else:
            scale = max(np.max(np.abs(a)), np.max(np.abs(b)))
            bound = RTOL * np.maximum(np.maximum(np.abs(a), np.abs(b)), FLOOR * scale)
            ok = np.abs(a - b) <= bound
        if not np.all(ok):
            i = int(np.flatnonzero(~ok)[0])
            bad.append(
                f"{name}: {int(np.sum(~ok))} samples differ, first at t={fm['time'][i]}: "
                f"cli {a[i]!r} fmpy {b[i]!r}"
            )
    print(f"{identical} of {total} output values bit-identical")
    if bad:
        differs = np.zeros(cli["time"].size, dtype=bool)
        for name in header[1:]:
            differs |= cli[name] != fm[name]
        i = int(np.flatnonzero(differs)[0])
        bad.append(f"(the first output row that is not bit-identical is t = {fm['time'][i]!r})")
    assert not bad, "\n".join(bad)
    # the run is not trivial: the defect makes the housing ring
    assert np.ptp(fm["housing.ax"]) > 1.0
