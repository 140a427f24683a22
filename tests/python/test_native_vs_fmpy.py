"""The native CLI and the FMU under fmpy are the same model: same communication points, same
numbers. Likewise the project's Rust importer (`bearing run-fmu`) and fmpy on the same FMU.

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
over a second: the native stepping (and the Rust importer) must form h the way fmpy does.
"""

from __future__ import annotations

import numpy as np

from fmpy import simulate_fmu

import fmu_helpers as H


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
    problems, identical, total = H.compare_runs(
        header, cli, fm, H.discrete_names(model_description), "cli", "fmpy"
    )
    print(f"{identical} of {total} output values bit-identical")
    assert not problems, "\n".join(problems)
    # the run is not trivial: the defect makes the housing ring
    assert np.ptp(fm["housing.ax"]) > 1.0


def test_rust_importer_matches_fmpy(bearing_cli, fmu_path, work_dir, model_description):
    """The project's own importer (`bearing run-fmu`, what `bearing fmu` and scripts/main.sh use)
    and fmpy drive the same FMU through its DefaultExperiment at the experiment's step size: the
    same numbers, by the same comparison."""
    md = model_description
    de = md.defaultExperiment
    t0, t1, dt = float(de.startTime), float(de.stopTime), float(de.stepSize)
    header, rust = H.run_cli(
        bearing_cli, work_dir / "run_fmu_default.csv", stop_time=t1, output_interval=dt,
        start_time=t0, command=("run-fmu", fmu_path),
    )
    assert header == ["time"] + H.output_names(md)
    fm = H.result_to_columns(
        simulate_fmu(str(fmu_path), start_time=t0, stop_time=t1, output_interval=dt)
    )
    n = round((t1 - t0) / dt)
    assert rust["time"].size == fm["time"].size == n + 1
    # t_n = t0 + n*dt for every n < N. The last point: fmpy steps to t0 + N*dt
    # (0.36000000000000004 here, which it takes as equal to the stop time), the Rust importer
    # shortens the last step to end exactly at the stop time; both are that point, one ulp apart.
    np.testing.assert_array_equal(rust["time"][:-1], fm["time"][:-1])
    assert fm["time"][-1] == t0 + n * dt
    assert rust["time"][-1] in (t1, t0 + n * dt)
    assert abs(rust["time"][-1] - fm["time"][-1]) <= 2 * np.spacing(t1)
    problems, identical, total = H.compare_runs(header, rust, fm, H.discrete_names(md), "rust", "fmpy")
    print(f"{identical} of {total} output values bit-identical")
    assert not problems, "\n".join(problems)
