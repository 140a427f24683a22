"""Helpers shared by the FMU-level tests (and by the child process of the state test).

Everything here addresses variables by name, never by value reference: the value references come
from the FMU's own modelDescription.xml as fmpy reads it.
"""

from __future__ import annotations

import csv
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

MODEL_IDENTIFIER = "DeepGrooveBallBearing"

# DefectKind enumeration items (fmi.md): 1 none, 2 outer, 3 inner.
DEFECT_NONE, DEFECT_OUTER, DEFECT_INNER = 1, 2, 3

RPM = math.pi / 30.0  # rad/s per rpm

# The paper's large defect. Both widths of the paper give an outer-race impulse train at BPFO; the
# 2 mm one (the ball loses contact inside the zone) gives the clearer squared-envelope line: its
# 2nd harmonic is 76 % of the BPFO line at 1500 rpm and 86 % at 600 rpm (native CLI, 1 kHz),
# where the 0.6 mm defect gives 84 % at 1500 rpm and ~96 % at 600 rpm (prototype).
OUTER_DEFECT = {"defect.kind": DEFECT_OUTER, "defect.width": 2.0e-3, "defect.angle": 0.0}

# The outer-defect run shared by the spectrum and the native-vs-fmpy tests: 1 s at a 1 ms output
# interval (samples at 1 kHz).
OUTER_STOP = 1.0
OUTER_DT = 1e-3


def output_names(md) -> list[str]:
    """Every output variable's name, in modelDescription order."""
    return [v.name for v in md.modelVariables if v.causality == "output"]


def variable(md, name):
    for v in md.modelVariables:
        if v.name == name:
            return v
    raise KeyError(f"no variable {name!r} in the FMU's modelDescription.xml")


def start_value(md, name) -> float:
    """The declared start value of a variable as a number (Booleans as 0/1)."""
    v = variable(md, name)
    if v.start is None:
        raise ValueError(f"{name} has no start value")
    s = str(v.start).strip()
    if v.type == "Boolean":
        return 1.0 if s in ("true", "1") else 0.0
    return float(s)


def bpfo_factor(md) -> float:
    """BPFO per unit shaft speed (Hz per rad/s): Nb/2 (1 - D/d_m) / (2 pi), from the declared
    defaults (contact angle 0, physics.md)."""
    nb = start_value(md, "bearing.Nb")
    d = start_value(md, "bearing.D")
    dm = start_value(md, "bearing.d_m")
    return nb / 2.0 * (1.0 - d / dm) / (2.0 * math.pi)


def result_to_columns(result) -> dict[str, np.ndarray]:
    """fmpy's structured result as name -> float64 column (Integers and Booleans are exact)."""
    return {name: np.asarray(result[name], dtype=np.float64) for name in result.dtype.names}


# --------------------------------------------------------------------------------------------
# spectra


def hann_amplitude_spectrum(t, x, t_from, t_to):
    """One-sided amplitude spectrum of x over samples t_from <= t < t_to, mean removed, periodic
    Hann window, scaled so that a sine of amplitude A on a bin reads A.

    Returns (f, A, df)."""
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    dt = float(np.median(np.diff(t)))
    sel = (t >= t_from - 1e-6 * dt) & (t < t_to - 1e-6 * dt)
    ts, xs = t[sel], x[sel]
    n = xs.size
    if n < 16:
        raise ValueError(f"only {n} samples in [{t_from}, {t_to})")
    steps = np.diff(ts)
    if not np.allclose(steps, dt, rtol=1e-9, atol=0.0):
        raise ValueError("samples are not equidistant")
    w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)
    spec = 2.0 * np.abs(np.fft.rfft((xs - xs.mean()) * w)) / w.sum()
    f = np.fft.rfftfreq(n, dt)
    return f, spec, 1.0 / (n * dt)


def spectrum_peak(t, x, t_from, t_to, f_lo, f_hi):
    """(frequency of the largest amplitude in f_lo <= f <= f_hi, bin width, f, A)."""
    f, a, df = hann_amplitude_spectrum(t, x, t_from, t_to)
    band = (f >= f_lo) & (f <= f_hi)
    if not band.any():
        raise ValueError("empty band")
    i = np.flatnonzero(band)[np.argmax(a[band])]
    return float(f[i]), df, f, a


def top_lines(f, a, f_lo, f_hi, k=5):
    band = np.flatnonzero((f >= f_lo) & (f <= f_hi))
    order = band[np.argsort(a[band])[::-1][:k]]
    return [(round(float(f[i]), 3), float(a[i])) for i in order]


# --------------------------------------------------------------------------------------------
# comparing two runs column by column (the tolerance is explained in test_native_vs_fmpy.py)

RTOL = 1e-12
FLOOR = 1e-3


def compare_runs(header, ref, other, discrete, ref_label, other_label):
    """Compare every column of `header` (after time) of two runs; returns (problems, n identical,
    n values). Real columns: |a - b| <= RTOL * max(|a|, |b|, FLOOR * scale); discrete: a == b."""
    problems = []
    identical = 0
    total = 0
    for name in header[1:]:
        a, b = ref[name], other[name]
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            problems.append(f"{name}: non-finite values")
            continue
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
            problems.append(
                f"{name}: {int(np.sum(~ok))} samples differ, first at t={ref['time'][i]!r}: "
                f"{ref_label} {a[i]!r} {other_label} {b[i]!r}"
            )
    if problems:
        differs = np.zeros(ref["time"].size, dtype=bool)
        for name in header[1:]:
            differs |= ref[name] != other[name]
        if differs.any():
            i = int(np.flatnonzero(differs)[0])
            problems.append(f"(the first row that is not bit-identical is t = {ref['time'][i]!r})")
    return problems, identical, total


def discrete_names(md) -> set[str]:
    return {v.name for v in md.modelVariables if v.type in ("Integer", "Enumeration", "Boolean")}


# --------------------------------------------------------------------------------------------
# the native CLI


def run_cli(cli: Path, out_csv: Path, stop_time, output_interval, start_time=None, sets=None,
            command=("simulate",)):
    """Run `bearing simulate` (or another subcommand with the same options, e.g. `run-fmu FMU`)
    and return its CSV as (header, name -> column)."""
    cmd = [str(cli), *map(str, command)]
    for name, value in (sets or {}).items():
        cmd += ["--set", f"{name}={value!r}" if isinstance(value, float) else f"{name}={value}"]
    if start_time is not None:
        cmd += ["--start-time", repr(float(start_time))]
    cmd += [
        "--stop-time",
        repr(float(stop_time)),
        "--output-interval",
        repr(float(output_interval)),
        "--out",
        str(out_csv),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise AssertionError(
            f"{' '.join(cmd)} exited {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
        )
    return read_csv(out_csv)


def _csv_number(s: str) -> float:
    s = s.strip()
    low = s.lower()
    if low == "true":
        return 1.0
    if low == "false":
        return 0.0
    return float(s)  # Rust's shortest round-trip format parses to the same double


def read_csv(path: Path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise AssertionError(f"{path} is empty")
    header = [h.strip() for h in rows[0]]
    body = [r for r in rows[1:] if r]
    for i, r in enumerate(body):
        if len(r) != len(header):
            raise AssertionError(f"{path}: row {i + 1} has {len(r)} fields, header has {len(header)}")
    data = np.array([[_csv_number(v) for v in r] for r in body], dtype=np.float64).reshape(
        len(body), len(header)
    )
    return header, {name: data[:, j] for j, name in enumerate(header)}


# --------------------------------------------------------------------------------------------
# driving the FMU directly through fmpy's FMU2Slave


class Slave:
    """One instance of the FMU, driven call by call through fmpy.fmi2.FMU2Slave.

    Communication points are t_n = t0 + n*h (the formula of fmpy's simulate_fmu and of the native
    CLI); before each doStep the inputs given by `inputs(t_n)` are set, as a master does."""

    def __init__(self, fmu_path, instance_name="bearing"):
        self.md = read_model_description(str(fmu_path))
        self.unzipdir = extract(str(fmu_path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.fmu.instantiate()
        self.outputs = output_names(self.md)
        self._groups = {}
        for i, name in enumerate(self.outputs):
            v = self.vars[name]
            kind = "Integer" if v.type == "Enumeration" else v.type
            self._groups.setdefault(kind, ([], []))
            self._groups[kind][0].append(i)
            self._groups[kind][1].append(v.valueReference)

    # values -----------------------------------------------------------------------------------
    def set(self, values: dict):
        for name, value in values.items():
            v = self.vars[name]
            vr = [v.valueReference]
            if v.type == "Real":
                self.fmu.setReal(vr, [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                self.fmu.setInteger(vr, [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            else:
                raise TypeError(f"{name}: unsupported type {v.type}")

    def get(self, name) -> float:
        v = self.vars[name]
        vr = [v.valueReference]
        if v.type == "Real":
            return float(self.fmu.getReal(vr)[0])
        if v.type in ("Integer", "Enumeration"):
            return float(self.fmu.getInteger(vr)[0])
        if v.type == "Boolean":
            return 1.0 if self.fmu.getBoolean(vr)[0] else 0.0
        raise TypeError(f"{name}: unsupported type {v.type}")

    def read_outputs(self) -> np.ndarray:
        row = np.empty(len(self.outputs), dtype=np.float64)
        for kind, (idx, vrs) in self._groups.items():
            if kind == "Real":
                vals = self.fmu.getReal(vrs)
            elif kind == "Integer":
                vals = self.fmu.getInteger(vrs)
            elif kind == "Boolean":
                vals = [1.0 if b else 0.0 for b in self.fmu.getBoolean(vrs)]
            else:
                raise TypeError(kind)
            row[idx] = vals
        return row

    # life cycle ---------------------------------------------------------------------------------
    def initialize(self, start_values=None, t0=0.0, stop_time=None, inputs=None):
        """setupExperiment, start values, enter/exit initialization mode (inputs(t0) set inside)."""
        self.fmu.setupExperiment(startTime=t0, stopTime=stop_time)
        self.set(start_values or {})
        self.fmu.enterInitializationMode()
        if inputs is not None:
            self.set(inputs(t0))
        self.fmu.exitInitializationMode()

    def run(self, n_from, n_to, h, t0=0.0, inputs=None) -> np.ndarray:
        """Step from t_{n_from} to t_{n_to}; rows = outputs at t_{n_from+1} .. t_{n_to}."""
        rows = np.empty((n_to - n_from, len(self.outputs)), dtype=np.float64)
        for j, n in enumerate(range(n_from, n_to)):
            t = t0 + n * h
            t_next = t0 + (n + 1) * h
            if inputs is not None:
                self.set(inputs(t))
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
            rows[j] = self.read_outputs()
        return rows

    def free(self):
        try:
            self.fmu.freeInstance()  # also unloads the library
        finally:
            shutil.rmtree(self.unzipdir, ignore_errors=True)


# The run used by the FMU-state tests: outer defect, a slowly rising speed set at every
# communication point, h = 1 ms, state taken at t = 0.1 s, continued to 0.2 s.
STATE_H = 1e-3
STATE_N_SNAPSHOT = 100
STATE_N_END = 200
STATE_START_VALUES = dict(OUTER_DEFECT, **{"bearing.Pd": 30e-6})


def state_inputs(t):
    return {"shaft.speed": 1500.0 * RPM * (1.0 + 0.2 * t), "shaft.F_ext_x": 1000.0 + 500.0 * t}


# --------------------------------------------------------------------------------------------
# co-simulation hosts (test_libcosim.py, test_fmu_container.py)

# BodyCoupling codes of coupling.shaft and coupling.housing (fmi.md): 1 integrated, 2 prescribed.
COUPLING_INTEGRATED, COUPLING_PRESCRIBED = 1, 2
# solver.method codes.
SOLVER_RK4, SOLVER_DOPRI5 = 1, 2

# The run both hosts make: 0.5 s at a 1e-4 s communication step, 5000 steps.
HOST_STOP = 0.5
HOST_DT = 1e-4
HOST_N_STEPS = 5000
# Start-up transient discarded before the spectrum: the housing starts at rest at zero and is
# pushed onto the balls by the load. Its slowest decay is the pedestal's, c_h / (2 m_h) =
# 1105 1/s (0.9 ms) with the defaults, so 0.1 s is more than 100 time constants. What is left,
# 0.1 <= t < 0.5, is 4000 samples: one bin is 2.5 Hz.
HOST_T_TRANSIENT = 0.1
# Radial load on the housing, N (see host_scenario).
HOST_HOUSING_LOAD_X = -1000.0


def host_scenario(defect_kind: int) -> dict:
    """Start values of the host runs: a rotor model owns the shaft, a loader pushes the housing.

    coupling.shaft = prescribed with the shaft held on the bearing axis at rest (shaft.x_in,
    y_in, vx_in, vy_in = 0), as a stiff rotor in its own support bearings holds it; the radial load
    is put on the housing, -1000 N along X, as the loader of a bearing test rig puts it on the
    housing of the test bearing. Relative to its outer race the shaft then sits towards +X, so
    the load zone is centred on +X where defect.angle = 0 puts the outer-race defect: the paper's
    0-degree case with its 1000 N (the pedestal spring takes part of it: the housing moves by the
    clearance plus the contact deflection). A static shaft offset (shaft.x_in = 20 um) would load
    the bearing only through the pedestal stiffness, k_h (x_in - clearance - deflection), about
    150 N here with 2-3 balls loaded: a load that follows from the support, not one that is set.
    The integrated-shaft default shaft.F_ext_x = 1000 N is not used in this mode."""
    return {
        "defect.kind": defect_kind,
        "defect.width": 2.0e-3,
        "defect.angle": 0.0,
        "coupling.shaft": COUPLING_PRESCRIBED,
        "shaft.x_in": 0.0,
        "shaft.y_in": 0.0,
        "shaft.vx_in": 0.0,
        "shaft.vy_in": 0.0,
        "housing.F_ext_x": HOST_HOUSING_LOAD_X,
    }


def acceleration_spectrum_from_velocity(t, v, t_from, t_to):
    """Amplitude spectrum of the acceleration formed from the velocity, 2 pi f |V(f)| (Hann,
    amplitude-correct, hann_amplitude_spectrum). The point-sampled acceleration output aliases:
    the ball load jumps at the defect edges, so its spectrum falls only as 1/f and folds back
    below Nyquist; the velocity is continuous and its spectrum falls as 1/f^2.

    Returns (f, A, df)."""
    f, v_amp, df = hann_amplitude_spectrum(t, v, t_from, t_to)
    return f, 2.0 * np.pi * f * v_amp, df


def acceleration_line_from_velocity(t, v, f, t_from):
    """Amplitude of the acceleration at exactly the frequency f, 2 pi f |V(f)|, from the velocity
    samples v at times t >= t_from: a Hann-windowed DTFT of v (mean removed) evaluated at f
    itself, not at the nearest FFT bin, scaled so that a sine of amplitude A reads A
    (2 |sum w v exp(-2 pi i f t)| / sum w).

    The samples are taken as equidistant (the window runs over the sample index). Two runs
    compared with this must be given the same time points: the samples, not only the signal, set the value (in the outer-defect run the
    BPFO line from 1e-3 s samples is over 10 % above the one from 1e-5 s samples of the same run,
    through aliasing).
    Uses the velocity for the reason given in acceleration_spectrum_from_velocity."""
    t = np.asarray(t, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    keep = t >= t_from - 1e-9 * (t[-1] - t[0])
    ts, vs = t[keep], v[keep] - v[keep].mean()
    if ts.size < 16:
        raise ValueError(f"only {ts.size} samples at t >= {t_from}")
    w = np.hanning(ts.size)
    z = np.sum(w * vs * np.exp(-2j * np.pi * f * ts))
    return float(2.0 * np.pi * f * 2.0 * abs(z) / w.sum())


def harmonic_line(f, a, df, f0, k):
    """The spectrum around the k-th harmonic of f0, within the band (k - 1/2) f0 .. (k + 1/2) f0.

    Returns (frequency of the largest amplitude in the band, that amplitude, median amplitude of
    the band outside +-3 bins of k f0). A Hann window's main lobe is +-2 bins wide, so the median
    is the neighbouring spectrum, not the line's own skirt."""
    centre = k * f0
    band = (f >= centre - 0.5 * f0) & (f <= centre + 0.5 * f0)
    idx = np.flatnonzero(band)
    if idx.size == 0:
        raise ValueError(f"no bins around {centre} Hz")
    i = idx[np.argmax(a[idx])]
    neighbours = band & (np.abs(f - centre) > 3.0 * df)
    if np.count_nonzero(neighbours) < 8:
        raise ValueError(f"too few bins beside {centre} Hz for a neighbourhood")
    return float(f[i]), float(a[i]), float(np.median(a[neighbours]))


# A line "stands clearly above the neighbouring spectrum" when it is at least 10 times (20 dB) the
# median of the bins beside it; the defect "makes" it when it is at least 5 times the healthy
# bearing's amplitude at the same frequency. A healthy bearing has a BPFO line of its own: the
# balls pass the load zone at Nb * FTF = BPFO and the stiffness of the ball set varies at that
# rate (varying compliance), so a BPFO line alone does not show that the defect was set.
LINE_ABOVE_NEIGHBOURS = 10.0
DEFECT_OVER_HEALTHY = 5.0
BPFO_HARMONICS = (1, 2, 3, 4)


def bpfo_signature_problems(t, vx_defect, vx_healthy, bpfo, t_from, t_to):
    """Check the outer-defect signature in housing.vx against a healthy run of the same host.

    For k in BPFO_HARMONICS: the largest amplitude of the acceleration spectrum (from the velocity)
    within (k -+ 1/2) BPFO lies within one bin of k BPFO, it is LINE_ABOVE_NEIGHBOURS times the
    neighbouring median, and DEFECT_OVER_HEALTHY times the healthy run's largest amplitude there.

    Returns (problems, report lines)."""
    f, a_def, df = acceleration_spectrum_from_velocity(t, vx_defect, t_from, t_to)
    f_h, a_hea, _ = acceleration_spectrum_from_velocity(t, vx_healthy, t_from, t_to)
    if not np.array_equal(f, f_h):
        raise ValueError("the two runs have different frequency grids")
    problems, report = [], []
    for k in BPFO_HARMONICS:
        f_peak, a_peak, a_median = harmonic_line(f, a_def, df, bpfo, k)
        _, a_healthy, _ = harmonic_line(f, a_hea, df, bpfo, k)
        report.append(
            f"{k} x BPFO = {k * bpfo:.2f} Hz: peak {a_peak:.4g} m/s2 at {f_peak:.2f} Hz, "
            f"neighbours (median) {a_median:.3g}, healthy {a_healthy:.3g}"
        )
        if abs(f_peak - k * bpfo) > df:
            problems.append(
                f"the largest amplitude near {k} x BPFO ({k * bpfo:.2f} Hz) is at {f_peak:.2f} Hz, "
                f"more than one bin ({df} Hz) away"
            )
        if a_peak < LINE_ABOVE_NEIGHBOURS * a_median:
            problems.append(
                f"{k} x BPFO: {a_peak:.3g} m/s2 is not {LINE_ABOVE_NEIGHBOURS} x the neighbouring "
                f"median {a_median:.3g}"
            )
        if a_peak < DEFECT_OVER_HEALTHY * a_healthy:
            problems.append(
                f"{k} x BPFO: {a_peak:.3g} m/s2 with the defect is not {DEFECT_OVER_HEALTHY} x the "
                f"healthy bearing's {a_healthy:.3g}: was the defect set?"
            )
    return problems, report


def bpfo_from_declared_defaults(md) -> float:
    """BPFO at the declared start value of shaft.speed, Hz (kinematics, bpfo_factor)."""
    return bpfo_factor(md) * start_value(md, "shaft.speed")


# The trapezoid mean of the acceleration samples over a step and the velocity difference over it
# correlate above this when they are the same signal at the same time points. What they do not
# share is what varies within a step; with the outer defect at a 1e-4 s step that leaves 0.97,
# and the same signals one step apart correlate at 0.46.
ACCELERATION_VELOCITY_CORRELATION = 0.9


def assert_acceleration_matches_velocity(t, a, v, t_from):
    """The acceleration output is the time derivative of the velocity output at the same points:
    corr((a_k + a_k+1)/2, (v_k+1 - v_k)/h) over t >= t_from is at least
    ACCELERATION_VELOCITY_CORRELATION, and the acceleration is not identically 0."""
    t, a, v = (np.asarray(x, dtype=np.float64) for x in (t, a, v))
    h = np.diff(t)
    sel = t[1:] >= t_from
    trapezoid = 0.5 * (a[1:] + a[:-1])[sel]
    difference = (np.diff(v) / h)[sel]
    assert np.any(trapezoid != 0.0), "the acceleration is identically 0"
    r = float(np.corrcoef(trapezoid, difference)[0, 1])
    rms_a, rms_dv = np.sqrt(np.mean(a[1:][sel] ** 2)), np.sqrt(np.mean(difference**2))
    print(f"acceleration vs velocity: correlation {r:.4f}, RMS {rms_a:.4g} and {rms_dv:.4g} m/s2")
    assert r >= ACCELERATION_VELOCITY_CORRELATION, (
        f"the acceleration output does not follow the velocity output: correlation {r:.3f}"
    )


def pinned_version(package: str, requirements: Path | None = None) -> str | None:
    """The version requirements-test.txt pins for a package (None when it pins none)."""
    path = requirements or Path(__file__).resolve().parents[2] / "requirements-test.txt"
    prefix = package.lower().replace("_", "-") + "=="
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line.lower().replace("_", "-").startswith(prefix):
            return line[len(prefix):].strip()
    return None


class FixedStepRunner:
    """Runs of one FMU (the bearing, or a container holding it) through fmpy's FMU2Slave, with
    the archive extracted once for all of them. Communication points are exactly t_n = n h with
    the step h itself (not t_n+1 - t_n), the way the FMU container steps the FMUs it holds, so
    that a run of the container and a run of the bearing make the same calls on the bearing."""

    def __init__(self, fmu_path):
        self.md = read_model_description(str(fmu_path))
        self.unzipdir = extract(str(fmu_path))
        self.vars = {v.name: v for v in self.md.modelVariables}

    def _set(self, fmu, name, value):
        v = self.vars[name]
        vr = [v.valueReference]
        if v.type == "Real":
            fmu.setReal(vr, [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            fmu.setInteger(vr, [int(value)])
        elif v.type == "Boolean":
            fmu.setBoolean(vr, [bool(value)])
        else:
            raise TypeError(f"{name}: unsupported type {v.type}")

    def _get(self, fmu, name) -> float:
        v = self.vars[name]
        vr = [v.valueReference]
        if v.type == "Real":
            return float(fmu.getReal(vr)[0])
        if v.type in ("Integer", "Enumeration"):
            return float(fmu.getInteger(vr)[0])
        if v.type == "Boolean":
            return 1.0 if fmu.getBoolean(vr)[0] else 0.0
        raise TypeError(f"{name}: unsupported type {v.type}")

    def run(self, start_values: dict, n_steps: int, h: float, outputs, read_back=()):
        """Set the start values (before initialization), initialize, read `read_back` back,
        step n_steps times and read `outputs` after each step.

        Returns ({name: value read back}, rows of outputs, one per step)."""
        fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="runner",
        )
        fmu.instantiate()
        try:
            fmu.setupExperiment(startTime=0.0)
            for name, value in start_values.items():
                self._set(fmu, name, value)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            back = {name: self._get(fmu, name) for name in read_back}
            rows = np.empty((n_steps, len(outputs)), dtype=np.float64)
            for n in range(n_steps):
                fmu.doStep(currentCommunicationPoint=n * h, communicationStepSize=h)
                rows[n] = [self._get(fmu, name) for name in outputs]
            fmu.terminate()
        finally:
            fmu.freeInstance()  # also unloads the library
        return back, rows

    def close(self):
        shutil.rmtree(self.unzipdir, ignore_errors=True)


# fmpy's native logger proxy (fmpy/logging, `addLoggerProxy`) keeps ONE process-wide pointer to
# the Python logger it formats messages for: simulate_fmu(logger=...) points it at a ctypes
# callback that is freed when the call returns, after which any FMU instantiated with fmpy's
# default callbacks crashes the process (SIGSEGV in logMessage) the first time it logs. Every
# test that passes its own logger restores the default afterwards with this, which points the
# proxy at fmpy's own printLogMessage through a callback kept alive for the process.
_KEPT_CALLBACKS = []


def restore_fmpy_default_logger() -> None:
    from ctypes import byref

    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage
    from fmpy.logging import addLoggerProxy

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(printLogMessage)
    _KEPT_CALLBACKS.append(callbacks)
    addLoggerProxy(byref(callbacks))
