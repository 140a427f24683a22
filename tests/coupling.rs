//! Coupling modes: a prescribed body follows its inputs (extrapolated linearly over a step), the
//! other is integrated, and the static states agree with the static-equilibrium solver.

// Tests set fields one by one on a default: clearer than struct-update syntax here.
#![allow(clippy::field_reassign_with_default)]

use bearing_fmu::model::{BearingModel, Coupling};
use bearing_fmu::sim::{Scenario, Simulator};

fn settle(s: &Scenario, seconds: f64) -> Simulator {
    let mut sim = Simulator::new(s, 0.0).unwrap();
    let n = (seconds / 1e-3).round() as usize;
    for k in 1..=n {
        sim.advance_to(k as f64 * 1e-3).unwrap();
    }
    sim
}

#[test]
fn prescribed_shaft_pushes_the_housing_to_its_static_position() {
    let mut s = Scenario::default();
    s.params.shaft_coupling = Coupling::Prescribed;
    s.inputs.shaft_motion.x = 30e-6; // beyond the 5 um radial clearance
    s.inputs.shaft_motion.y = -4e-6;
    let sim = settle(&s, 0.5);
    let o = sim.outputs();
    // The shaft is where the inputs put it, with no acceleration of its own.
    assert_eq!(
        (o.shaft.x, o.shaft.y, o.shaft.vx, o.shaft.ax),
        (30e-6, -4e-6, 0.0, 0.0)
    );
    // The housing settled where its pedestal balances the balls.
    let model = BearingModel::new(s.params).unwrap();
    let eq = model
        .static_equilibrium(&s.inputs, o.cage_angle, o.shaft_angle)
        .unwrap();
    assert!(
        (o.housing.x - eq.housing[0]).abs() < 1e-9,
        "{} vs {}",
        o.housing.x,
        eq.housing[0]
    );
    assert!(
        (o.housing.y - eq.housing[1]).abs() < 1e-9,
        "{} vs {}",
        o.housing.y,
        eq.housing[1]
    );
    let kh = s.params.housing.stiffness;
    assert!((o.bearing_force[0] - kh * o.housing.x).abs() < 1e-3 * o.bearing_force[0].abs());
    assert!(
        o.bearing_force[0] > 100.0,
        "the shaft presses on the housing: {}",
        o.bearing_force[0]
    );
}

#[test]
fn prescribed_housing_carries_the_shaft_load() {
    let mut s = Scenario::default();
    s.params.housing_coupling = Coupling::Prescribed;
    // Without rotation the ball set is fixed, so the shaft comes to rest.
    s.inputs.speed = 0.0;
    let sim = settle(&s, 1.0);
    let o = sim.outputs();
    assert_eq!((o.housing.x, o.housing.ax), (0.0, 0.0));
    // The 1000 N on the shaft ends on the (held) housing; the offset is the static one of
    // physics.md for Pd = 10 um: 18.98 um.
    assert!(
        (o.bearing_force[0] - 1000.0).abs() < 1e-3,
        "{}",
        o.bearing_force[0]
    );
    assert!((o.shaft.x - 18.98e-6).abs() < 0.01e-6, "{}", o.shaft.x);
}

#[test]
fn prescribed_motion_is_extrapolated_linearly_over_a_step() {
    let mut s = Scenario::default();
    s.params.shaft_coupling = Coupling::Prescribed;
    s.params.housing_coupling = Coupling::Prescribed;
    s.inputs.shaft_motion.x = 2e-6;
    s.inputs.shaft_motion.vx = 1e-3;
    s.inputs.housing_motion.vy = -2e-3;
    let mut sim = Simulator::new(&s, 0.0).unwrap();
    sim.advance_to(1e-3).unwrap();
    let o = sim.outputs();
    assert!((o.shaft.x - (2e-6 + 1e-6)).abs() < 1e-18, "{}", o.shaft.x);
    assert!((o.housing.y + 2e-6).abs() < 1e-18, "{}", o.housing.y);
    // New inputs at the next communication point replace the extrapolation.
    let mut u = *sim.inputs();
    u.shaft_motion.x = 5e-6;
    u.shaft_motion.vx = 0.0;
    sim.set_inputs(u).unwrap();
    let held = sim.outputs().shaft.x;
    assert!(
        (held - 3e-6).abs() < 1e-18,
        "held until the host gives the motion: {held}"
    );
    sim.prescribe(true, false);
    assert_eq!(sim.outputs().shaft.x, 5e-6);
    assert!(
        (sim.outputs().housing.y + 2e-6).abs() < 1e-18,
        "the housing was not given new motion"
    );
    sim.advance_to(2e-3).unwrap();
    assert_eq!(sim.outputs().shaft.x, 5e-6);
}
