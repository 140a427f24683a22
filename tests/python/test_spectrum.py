"""The outer-race defect's signature in housing.ax, as an importer records it with fmpy.

Signal processing, stated once for both tests:
- the output is sampled at the communication points, 1 kHz (output_interval 1 ms): Nyquist 500 Hz;
- a start-up transient is discarded: the run starts from the paper's zero state (the shaft falls
  onto the balls under 1000 N). The slowest decay of the linearised system is the shaft's damping,
  c_s/(2 m_s) = 131 1/s (7.6 ms), so 0.2 s is more than 25 time constants. After the speed ramp of
  the second test the same 0.2 s is discarded;
- Hann window (periodic), mean removed, 1 s or 0.8 s records: one bin is 1/T = 1 Hz or 1.25 Hz;
- band 20..500 Hz: above DC, the cage frequency (FTF <= 10 Hz) and the shaft rate at 600 rpm
  (10 Hz); below BPFO at 600 rpm (35.9 Hz); up to Nyquist.

What is analysed is the squared-envelope spectrum, i.e. the amplitude spectrum of housing.ax**2,
not the spectrum of housing.ax itself. housing.ax is the acceleration at the sampling instant (no
anti-alias filter can exist in a point-sampled output), and it is dominated by the kHz ringing of
the housing on the Hertz contacts after each defect impact (ball-housing resonance ~2 kHz and the
sharp edges of the rectangular defect profile of eq. 21). At 1 kHz those fold into 20..500 Hz:
with this model (native CLI, 1 kHz, 0.2..1 s) the largest line of the plain spectrum is an alias,
293.75 Hz for the 2 mm defect at 1500 rpm, 25 Hz for it at 600 rpm and for the 0.6 mm one at
1500 rpm; a prototype of physics.md's equations showed the same at 10 kHz (146 Hz =
112*BPFO - 10 kHz). The squared envelope is the standard bearing-diagnostic statistic (Randall
& Antoni, MSSP 25, 2011): it follows the energy of the impact train, which repeats exactly at BPFO, and its
largest line is at BPFO (at 1, 2, 5 and 10 kHz in the prototype; for both widths here), the
2nd harmonic next (2 mm: 76 % of it at 1500 rpm, 86 % at 600 rpm). The plain spectrum's top lines
are printed for the record.
"""

from __future__ import annotations

import numpy as np
from fmpy import simulate_fmu

import fmu_helpers as H

F_LO, F_HI = 20.0, 500.0
T_TRANSIENT = 0.2


def test_outer_defect_envelope_spectrum_peaks_at_bpfo(outer_fmpy):
    t = outer_fmpy["time"]
    ax = outer_fmpy["housing.ax"]
    assert t.size == round(H.OUTER_STOP / 1e-3) + 1
    assert np.all(np.isfinite(ax))
    bpfo = outer_fmpy["freq.BPFO"]
    assert np.all(np.abs(bpfo - 89.79) <= 0.01)

    # samples 0.2 <= t < 1.0: 800 samples, one bin = 1.25 Hz
    f_plain, df, f, a = H.spectrum_peak(t, ax, T_TRANSIENT, H.OUTER_STOP, F_LO, F_HI)
    print("plain spectrum of housing.ax, top lines (Hz, m/s2):", H.top_lines(f, a, F_LO, F_HI))

    f_peak, df, f, a = H.spectrum_peak(t, ax**2, T_TRANSIENT, H.OUTER_STOP, F_LO, F_HI)
    print("squared-envelope spectrum, top lines (Hz, m2/s4):", H.top_lines(f, a, F_LO, F_HI))
    assert abs(df - 1.25) < 1e-9
    assert abs(f_peak - bpfo[-1]) <= df, (
        f"squared-envelope peak at {f_peak} Hz, BPFO {bpfo[-1]} Hz, bin {df} Hz"
    )


# Speed profile: hold 600 rpm, ramp, hold 1500 rpm.
RAMP = [(0.0, 600.0), (1.2, 600.0), (1.6, 1500.0), (2.8, 1500.0)]
RAMP_DT = 1e-3
SEG_600 = (0.2, 1.2)  # after the start-up transient, up to the ramp
SEG_1500 = (1.8, 2.8)  # 0.2 s after the ramp, to the end


def test_speed_ramp_from_fmpy_input(fmu_path, model_description):
    md = model_description
    signals = np.array(
        [(t, rpm * H.RPM) for t, rpm in RAMP], dtype=[("time", np.float64), ("shaft.speed", np.float64)]
    )
    stop = RAMP[-1][0]
    result = simulate_fmu(
        str(fmu_path),
        start_time=0.0,
        stop_time=stop,
        output_interval=RAMP_DT,
        start_values=dict(H.OUTER_DEFECT),
        input=signals,
        output=H.output_names(md) + ["shaft.speed"],
    )
    cols = H.result_to_columns(result)
    t = cols["time"]
    n = round(stop / RAMP_DT)
    assert t.size == n + 1
    for name, col in cols.items():
        assert np.all(np.isfinite(col)), name

    # The FMU holds each input over the step fmpy set it for: fmpy sets the input interpolated at
    # t_k before doStep(t_k, h) and samples at t_{k+1}, so the reported speed at t_{k+1} is the
    # table's value at t_k (at t_0: its value at t_0).
    speed = cols["shaft.speed"]
    t_set = np.concatenate([[0.0], t[:-1]])
    expected_speed = np.interp(t_set, signals["time"], signals["shaft.speed"])
    np.testing.assert_allclose(speed, expected_speed, rtol=1e-12, atol=0.0)

    # freq.BPFO follows the speed exactly: Nb/2 (1 - D/d_m) w/(2 pi), at every point
    np.testing.assert_allclose(cols["freq.BPFO"], H.bpfo_factor(md) * speed, rtol=1e-12, atol=0.0)
    hold_600 = t <= 1.2
    hold_1500 = t > 1.6 + 0.5 * RAMP_DT
    assert np.all(np.abs(cols["freq.BPFO"][hold_600] - 35.92) <= 0.01)
    assert np.all(np.abs(cols["freq.BPFO"][hold_1500] - 89.79) <= 0.01)

    ax2 = cols["housing.ax"] ** 2
    for (t0, t1), rpm in ((SEG_600, 600.0), (SEG_1500, 1500.0)):
        bpfo = H.bpfo_factor(md) * rpm * H.RPM
        f_peak, df, f, a = H.spectrum_peak(t, ax2, t0, t1, F_LO, F_HI)
        print(f"{rpm:.0f} rpm [{t0}, {t1}) s: BPFO {bpfo:.3f} Hz, squared-envelope top lines:",
              H.top_lines(f, a, F_LO, F_HI))
        assert abs(df - 1.0 / (t1 - t0)) < 1e-9
        assert abs(f_peak - bpfo) <= df, (
            f"{rpm} rpm: squared-envelope peak at {f_peak} Hz, BPFO {bpfo} Hz, bin {df} Hz"
        )
