//! The model as the solvers see it over one communication interval: the bearing's states plus
//! the ball-force integrals, the inputs held, prescribed bodies on their paths, and (for the
//! event-located solver) the defect-zone membership held between located switches.

use crate::model::dynamics::{
    State, N_STATES, THETA_C, THETA_S, VXH, VXS, VYH, VYS, XH, XS, YH, YS,
};
use crate::model::{BearingModel, Inputs};
use crate::solver::{EventSystem, OdeSystem, StepEnds};
use nalgebra::SVector;

/// The states the solver integrates: the model's [`N_STATES`], then the integrals of the ball
/// force over the current interval, J = int F dt (x, y) and M = int F (t - t_k) dt (x, y), which
/// a co-simulation master needs to hand the force to a rotor model to higher order than a held
/// value. They cost four additions per evaluation.
pub(super) const N_SOLVED: usize = N_STATES + 4;
pub(super) const JX: usize = N_STATES;
pub(super) const MX: usize = N_STATES + 2;
pub(super) type Solved = SVector<f64, N_SOLVED>;

/// The higher-order terms of a prescribed body's path over the next interval: its acceleration
/// and jerk at the interval's start, per axis, from the host's input derivatives. With them the
/// body moves as x(tau) = x_in + vx_in tau + a tau^2/2 + j tau^3/6 (a cubic: the Hermite
/// interpolation between two rotor states is one); without them linearly. They apply to one
/// interval and are cleared after it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PathTerms {
    pub accel: [f64; 2],
    pub jerk: [f64; 2],
}

/// A prescribed body's path over an interval: its state at the start and the higher terms.
#[derive(Debug, Clone, Copy)]
pub(super) struct Path {
    /// Indices of x, y, vx, vy in the state.
    pub at: [usize; 4],
    pub start: [f64; 4],
    pub terms: PathTerms,
}

impl Path {
    /// Position, velocity and acceleration of axis `k` at `tau` after the start.
    #[inline(always)]
    pub fn eval(&self, k: usize, tau: f64) -> (f64, f64, f64) {
        let (x, v) = (self.start[k], self.start[k + 2]);
        let (a, j) = (self.terms.accel[k], self.terms.jerk[k]);
        (
            x + tau * (v + tau * (0.5 * a + tau * j / 6.0)),
            v + tau * (a + 0.5 * j * tau),
            a + j * tau,
        )
    }
}

/// Scales of the error norm of the event-located solver: a component's error is measured
/// against tolerance x (scale + |value|). Displacements in the bearing are micrometres (the
/// clearance, the Hertz deflections), velocities millimetres per second.
const POSITION_SCALE: f64 = 1e-6;
const VELOCITY_SCALE: f64 = 1e-3;
const ERROR_SCALES: [f64; 8] = [
    POSITION_SCALE,
    POSITION_SCALE,
    VELOCITY_SCALE,
    VELOCITY_SCALE,
    POSITION_SCALE,
    POSITION_SCALE,
    VELOCITY_SCALE,
    VELOCITY_SCALE,
];

/// The model as an ODE system under held inputs over one interval from `t0`.
pub(super) struct HeldInputs<'a> {
    pub model: &'a BearingModel,
    pub inputs: &'a Inputs,
    pub t0: f64,
    /// Prescribed bodies (shaft, housing) and their paths.
    pub paths: [Option<Path>; 2],
    /// The event-located solver's relative tolerance.
    pub tolerance: f64,
}

impl HeldInputs<'_> {
    /// dy/dt with the defect zones tested (`None`) or held (`Some(mask)`).
    #[inline(always)]
    fn eval(&self, zones: Option<u64>, t: f64, y: &Solved) -> Solved {
        let tau = t - self.t0;
        let mut m: State = y.fixed_rows::<N_STATES>(0).into_owned();
        // A prescribed body is where its path says at every stage, exactly.
        for p in self.paths.iter().flatten() {
            for k in 0..2 {
                let (x, v, _) = p.eval(k, tau);
                m[p.at[k]] = x;
                m[p.at[k + 2]] = v;
            }
        }
        let (d, f) = self.model.derivatives_in_zones(&m, self.inputs, zones);
        let mut out = Solved::zeros();
        out.fixed_rows_mut::<N_STATES>(0).copy_from(&d);
        for p in self.paths.iter().flatten() {
            for k in 0..2 {
                let (_, v, a) = p.eval(k, tau);
                out[p.at[k]] = v;
                out[p.at[k + 2]] = a;
            }
        }
        out[JX] = f.fx;
        out[JX + 1] = f.fy;
        out[MX] = f.fx * tau;
        out[MX + 1] = f.fy * tau;
        out
    }

    /// Every ball's deflection and its rate in state `y` with rates `f`, zones held.
    fn deflections(&self, zones: u64, y: &Solved, f: &Solved, out: &mut [(f64, f64); 64]) {
        let (dx, dy) = (y[XS] - y[XH], y[YS] - y[YH]);
        let (dvx, dvy) = (f[XS] - f[XH], f[YS] - f[YH]);
        let w = f[THETA_C];
        self.model
            .contact_in_zones(dx, dy, y[THETA_C], y[THETA_S], Some(zones), |b| {
                // d/dt of eq. (11) with phi_i' = w_c (the depth is constant while zones hold).
                let rate = dvx * b.cos + dvy * b.sin + w * (dy * b.cos - dx * b.sin);
                out[b.index] = (b.deflection, rate);
            });
    }
}

impl OdeSystem<N_SOLVED> for HeldInputs<'_> {
    #[inline(always)]
    fn rhs(&self, t: f64, y: &Solved) -> Solved {
        self.eval(None, t, y)
    }
}

impl EventSystem<N_SOLVED> for HeldInputs<'_> {
    /// Which balls are inside the defect zone, bit i = ball i.
    type Mode = u64;

    #[inline(always)]
    fn rhs_in(&self, zones: u64, t: f64, y: &Solved) -> Solved {
        self.eval(Some(zones), t, y)
    }

    fn next_switch(&self, zones: u64, _t: f64, y: &Solved, horizon: f64) -> Option<(f64, u64)> {
        self.model
            .next_zone_switch(zones, y[THETA_C], y[THETA_S], self.inputs.speed, horizon)
            .map(|(dt, next)| (_t + dt, next))
    }

    /// Contact onset or loss of any ball: its deflection changing sign.
    fn first_crossing(&self, zones: u64, s: &StepEnds<'_, N_SOLVED>) -> Option<f64> {
        let n = self.model.n_balls();
        let mut start = [(0.0, 0.0); 64];
        let mut end = [(0.0, 0.0); 64];
        self.deflections(zones, s.y0, s.f0, &mut start);
        self.deflections(zones, s.y1, s.f1, &mut end);
        (0..n)
            .filter_map(|i| s.root(start[i].0, start[i].1, end[i].0, end[i].1))
            .min_by(f64::total_cmp)
    }

    /// The RMS over the eight mechanical states of error / (tolerance (scale + |y|)).
    fn error_norm(&self, y0: &Solved, y1: &Solved, error: &Solved) -> f64 {
        let mut sum = 0.0;
        for (i, scale) in [XS, YS, VXS, VYS, XH, YH, VXH, VYH]
            .into_iter()
            .zip(ERROR_SCALES)
        {
            let sc = self.tolerance * (scale + y0[i].abs().max(y1[i].abs()));
            let r = error[i] / sc;
            sum += r * r;
        }
        (sum / 8.0).sqrt()
    }
}

pub(super) fn model_part(y: &Solved) -> State {
    y.fixed_rows::<N_STATES>(0).into_owned()
}
