"""fmi2Reset returns the instance to its start values; a second run after it is identical to the
first (which ran on a freshly instantiated FMU)."""

from __future__ import annotations

import numpy as np

import fmu_helpers as H

H_STEP = 1e-3
N_STEPS = 300


def _run(slave):
    slave.initialize(H.STATE_START_VALUES, inputs=H.state_inputs)
    first = slave.read_outputs()
    rows = slave.run(0, N_STEPS, H_STEP, inputs=H.state_inputs)
    return np.vstack([first, rows])


def _declared_starts(md):
    """Every parameter and input with a start value, as name -> number."""
    return {
        v.name: H.start_value(md, v.name)
        for v in md.modelVariables
        if v.causality in ("parameter", "input") and v.start is not None
    }


def test_reset_then_identical_second_run(fmu_path):
    s = H.Slave(fmu_path)
    try:
        run1 = _run(s)
        s.fmu.terminate()
        s.fmu.reset()

        # Every parameter and input is back at its declared start value (read in initialization
        # mode, where fmi2GetReal is allowed), although run 1 changed defect.*, bearing.Pd and
        # the inputs.
        starts = _declared_starts(s.md)
        assert {"defect.kind", "defect.width", "bearing.Pd", "shaft.speed"} <= set(starts)
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        after_reset = {name: s.get(name) for name in starts}
        wrong = {n: (after_reset[n], starts[n]) for n in starts if after_reset[n] != starts[n]}
        assert not wrong, f"after fmi2Reset (got, declared start): {wrong}"
        s.fmu.reset()

        run2 = _run(s)
        s.fmu.terminate()
    finally:
        s.free()

    assert run1.shape == (N_STEPS + 1, len(s.outputs))
    assert np.all(np.isfinite(run1))
    # the run is not trivial: outputs change over it
    assert not np.array_equal(run1[1], run1[-1])
    np.testing.assert_array_equal(run2, run1)
