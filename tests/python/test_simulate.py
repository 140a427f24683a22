"""fmpy.simulate_fmu runs the DefaultExperiment."""

from __future__ import annotations

import numpy as np
from fmpy import simulate_fmu

import fmu_helpers as H

BPFO_1500 = 89.79  # Hz, physics.md, 6206 at 25 Hz shaft rate
BPFI_1500 = 135.21


def _fmpy_default_interval(md):
    """The output interval fmpy's simulate_fmu picks for a CS FMU without fixedInternalStepSize:
    DefaultExperiment.stepSize, doubled while the run would have more than 1000 steps."""
    de = md.defaultExperiment
    interval = float(de.stepSize)
    while (float(de.stopTime) - float(de.startTime)) / interval > 1000:
        interval *= 2
    return interval


def _check_default_run(md, cols, interval):
    de = md.defaultExperiment
    n = round((float(de.stopTime) - float(de.startTime)) / interval)
    t = cols["time"]
    assert t.size == n + 1
    np.testing.assert_array_equal(t, float(de.startTime) + np.arange(n + 1) * interval)
    assert set(cols) == {"time", *H.output_names(md)}
    for name, col in cols.items():
        assert np.all(np.isfinite(col)), f"{name} has non-finite values"
    assert np.all(np.abs(cols["freq.BPFO"] - BPFO_1500) <= 0.01)
    assert np.all(np.abs(cols["freq.BPFI"] - BPFI_1500) <= 0.01)
    # the zero initial state falls under the 1000 N load: the shaft moves along +X
    assert cols["shaft.x"][0] == 0.0
    assert cols["shaft.x"][-1] > 1e-6
    assert np.all(cols["bearing.n_loaded"][-10:] >= 1)


def test_default_experiment_with_fmpy_defaults(fmu_path, model_description):
    """No arguments at all: what `fmpy simulate X.fmu` does (stop 0.36 s, interval 4e-4 s)."""
    interval = _fmpy_default_interval(model_description)
    assert interval == 4e-4
    result = simulate_fmu(str(fmu_path))
    _check_default_run(model_description, H.result_to_columns(result), interval)


def test_default_experiment_at_its_step_size(fmu_path, model_description):
    """The DefaultExperiment's own step, 1e-4 s: 3601 rows from 0 to 0.36 s."""
    result = simulate_fmu(str(fmu_path), output_interval=1e-4)
    cols = H.result_to_columns(result)
    assert cols["time"].size == 3601
    _check_default_run(model_description, cols, 1e-4)
