#!/usr/bin/env python3
"""Time the packaged bearing FMU against peers that a Python user would write, in one run.

Usage:
    .venv-bench/bin/python scripts/bench_peers.py [--fmu FMU] [--runs 5] [--stop-time 0.5]
        [--ivp-methods RK45,LSODA] [--rtol 1e-6] [--json FILE]

Needs the packages of requirements-bench.txt (scripts/bench_realtime.sh creates .venv-bench
with them) and the packaged FMU (`bash scripts/main.sh` builds fmu-out/DeepGrooveBallBearing.fmu).

The scenario is the paper's large outer defect: the 6206 with 9 balls at 1500 rpm under 1000 N
on the shaft along +X, an outer-race defect 2 mm wide at 0 degrees (`defect.kind` = 2,
`defect.width` = 2e-3), starting at rest at zero displacement, 0.5 s simulated with an output
every 1e-4 s. On it, the script runs

  fmu         the packaged FMU through `fmpy.simulate_fmu` (co-simulation, output_interval
              1e-4 s, solver.method = rk4 at its default `solver.step`, every output recorded, as
              a user calls it), and once more with its default solver (dopri5); the FMU is
              extracted once beforehand, so unzipping is not timed;
  solve_ivp   the same equations in numpy (vectorised over the balls) integrated by
              `scipy.integrate.solve_ivp` (RK45 and LSODA by default) at rtol 1e-6;
  numba RK4   the same equations as an `@njit` right-hand side and a fixed-step RK4 at the FMU's
              step (6 us), stepping the way the FMU does (on its own grid from the start, each
              output a short side step from the last grid point); timed after a JIT warm-up,
              and its cost per RK4 step in ns.

Each is timed `--runs` times; the table gives the median wall time, the spread (min-max), the
real-time factor (simulated s per wall s, at the median) and the wall time relative to the FMU's.

The peers' parameters come from the FMU itself: the start values of modelDescription.xml and
the calculated parameters `bearing.K_used` (the Hertz constant) and `defect.depth_used` (eq. 19)
read from an initialised instance. The outer race diameter, which sets the defect's half angle
W / d_o, is derived as the FMU documents for `bearing.d_o` = 0: d_o = d_m + D + Pd/2.

Before any figure is printed the peers are checked to be the same equations: their housing.x
and housing.ax (eq. 16 at each output time) are compared with the FMU's over the whole run as a
relative RMS difference, rms(peer - fmu) / rms(fmu). The bounds (see `BOUNDS_RK4` and
`ivp_bound`): the numba RK4 takes the FMU's very steps, so it must agree to rounding; solve_ivp
solves the ODE to its tolerance while the FMU's RK4 carries its own error at 6 us (the defect's
edges make the right-hand side jump, which RK4 resolves only to its step), so solve_ivp is held
to a bound made of the RK4's own error, measured in the same run by a numba RK4 at a quarter
of the step, plus the tolerance. The script exits 1 when a peer is off its bound (after
printing the table, so the figures can be inspected), 2 when the FMU or a package is missing.

The output is a markdown table and a machine line (cores, CPU, date, load average) for
BENCHMARKS.md; `--json FILE` writes the same figures.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, NamedTuple, Sequence

import numpy as np

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_FMU = REPO_ROOT / "fmu-out" / "DeepGrooveBallBearing.fmu"

# The state vector, as src/model/dynamics.rs orders it.
XS, YS, VXS, VYS, XH, YH, VXH, VYH, THETA_S, THETA_C = range(10)
N_STATES = 10

# defect.kind's enumeration in the FMU (1 = none, 2 = outer, 3 = inner).
DEFECT_NONE, DEFECT_OUTER, DEFECT_INNER = 1, 2, 3

# The numba RK4 takes the FMU's own steps with the same formulas: what is left is rounding (the
# FMU computes each ball's sine and cosine by angle addition, the peer directly; sums in another
# order), about 1e-15 relative per step. 1e-6 leaves room for the contact to amplify it, and is
# still far below what a small change of the equations or the stepping does: K rounded to 1.027e10
# (the four digits physics.md quotes) gives 3e-5 in housing.x and 1.4e-3 in housing.ax over 0.1 s;
# restarting the grid at every output time (16 steps of 6 us and one of 4 us, the FMU before it
# kept its own grid) gives about 3e-5 and 1e-2.
BOUNDS_RK4 = {"housing.x": 1e-6, "housing.ax": 1e-6}


class Params(NamedTuple):
    """The model's parameters in SI units, as the peers use them (a NamedTuple, so numba takes it)."""

    k_hertz: float  # K of eq. (1), N/m^n
    exponent: float  # n of eq. (1)
    n_balls: int
    half_clearance: float  # Pd / 2, m
    cage_phase: float  # phi_0, rad
    cage_ratio: float  # w_c / w_s = (1 - D/d_m) / 2, eq. (6)
    shaft_mass: float
    shaft_stiffness: float
    shaft_damping: float
    housing_mass: float
    housing_stiffness: float
    housing_damping: float
    speed: float  # w_s, rad/s
    shaft_load_x: float
    shaft_load_y: float
    housing_load_x: float
    housing_load_y: float
    defect_kind: int  # DEFECT_NONE, DEFECT_OUTER or DEFECT_INNER
    defect_angle: float  # alpha, rad
    defect_half_angle: float  # W / d_o (outer) or W / d_i (inner), rad
    defect_depth: float  # Delta, m


@dataclass
class Scenario:
    """What is simulated: the FMU's start values to set, the simulated time and output interval."""

    start_values: dict[str, float | int]
    stop_time: float
    output_interval: float

    def output_times(self) -> np.ndarray:
        """The output times t_k = k * interval, as fmpy computes its communication points."""
        n = int(round(self.stop_time / self.output_interval))
        return np.arange(n + 1) * self.output_interval


@dataclass
class Timing:
    """Wall times of repeated runs of one contender, and what it is."""

    name: str
    what: str
    walls: list[float] = field(default_factory=list)
    notes: str = ""

    @property
    def median(self) -> float:
        return statistics.median(self.walls)


@dataclass
class Comparison:
    """Relative RMS differences of a peer's housing.x and housing.ax from the FMU's."""

    name: str
    differences: dict[str, float]
    bounds: dict[str, float]

    @property
    def ok(self) -> bool:
        return all(self.differences[k] <= self.bounds[k] for k in self.bounds)


# --------------------------------------------------------------------------------------------
# The FMU: its parameters, and the run through fmpy
# --------------------------------------------------------------------------------------------


def read_parameters(fmu_dir: str, scenario: Scenario) -> tuple[Params, float]:
    """The model's parameters for `scenario` from the extracted FMU, and its RK4 step (s).

    Start values come from modelDescription.xml (overridden by the scenario's); K and the defect
    depth are read from an instance initialised with the scenario's values, so they are the
    FMU's own (Hertz by eqs. 2-3, depth by eq. 19), not re-derived here.
    """
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    md = fmpy.read_model_description(fmu_dir)
    variables = {v.name: v for v in md.modelVariables}
    start: dict[str, float] = {}
    for v in md.modelVariables:
        if v.start is not None and v.type in ("Real", "Integer", "Enumeration", "Boolean"):
            start[v.name] = float(v.start in (True, "true")) if v.type == "Boolean" else float(v.start)
    start.update(scenario.start_values)

    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=fmu_dir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="parameters",
    )
    slave.instantiate()
    try:
        slave.setupExperiment(startTime=0.0)
        for name, value in scenario.start_values.items():
            v = variables[name]
            if v.type == "Real":
                slave.setReal([v.valueReference], [float(value)])
            else:
                slave.setInteger([v.valueReference], [int(value)])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        k_used, depth_used = slave.getReal(
            [variables["bearing.K_used"].valueReference, variables["defect.depth_used"].valueReference]
        )
        slave.terminate()
    finally:
        slave.freeInstance()

    if start["init.equilibrium"] != 0.0:
        raise SystemExit("error: the peers start at rest at zero displacement; init.equilibrium must be false")
    if start["coupling.shaft"] != 1 or start["coupling.housing"] != 1:
        raise SystemExit("error: the peers integrate both bodies; coupling.shaft/housing must be 1 (integrated)")

    ball_d, pitch_d, clearance = start["bearing.D"], start["bearing.d_m"], start["bearing.Pd"]
    kind = int(start["defect.kind"])
    # The race diameters in use: as given, or derived (the FMU's documentation of bearing.d_o/d_i).
    d_o = start["bearing.d_o"] or pitch_d + ball_d + 0.5 * clearance
    d_i = start["bearing.d_i"] or pitch_d - ball_d - 0.5 * clearance
    race_d = d_i if kind == DEFECT_INNER else d_o
    params = Params(
        k_hertz=float(k_used),
        exponent=start["bearing.n"],
        n_balls=int(start["bearing.Nb"]),
        half_clearance=0.5 * clearance,
        cage_phase=start["cage.phi0"],
        cage_ratio=0.5 * (1.0 - ball_d / pitch_d),
        shaft_mass=start["shaft.m"],
        shaft_stiffness=start["shaft.k"],
        shaft_damping=start["shaft.c"],
        housing_mass=start["housing.m"],
        housing_stiffness=start["housing.k"],
        housing_damping=start["housing.c"],
        speed=start["shaft.speed"],
        shaft_load_x=start["shaft.F_ext_x"],
        shaft_load_y=start["shaft.F_ext_y"],
        housing_load_x=start["housing.F_ext_x"],
        housing_load_y=start["housing.F_ext_y"],
        defect_kind=kind,
        defect_angle=start["defect.angle"],
        defect_half_angle=start["defect.width"] / race_d if kind != DEFECT_NONE else 0.0,
        defect_depth=float(depth_used) if kind != DEFECT_NONE else 0.0,
    )
    return params, float(start["solver.step"])


def run_fmu(fmu_dir: str, scenario: Scenario) -> np.ndarray:
    """The FMU through fmpy.simulate_fmu, as a user calls it: a structured array of all outputs."""
    import fmpy

    return fmpy.simulate_fmu(
        fmu_dir,
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=scenario.stop_time,
        output_interval=scenario.output_interval,
        start_values=scenario.start_values,
    )


# --------------------------------------------------------------------------------------------
# Peer 1: numpy + scipy.integrate.solve_ivp
# --------------------------------------------------------------------------------------------


def wrap(angle: np.ndarray | float) -> np.ndarray | float:
    """Maps angles to [-pi, pi) (the model's (-pi, pi] differs only at -pi, never in a zone)."""
    return np.remainder(np.asarray(angle) + math.pi, 2.0 * math.pi) - math.pi


def ball_force(p: Params, dx, dy, theta_s, theta_c):
    """Force of the balls on the housing (eqs. 1, 5, 11-13, 18-21), vectorised over the balls.

    dx, dy, theta_s, theta_c may be scalars or arrays of samples (then the balls are the last
    axis). Returns (Fx, Fy); minus this acts on the shaft.
    """
    offsets = 2.0 * math.pi * np.arange(p.n_balls) / p.n_balls + p.cage_phase
    phi = np.asarray(theta_c)[..., None] + offsets  # eq. (5)
    cos, sin = np.cos(phi), np.sin(phi)
    delta = np.asarray(dx)[..., None] * cos + np.asarray(dy)[..., None] * sin - p.half_clearance
    if p.defect_kind != DEFECT_NONE:
        centre = p.defect_angle if p.defect_kind == DEFECT_OUTER else np.asarray(theta_s)[..., None] + p.defect_angle
        in_zone = np.abs(wrap(phi - centre)) <= p.defect_half_angle  # eqs. (20)-(21)
        delta = delta - p.defect_depth * in_zone  # eq. (11)
    load = p.k_hertz * np.maximum(delta, 0.0) ** p.exponent  # eq. (1), compression only
    return (load * cos).sum(axis=-1), (load * sin).sum(axis=-1)


def numpy_rhs(p: Params) -> Callable[[float, np.ndarray], np.ndarray]:
    """dy/dt of eqs. (14)-(17) and (6) for solve_ivp, with the parameters bound."""

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        xs, ys, vxs, vys, xh, yh, vxh, vyh, theta_s, theta_c = y
        fx, fy = ball_force(p, xs - xh, ys - yh, theta_s, theta_c)
        return np.array(
            [
                vxs,
                vys,
                (p.shaft_load_x - p.shaft_damping * vxs - p.shaft_stiffness * xs - fx) / p.shaft_mass,
                (p.shaft_load_y - p.shaft_damping * vys - p.shaft_stiffness * ys - fy) / p.shaft_mass,
                vxh,
                vyh,
                (p.housing_load_x - p.housing_damping * vxh - p.housing_stiffness * xh + fx) / p.housing_mass,
                (p.housing_load_y - p.housing_damping * vyh - p.housing_stiffness * yh + fy) / p.housing_mass,
                p.speed,
                p.cage_ratio * p.speed,
            ]
        )

    return rhs


def housing_accel(p: Params, y: np.ndarray) -> np.ndarray:
    """housing.ax by eq. (16) at each sample of a (10, n) state history."""
    fx, _ = ball_force(p, y[XS] - y[XH], y[YS] - y[YH], y[THETA_S], y[THETA_C])
    return (p.housing_load_x - p.housing_damping * y[VXH] - p.housing_stiffness * y[XH] + fx) / p.housing_mass


def ivp_atol() -> np.ndarray:
    """Absolute tolerances per state: displacements are ~1e-5 m, velocities ~1e-3 m/s, angles
    tens of rad, so each gets about rtol times its own scale (a scalar would be too loose for
    the displacements or needlessly tight for the angles)."""
    atol = np.empty(N_STATES)
    atol[[XS, YS, XH, YH]] = 1e-12
    atol[[VXS, VYS, VXH, VYH]] = 1e-9
    atol[[THETA_S, THETA_C]] = 1e-9
    return atol


def run_solve_ivp(p: Params, scenario: Scenario, method: str, rtol: float):
    """The numpy right-hand side through solve_ivp, output at the FMU's output times.

    max_step is the output interval: the defect zone is a rectangle about 1 ms wide in time, and
    a step left to grow over the smooth stretches between impacts could step over it unseen.
    """
    from scipy.integrate import solve_ivp

    times = scenario.output_times()
    return solve_ivp(
        numpy_rhs(p),
        (0.0, times[-1]),
        np.zeros(N_STATES),
        method=method,
        t_eval=times,
        rtol=rtol,
        atol=ivp_atol(),
        max_step=scenario.output_interval,
    )


# --------------------------------------------------------------------------------------------
# Peer 2: numba, a fixed-step RK4
# --------------------------------------------------------------------------------------------


def numba_functions():
    """JIT-compiled right-hand side and RK4 drivers (numba imported here, so --help is quick).

    Returns (simulate, rk4_steps): simulate(y0, p, times, h) -> (10, len(times)) states at the
    output times; rk4_steps(y, p, h, n) -> the state after n steps of h.
    """
    from numba import njit

    @njit(cache=False)
    def rhs(y, p):
        dx = y[0] - y[4]
        dy = y[1] - y[5]
        fx = 0.0
        fy = 0.0
        for i in range(p.n_balls):
            phi = y[9] + 2.0 * math.pi * i / p.n_balls + p.cage_phase  # eq. (5)
            c = math.cos(phi)
            s = math.sin(phi)
            delta = dx * c + dy * s - p.half_clearance  # eq. (11)
            if p.defect_kind != 1:
                centre = p.defect_angle if p.defect_kind == 2 else y[8] + p.defect_angle
                a = (phi - centre + math.pi) % (2.0 * math.pi) - math.pi
                if abs(a) <= p.defect_half_angle:  # eqs. (20)-(21)
                    delta -= p.defect_depth
            if delta > 0.0:
                q = p.k_hertz * delta**p.exponent  # eq. (1)
                fx += q * c
                fy += q * s
        d = np.empty(10)
        d[0] = y[2]
        d[1] = y[3]
        d[2] = (p.shaft_load_x - p.shaft_damping * y[2] - p.shaft_stiffness * y[0] - fx) / p.shaft_mass
        d[3] = (p.shaft_load_y - p.shaft_damping * y[3] - p.shaft_stiffness * y[1] - fy) / p.shaft_mass
        d[4] = y[6]
        d[5] = y[7]
        d[6] = (p.housing_load_x - p.housing_damping * y[6] - p.housing_stiffness * y[4] + fx) / p.housing_mass
        d[7] = (p.housing_load_y - p.housing_damping * y[7] - p.housing_stiffness * y[5] + fy) / p.housing_mass
        d[8] = p.speed
        d[9] = p.cage_ratio * p.speed
        return d

    @njit(cache=False)
    def rk4_step(y, p, h):
        k1 = rhs(y, p)
        k2 = rhs(y + 0.5 * h * k1, p)
        k3 = rhs(y + 0.5 * h * k2, p)
        k4 = rhs(y + h * k3, p)
        return y + (k1 + 2.0 * (k2 + k3) + k4) * (h / 6.0)

    @njit(cache=False)
    def simulate(y0, p, times, h):
        # As the FMU steps: RK4 on its own grid t0 + k h, whatever the output times; the value
        # at an output time between grid points is one short step from the last grid point
        # (not kept: the grid goes on from that point).
        out = np.empty((10, times.shape[0]))
        y = y0.copy()
        out[:, 0] = y
        t0 = times[0]
        k = 0
        for i in range(1, times.shape[0]):
            t_end = times[i]
            landed = False
            while True:
                t_next = t0 + (k + 1) * h
                if t_next > t_end + 1e-9 * h:
                    break
                y = rk4_step(y, p, t_next - (t0 + k * h))
                k += 1
                if t_next >= t_end - 1e-9 * h:
                    landed = True
                    break
            if landed:
                out[:, i] = y
            else:
                out[:, i] = rk4_step(y, p, t_end - (t0 + k * h))
        return out

    @njit(cache=False)
    def rk4_steps(y0, p, h, n):
        y = y0.copy()
        for _ in range(n):
            y = rk4_step(y, p, h)
        return y

    return simulate, rk4_steps


# --------------------------------------------------------------------------------------------
# Timing, comparison, report
# --------------------------------------------------------------------------------------------


def time_runs(fn: Callable[[], object], runs: int) -> tuple[list[float], object]:
    """Wall times of `runs` calls of fn (perf_counter) and the last call's result."""
    walls, result = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        result = fn()
        walls.append(time.perf_counter() - t0)
    return walls, result


def relative_rms(peer: np.ndarray, reference: np.ndarray) -> float:
    """rms(peer - reference) / rms(reference)."""
    return float(np.sqrt(np.mean((peer - reference) ** 2)) / np.sqrt(np.mean(reference**2)))


def compare(name: str, housing_x: np.ndarray, housing_ax: np.ndarray, fmu: np.ndarray, bounds: dict[str, float]) -> Comparison:
    """A peer's housing.x and housing.ax against the FMU's, sample by sample."""
    return Comparison(
        name=name,
        differences={
            "housing.x": relative_rms(housing_x, fmu["housing.x"]),
            "housing.ax": relative_rms(housing_ax, fmu["housing.ax"]),
        },
        bounds=bounds,
    )


def ivp_bound(rk4_error: dict[str, float], rtol: float) -> dict[str, float]:
    """The bound for solve_ivp against the FMU: the FMU's RK4 is not the exact solution either.

    Its error at 6 us is estimated in the run by the numba RK4 (the FMU's equations and steps)
    against itself at a quarter of the step; RK4's error near the defect's edges is first order
    in the step, so the estimate is about 3/4 of the true error. solve_ivp's own error is a
    modest multiple of rtol after 0.5 s. Bound: 2 x the estimate + 100 rtol.
    """
    return {k: 2.0 * v + 100.0 * rtol for k, v in rk4_error.items()}


def machine() -> dict[str, object]:
    """Cores, CPU model, date, load average, Python and library versions."""
    cpu = platform.processor() or platform.machine()
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        cpu = next(line.split(":", 1)[1].strip() for line in out.splitlines() if line.startswith("Model name"))
    except (OSError, subprocess.CalledProcessError, StopIteration):
        pass
    import fmpy
    import numba
    import scipy

    return {
        "nproc": os.cpu_count(),
        "cpu": cpu,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "load_before": list(os.getloadavg()),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "fmpy": fmpy.__version__,
    }


def markdown(timings: Sequence[Timing], comparisons: dict[str, Comparison], scenario: Scenario, runs: int,
             ns_per_step: list[float], info: dict[str, object]) -> str:
    """The table and machine line for BENCHMARKS.md."""
    fmu_median = timings[0].median
    lines = [
        f"Large outer defect (defect.kind = 2, width 2 mm), {scenario.stop_time:g} s simulated, output every "
        f"{scenario.output_interval:g} s; wall time of {runs} runs each (median, min-max).",
        "",
        "| contender | what | wall median | wall min-max | real-time factor | wall / FMU's | housing.x vs FMU | housing.ax vs FMU |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for t in timings:
        c = comparisons.get(t.name)
        dx = f"{c.differences['housing.x']:.1e}" if c else "(reference)"
        dax = f"{c.differences['housing.ax']:.1e}" if c else "(reference)"
        lines.append(
            f"| {t.name} | {t.what} | {t.median:.3f} s | {min(t.walls):.3f}-{max(t.walls):.3f} s "
            f"| {scenario.stop_time / t.median:.2f} | {t.median / fmu_median:.2f} | {dx} | {dax} |"
        )
    lines += [
        "",
        f"numba RK4 per step (after warm-up, {runs} runs of the steady defect run): "
        f"median {statistics.median(ns_per_step):.0f} ns, min-max {min(ns_per_step):.0f}-{max(ns_per_step):.0f} ns.",
    ]
    notes = [f"- {t.name}: {t.notes}" for t in timings if t.notes]
    if notes:
        lines += ["", *notes]
    load = info["load_before"]
    lines += [
        "",
        f"machine: {info['nproc']} cores, {info['cpu']}; {info['date']}; load average "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} before, {info['load_after'][0]:.2f} after (1 min); "
        f"Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, numba {info['numba']}, "
        f"fmpy {info['fmpy']}.",
    ]
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """The command line."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="See the module docstring (the top of this file) for what is timed and checked.")
    ap.add_argument("--fmu", type=Path, default=Path(os.environ.get("BEARING_FMU", DEFAULT_FMU)),
                    help="the packaged FMU (default: $BEARING_FMU or fmu-out/DeepGrooveBallBearing.fmu)")
    ap.add_argument("--runs", type=int, default=5, help="timed runs of each contender (default 5)")
    ap.add_argument("--stop-time", type=float, default=0.5, help="simulated time, s (default 0.5)")
    ap.add_argument("--output-interval", type=float, default=1e-4, help="output interval, s (default 1e-4)")
    ap.add_argument("--ivp-methods", default="RK45,LSODA", help="solve_ivp methods, comma-separated (default RK45,LSODA)")
    ap.add_argument("--rtol", type=float, default=1e-6, help="solve_ivp's relative tolerance (default 1e-6)")
    ap.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    if args.runs < 1:
        ap.error("--runs must be >= 1")
    if not (args.stop_time > 0 and args.output_interval > 0 and args.stop_time >= args.output_interval):
        ap.error("need stop-time >= output-interval > 0")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run everything; 0 when every peer matches the FMU, 1 when one does not, 2 when the FMU or a package is missing."""
    args = parse_args(argv)
    if not args.fmu.is_file():
        print(f"error: the FMU {args.fmu} is missing: build it with `bash scripts/main.sh` "
              "(or point --fmu / BEARING_FMU at one)", file=sys.stderr)
        return 2
    try:
        import fmpy
        import numba  # noqa: F401
        import scipy  # noqa: F401
    except ImportError as e:
        print(f"error: {e}: run this script with the packages of requirements-bench.txt, e.g. "
              ".venv-bench/bin/python (scripts/bench_realtime.sh creates .venv-bench)", file=sys.stderr)
        return 2

    info = machine()
    scenario = Scenario(
        # rk4 (solver.method = 1), the method the numba peer writes out; the FMU's default
        # dopri5 is timed beside it.
        start_values={"defect.kind": DEFECT_OUTER, "defect.width": 2e-3, "defect.angle": 0.0,
                      "solver.method": 1},
        stop_time=args.stop_time,
        output_interval=args.output_interval,
    )
    with tempfile.TemporaryDirectory(prefix="bench-peers-") as tmp:
        fmu_dir = fmpy.extract(str(args.fmu), unzipdir=os.path.join(tmp, "fmu"))
        params, step = read_parameters(fmu_dir, scenario)
        times = scenario.output_times()
        print(f"parameters from {args.fmu}: K = {params.k_hertz:.6e} N/m^{params.exponent:g}, "
              f"defect depth {params.defect_depth * 1e6:.3f} um, half angle {params.defect_half_angle:.6f} rad, "
              f"RK4 step {step:g} s", file=sys.stderr)

        # 1. The FMU through fmpy.
        print("timing fmpy.simulate_fmu ...", file=sys.stderr)
        fmu_t = Timing("FMU (fmpy)", f"`fmpy.simulate_fmu`, co-simulation, solver.method = rk4 at {step * 1e6:g} us, all outputs recorded")
        fmu_t.walls, fmu_result = time_runs(lambda: run_fmu(fmu_dir, scenario), args.runs)
        default = Scenario(
            start_values={k: v for k, v in scenario.start_values.items() if k != "solver.method"},
            stop_time=scenario.stop_time,
            output_interval=scenario.output_interval,
        )
        dp_t = Timing("FMU (fmpy), default", "`fmpy.simulate_fmu`, the FMU's default solver (dopri5), all outputs recorded")
        dp_t.walls, dp_result = time_runs(lambda: run_fmu(fmu_dir, default), args.runs)
    if len(fmu_result) != len(times) or not np.allclose(fmu_result["time"], times, rtol=0, atol=1e-12):
        print("error: the FMU's output times are not the expected grid", file=sys.stderr)
        return 1

    timings: list[Timing] = [fmu_t, dp_t]
    comparisons: dict[str, Comparison] = {}

    # 2. numba RK4 (first: its quarter-step run also gives the RK4 error estimate used for solve_ivp).
    print("compiling and timing numba ...", file=sys.stderr)
    simulate, rk4_steps = numba_functions()
    y0 = np.zeros(N_STATES)
    t0 = time.perf_counter()
    simulate(y0, params, times[:3], step)
    compile_s = time.perf_counter() - t0
    nb_t = Timing("numba RK4", f"`@njit` RHS + fixed-step RK4 at {step * 1e6:g} us (the FMU's steps)",
                  notes=f"JIT compilation on the first call, not in the wall times: {compile_s:.2f} s")
    nb_t.walls, y_nb = time_runs(lambda: simulate(y0, params, times, step), args.runs)
    timings.append(nb_t)
    comparisons[nb_t.name] = compare(nb_t.name, y_nb[XH], housing_accel(params, y_nb), fmu_result, BOUNDS_RK4)

    n_steps = max(1, int(round(scenario.stop_time / step)))
    rk4_steps(y_nb[:, -1], params, step, 1)  # JIT warm-up
    ns_per_step = [w / n_steps * 1e9 for w in time_runs(lambda: rk4_steps(y_nb[:, -1], params, step, n_steps), args.runs)[0]]

    y_fine = simulate(y0, params, times, step / 4.0)
    rk4_error = {"housing.x": relative_rms(y_nb[XH], y_fine[XH]),
                 "housing.ax": relative_rms(housing_accel(params, y_nb), housing_accel(params, y_fine))}
    dp_t.notes = (f"its housing.x differs by {relative_rms(dp_result['housing.x'], y_fine[XH]):.1e} from the numba "
                  f"RK4 at a quarter of the FMU's step (RK4 at the FMU's step: by {rk4_error['housing.x']:.1e})")

    # 3. solve_ivp.
    ivp_bounds = ivp_bound(rk4_error, args.rtol)
    for method in [m.strip() for m in args.ivp_methods.split(",") if m.strip()]:
        print(f"timing solve_ivp {method} ...", file=sys.stderr)
        t = Timing(f"solve_ivp {method}", f"numpy RHS (vectorised over balls), `scipy.integrate.solve_ivp` {method}, rtol {args.rtol:g}")
        t.walls, sol = time_runs(lambda: run_solve_ivp(params, scenario, method, args.rtol), args.runs)
        if not sol.success:
            print(f"error: solve_ivp {method} failed: {sol.message}", file=sys.stderr)
            return 1
        to_fine = relative_rms(sol.y[XH], y_fine[XH])
        t.notes = (f"{sol.nfev} right-hand side evaluations; its housing.x differs by {to_fine:.1e} from the "
                   f"numba RK4 at a quarter of the FMU's step (by {relative_rms(sol.y[XH], fmu_result['housing.x']):.1e} "
                   "from the FMU)")
        timings.append(t)
        comparisons[t.name] = compare(t.name, sol.y[XH], housing_accel(params, sol.y), fmu_result, ivp_bounds)

    info["load_after"] = list(os.getloadavg())
    print(markdown(timings, comparisons, scenario, args.runs, ns_per_step, info))
    print()
    print(f"RK4 at {step * 1e6:g} us against RK4 at {step / 4 * 1e6:g} us (the FMU's own step error, estimated): "
          f"housing.x {rk4_error['housing.x']:.1e}, housing.ax {rk4_error['housing.ax']:.1e}")
    failed = [c for c in comparisons.values() if not c.ok]
    for c in comparisons.values():
        verdict = "ok" if c.ok else "FAILED"
        parts = ", ".join(f"{k} {c.differences[k]:.2e} (bound {c.bounds[k]:.1e})" for k in c.bounds)
        print(f"same equations, {c.name}: {parts}: {verdict}")

    if args.json:
        args.json.write_text(json.dumps({
            "scenario": asdict(scenario),
            "parameters": params._asdict(),
            "rk4_step": step,
            "runs": args.runs,
            "timings": [{**asdict(t), "median": t.median, "real_time_factor": scenario.stop_time / t.median,
                         "relative_to_fmu": t.median / fmu_t.median} for t in timings],
            "numba_ns_per_rk4_step": ns_per_step,
            "rk4_error_estimate": rk4_error,
            "comparisons": {k: {**asdict(c), "ok": c.ok} for k, c in comparisons.items()},
            "machine": info,
        }, indent=2) + "\n")
    if failed:
        print("error: " + ", ".join(c.name for c in failed) + " do not match the FMU", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
