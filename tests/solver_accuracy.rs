//! Accuracy of the RK4 driver on the bearing model: order of convergence and energy.
// Tests set fields one by one on a default: clearer than struct-update syntax here.
#![allow(clippy::field_reassign_with_default)]

mod common;

use analysis::line_amplitude;
use bearing_fmu::model::dynamics::{State, XS};
use bearing_fmu::model::{DefectFrequencies, DefectKind};
use bearing_fmu::sim::{Scenario, Simulator, SolverMethod};

/// A smooth case: a preload keeps every ball in contact (no contact switching) and there is
/// no defect, so the right-hand side is smooth and RK4 must show its order.
fn smooth() -> Scenario {
    let mut s = Scenario::default();
    s.params.geometry.clearance = -40e-6;
    s
}

/// The state at `stop` with `method` at RK4 step or dopri5 tolerance `setting`.
fn state_after(s: &Scenario, stop: f64, method: SolverMethod, setting: f64) -> State {
    let mut s = *s;
    s.settings.method = method;
    match method {
        SolverMethod::Rk4 => s.settings.step = setting,
        SolverMethod::Dopri5 => s.settings.tolerance = setting,
    }
    let mut sim = Simulator::new(&s, 0.0).unwrap();
    sim.advance_to(stop).unwrap();
    *sim.state()
}

fn housing_x_at(s: &Scenario, stop: f64, h: f64) -> State {
    state_after(s, stop, SolverMethod::Rk4, h)
}

#[test]
fn rk4_is_fourth_order_on_the_bearing() {
    let s = smooth();
    let stop = 0.01;
    let reference = housing_x_at(&s, stop, 0.25e-6);
    let err = |h| (housing_x_at(&s, stop, h) - reference).norm();
    let (e1, e2) = (err(4e-6), err(2e-6));
    let ratio = e1 / e2;
    assert!(
        (ratio - 16.0).abs() < 2.0,
        "error ratio {ratio} ({e1:e} / {e2:e})"
    );
}

#[test]
fn energy_is_conserved_without_damping_speed_or_load() {
    let mut s = Scenario::default();
    s.params.shaft.damping = 0.0;
    s.params.housing.damping = 0.0;
    s.inputs.speed = 0.0;
    s.inputs.shaft_load = [0.0, 0.0];
    let mut state = State::zeros();
    state[XS] = 20e-6; // beyond the 5 um radial clearance: balls compressed
    state[XS + 1] = -7e-6;
    // Balls leave and regain contact as the shaft swings through the clearance; at each switch
    // the Hertz force is only C1, which costs RK4 its order. Measured drift over 0.1 s: 7.8e-5 at
    // the default 6 us, 4.8e-6 at 2 us, 1.9e-6 at 1 us; at 0.5 us it is below the 1e-6 bound.
    s.settings.method = SolverMethod::Rk4;
    s.settings.step = 0.5e-6;
    let mut sim = Simulator::from_parts(&s, 0.0, state).unwrap();
    let e0 = sim.model().energy(sim.state());
    assert!(e0 > 0.0);
    let mut worst = 0.0_f64;
    for k in 1..=1000 {
        sim.advance_to(k as f64 * 1e-4).unwrap();
        worst = worst.max((sim.model().energy(sim.state()) - e0).abs() / e0);
    }
    assert!(worst < 1e-6, "relative energy drift {worst:e}");
}

fn state_at_tolerance(s: &Scenario, stop: f64, tol: f64) -> State {
    state_after(s, stop, SolverMethod::Dopri5, tol)
}

/// On the smooth case the error of dopri5 falls in proportion to its tolerance (the controller
/// keeps the local error at the tolerance; the global error follows it).
#[test]
fn dopri5_error_is_proportional_to_its_tolerance() {
    let s = smooth();
    let stop = 0.01;
    let reference = state_at_tolerance(&s, stop, 1e-12);
    let err = |tol| (state_at_tolerance(&s, stop, tol) - reference).norm();
    let (e6, e8) = (err(1e-6), err(1e-8));
    let ratio = e6 / e8;
    assert!(
        (20.0..500.0).contains(&ratio),
        "error ratio {ratio} for a tolerance ratio of 100 ({e6:e} / {e8:e})"
    );
}

/// The first three BPFO harmonics of the housing acceleration of the paper's large outer
/// defect over 0.5 s, sampled at 1e-4 s.
fn bpfo_harmonics(method: SolverMethod, step: f64, tol: f64) -> [f64; 3] {
    let mut s = Scenario::default();
    s.params.defect.kind = DefectKind::Outer;
    s.params.defect.width = 2e-3;
    s.settings.method = method;
    s.settings.step = step;
    s.settings.tolerance = tol;
    let bpfo = DefectFrequencies::at(&s.params.geometry.resolved().unwrap(), s.inputs.speed).bpfo;
    let mut sim = Simulator::new(&s, 0.0).unwrap();
    let (mut t, mut v) = (vec![], vec![]);
    for k in 1..=5000 {
        sim.advance_to(k as f64 * 1e-4).unwrap();
        t.push(sim.time());
        v.push(sim.outputs().housing.vx);
    }
    [1.0, 2.0, 3.0].map(|n| line_amplitude(&t, &v, n * bpfo, 0.1))
}

fn largest_relative_difference(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3)
        .map(|k| (a[k] / b[k] - 1.0).abs())
        .fold(0.0, f64::max)
}

/// Event location: with the defect edges and contact changes stepped onto, the harmonics no
/// longer depend on the step. They change by less than 0.1 % between tolerance 1e-8 and 1e-10
/// (the target; measured 4e-9), and the default tolerance is within 1 % of them.
/// Fixed-step RK4 smears every edge, so its harmonics still move with the step: 6 us and 3 us
/// differ by more than the default dopri5 does from the converged answer.
#[test]
fn located_events_make_the_harmonics_step_independent() {
    let dp = SolverMethod::Dopri5;
    let (h8, h10) = (
        bpfo_harmonics(dp, 6e-6, 1e-8),
        bpfo_harmonics(dp, 6e-6, 1e-10),
    );
    let tight = largest_relative_difference(h8, h10);
    assert!(tight < 1e-3, "tolerance 1e-8 vs 1e-10: {tight:e}");
    let default = bpfo_harmonics(dp, 6e-6, bearing_fmu::sim::DEFAULT_TOLERANCE);
    let default_err = largest_relative_difference(default, h10);
    assert!(default_err < 1e-2, "default tolerance: {default_err:e}");
    let rk = SolverMethod::Rk4;
    let (r6, r3) = (
        bpfo_harmonics(rk, 6e-6, 1e-6),
        bpfo_harmonics(rk, 3e-6, 1e-6),
    );
    let rk_spread = largest_relative_difference(r6, r3);
    assert!(
        rk_spread > default_err,
        "RK4 6 us vs 3 us: {rk_spread:e}; default dopri5 vs converged: {default_err:e}"
    );
}
