"""FMU state: fmi2GetFMUstate/fmi2SetFMUstate restore a run bit for bit, and a serialized state
restores it in another process.

The run: outer defect, bearing.Pd = 30 um (non-default parameters, so a restored state must carry
them), inputs set before every doStep from a slowly rising speed and load (fmu_helpers.state_inputs)
as a master would, h = 1 ms; the state is taken at t = 0.1 s and the run continued to 0.2 s.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

import fmu_helpers as H

HERE = Path(__file__).resolve().parent
N0, N1, STEP = H.STATE_N_SNAPSHOT, H.STATE_N_END, H.STATE_H


def _start(fmu_path, name="bearing"):
    s = H.Slave(fmu_path, instance_name=name)
    s.initialize(H.STATE_START_VALUES, inputs=H.state_inputs)
    s.run(0, N0, STEP, inputs=H.state_inputs)
    return s


def test_get_set_state_continues_bit_identically(fmu_path):
    s = _start(fmu_path)
    try:
        at_snapshot = s.read_outputs()
        state = s.fmu.getFMUstate()
        first = s.run(N0, N1, STEP, inputs=H.state_inputs)
        s.fmu.setFMUstate(state)
        # the outputs are those of t = 0.1 s again, not of 0.2 s
        np.testing.assert_array_equal(s.read_outputs(), at_snapshot)
        assert not np.array_equal(first[-1], at_snapshot)
        second = s.run(N0, N1, STEP, inputs=H.state_inputs)
        s.fmu.freeFMUstate(state)
    finally:
        s.free()
    np.testing.assert_array_equal(second, first)


def test_serialized_state_continues_in_another_process(fmu_path, work_dir):
    s = _start(fmu_path)
    try:
        at_snapshot = s.read_outputs()
        state = s.fmu.getFMUstate()
        blob = s.fmu.serializeFMUstate(state)
        s.fmu.freeFMUstate(state)
        reference = s.run(N0, N1, STEP, inputs=H.state_inputs)
    finally:
        s.free()
    assert isinstance(blob, bytes) and len(blob) > 0

    state_file = work_dir / "state_t0.1.bin"
    out_file = work_dir / "state_child.npy"
    state_file.write_bytes(blob)
    proc = subprocess.run(
        [sys.executable, str(HERE / "state_child.py"), str(fmu_path), str(state_file), str(out_file)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, f"child failed:\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    child = np.load(out_file)
    assert child.shape == (N1 - N0 + 1, reference.shape[1])
    np.testing.assert_array_equal(child[0], at_snapshot)
    np.testing.assert_array_equal(child[1:], reference)


def test_truncated_or_altered_serialized_state_is_rejected(fmu_path):
    s = _start(fmu_path)
    try:
        state = s.fmu.getFMUstate()
        blob = s.fmu.serializeFMUstate(state)
        s.fmu.freeFMUstate(state)
        assert len(blob) >= 16
        middle = len(blob) // 2
        altered = blob[:middle] + bytes([blob[middle] ^ 0x01]) + blob[middle + 1 :]
        last_altered = blob[:-1] + bytes([blob[-1] ^ 0x80])
        for bad in (blob[: len(blob) // 2], blob[:-1], altered, last_altered):
            with pytest.raises(FMICallException):
                s.fmu.deSerializeFMUstate(bad)
        # the intact buffer is still accepted
        restored = s.fmu.deSerializeFMUstate(blob)
        s.fmu.freeFMUstate(restored)
    finally:
        s.free()
