//! One run of one setting, and its errors against a reference.

use std::time::Instant;

use analysis::line_amplitude;
use bearing_fmu::model::{DefectFrequencies, DefectKind};
use bearing_fmu::sim::{Scenario, SimError, Simulator, SolverMethod};

/// A scenario of the study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    pub name: &'static str,
    pub kind: DefectKind,
    /// Defect width, m.
    pub width: f64,
}

impl Case {
    pub const OUTER: Case = Case {
        name: "outer 2 mm",
        kind: DefectKind::Outer,
        width: 2e-3,
    };
    pub const INNER: Case = Case {
        name: "inner 2 mm",
        kind: DefectKind::Inner,
        width: 2e-3,
    };

    pub fn scenario(&self) -> Scenario {
        let mut s = Scenario::default();
        s.params.defect.kind = self.kind;
        s.params.defect.width = self.width;
        s
    }

    /// The fault frequency whose harmonics are measured: BPFO or BPFI, Hz.
    pub fn fault_frequency(&self) -> f64 {
        let s = self.scenario();
        let g = s
            .params
            .geometry
            .resolved()
            .expect("the default geometry is valid");
        let f = DefectFrequencies::at(&g, s.inputs.speed);
        match self.kind {
            DefectKind::Inner => f.bpfi,
            _ => f.bpfo,
        }
    }

    pub fn fault_name(&self) -> &'static str {
        match self.kind {
            DefectKind::Inner => "BPFI",
            _ => "BPFO",
        }
    }
}

/// A method and its setting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setting {
    /// RK4 at this fixed step, s.
    Rk4(f64),
    /// dopri5 at this tolerance.
    Dopri5(f64),
}

impl Setting {
    pub fn apply(&self, s: &mut Scenario) {
        match *self {
            Setting::Rk4(h) => {
                s.settings.method = SolverMethod::Rk4;
                s.settings.step = h;
            }
            Setting::Dopri5(tol) => {
                s.settings.method = SolverMethod::Dopri5;
                s.settings.tolerance = tol;
            }
        }
    }

    pub fn method(&self) -> &'static str {
        match self {
            Setting::Rk4(_) => "rk4",
            Setting::Dopri5(_) => "dopri5",
        }
    }

    /// The step or the tolerance.
    pub fn value(&self) -> f64 {
        match *self {
            Setting::Rk4(v) | Setting::Dopri5(v) => v,
        }
    }

    pub fn label(&self) -> String {
        match *self {
            Setting::Rk4(h) => format!("rk4 h = {} us", (h * 1e15).round() / 1e9),
            Setting::Dopri5(t) => format!("dopri5 tol = {t:e}"),
        }
    }
}

/// What a run records at each output point.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub t: Vec<f64>,
    /// housing.ax, m/s^2.
    pub ax: Vec<f64>,
    /// housing.vx, m/s.
    pub vx: Vec<f64>,
    /// Solver steps over the run.
    pub steps: usize,
}

/// A run's trace and its median wall time.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub trace: Trace,
    /// Median wall time of the stepping loop, s, and its spread (min, max).
    pub wall: f64,
    pub wall_range: (f64, f64),
}

/// Runs `setting` on `case` to `stop` with outputs every `dt`, `repeats` times (the trace of
/// the last; the runs are deterministic).
pub fn run_setting(
    case: &Case,
    setting: Setting,
    stop: f64,
    dt: f64,
    repeats: usize,
) -> Result<Measured, SimError> {
    let mut scenario = case.scenario();
    setting.apply(&mut scenario);
    let n = (stop / dt).round() as usize;
    let mut walls = Vec::with_capacity(repeats);
    let mut trace = Trace::default();
    for _ in 0..repeats.max(1) {
        let mut tr = Trace {
            t: Vec::with_capacity(n),
            ax: Vec::with_capacity(n),
            vx: Vec::with_capacity(n),
            steps: 0,
        };
        let started = Instant::now();
        let mut sim = Simulator::new(&scenario, 0.0)?;
        for k in 1..=n {
            tr.steps += sim.advance_to(k as f64 * dt)?;
            let o = sim.outputs();
            tr.t.push(sim.time());
            tr.ax.push(o.housing.ax);
            tr.vx.push(o.housing.vx);
        }
        walls.push(started.elapsed().as_secs_f64());
        trace = tr;
    }
    walls.sort_by(f64::total_cmp);
    Ok(Measured {
        trace,
        wall: walls[walls.len() / 2],
        wall_range: (walls[0], walls[walls.len() - 1]),
    })
}

/// A run's errors against the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    /// rms(ax - ax_ref) / rms(ax_ref) over the whole run.
    pub acceleration_rms: f64,
    /// The three harmonics' relative errors.
    pub harmonics: [f64; 3],
}

impl Errors {
    /// The largest of the three harmonics' |relative error|.
    pub fn harmonic_max(&self) -> f64 {
        self.harmonics.iter().fold(0.0, |m, e| m.max(e.abs()))
    }
}

/// The first three fault harmonics of the housing acceleration, m/s^2.
pub fn harmonics(trace: &Trace, fault: f64, settle: f64) -> [f64; 3] {
    [1.0, 2.0, 3.0].map(|k| line_amplitude(&trace.t, &trace.vx, k * fault, settle))
}

/// The errors of `run` against `reference` (same output times).
pub fn errors(run: &Trace, reference: &Trace, fault: f64, settle: f64) -> Errors {
    assert_eq!(run.t.len(), reference.t.len(), "same output grid");
    let (mut num, mut den) = (0.0, 0.0);
    for (a, r) in run.ax.iter().zip(&reference.ax) {
        num += (a - r) * (a - r);
        den += r * r;
    }
    let (h, h_ref) = (
        harmonics(run, fault, settle),
        harmonics(reference, fault, settle),
    );
    Errors {
        acceleration_rms: (num / den).sqrt(),
        harmonics: [0, 1, 2].map(|k| h[k] / h_ref[k] - 1.0),
    }
}
