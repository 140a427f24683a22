"""Child process of test_fmu_state: restore a serialized FMU state in a fresh process and
instance, continue the run, save the outputs.

usage: state_child.py FMU STATE_FILE OUT.npy
Writes an array whose row 0 holds the outputs right after the restore (t = 0.1 s) and rows 1..
the outputs at t_{N0+1} .. t_{N1}.
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import fmu_helpers as H  # noqa: E402


def main(fmu_path, state_file, out_file):
    blob = Path(state_file).read_bytes()
    s = H.Slave(fmu_path, instance_name="restored")
    try:
        state = s.fmu.deSerializeFMUstate(blob)
        s.fmu.setFMUstate(state)
        s.fmu.freeFMUstate(state)
        first = s.read_outputs()
        rows = s.run(H.STATE_N_SNAPSHOT, H.STATE_N_END, H.STATE_H, inputs=H.state_inputs)
    finally:
        s.free()
    np.save(out_file, np.vstack([first, rows]))


if __name__ == "__main__":
    main(*sys.argv[1:4])
