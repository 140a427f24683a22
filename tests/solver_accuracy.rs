//! Accuracy of the RK4 driver on the bearing model: order of convergence and energy.
// Tests set fields one by one on a default: clearer than struct-update syntax here.
#![allow(clippy::field_reassign_with_default)]

mod common;

use bearing_fmu::model::dynamics::{State, XS};
use bearing_fmu::sim::{Scenario, Simulator};

/// A smooth case: a preload keeps every ball in contact (no contact switching) and there is
/// no defect, so the right-hand side is smooth and RK4 must show its order.
fn smooth() -> Scenario {
    let mut s = Scenario::default();
    s.params.geometry.clearance = -40e-6;
    s
}

fn housing_x_at(s: &Scenario, stop: f64, h: f64) -> State {
    let mut s = *s;
    s.settings.step = h;
    let mut sim = Simulator::new(&s, 0.0).unwrap();
    sim.advance_to(stop).unwrap();
    *sim.state()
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
