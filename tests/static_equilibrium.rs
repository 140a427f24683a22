//! Static equilibrium against the figures of physics.md (k_s = 0, a ball at phi = 0, F = 1000 N
//! along +X), and the Stribeck check.
// Tests set fields one by one on a default: clearer than struct-update syntax here.
#![allow(clippy::field_reassign_with_default)]

use bearing_fmu::model::{BearingModel, BearingParams, Coupling, EquilibriumError, Inputs};

struct Loaded {
    offset: f64,
    top_ball: f64,
    n_loaded: usize,
}

fn solve(clearance: f64) -> Loaded {
    let mut params = BearingParams::default();
    params.geometry.clearance = clearance;
    params.shaft.stiffness = 0.0;
    params.cage_phase = 0.0;
    let model = BearingModel::new(params).unwrap();
    let eq = model
        .static_equilibrium(&Inputs::default(), 0.0, 0.0)
        .unwrap();
    let (dx, dy) = (eq.shaft[0] - eq.housing[0], eq.shaft[1] - eq.housing[1]);
    // The housing carries the whole load on its pedestal.
    assert!((eq.housing[0] - 1000.0 / params.housing.stiffness).abs() < 1e-15);
    let mut top = 0.0_f64;
    let mut n = 0;
    let f = model.contact_with(dx, dy, 0.0, 0.0, |b| {
        top = top.max(b.load);
        n += usize::from(b.load > 0.0);
    });
    // The balls balance the load.
    assert!((f.fx - 1000.0).abs() < 1e-6 && f.fy.abs() < 1e-6, "{f:?}");
    assert!(dy.abs() < 1e-12, "symmetric load: dy = {dy}");
    Loaded {
        offset: dx.hypot(dy),
        top_ball: top,
        n_loaded: n,
    }
}

#[test]
fn zero_clearance() {
    let r = solve(0.0);
    assert!((r.offset - 13.11e-6).abs() < 0.01e-6, "{}", r.offset);
    assert!((r.top_ball - 487.0).abs() < 1.0, "{}", r.top_ball);
    assert_eq!(r.n_loaded, 5);
    // Stribeck: Q_max ~ 4.37 F / Nb for zero clearance.
    assert!((r.top_ball - 4.37 * 1000.0 / 9.0).abs() < 2.0);
}

#[test]
fn ten_micron_clearance() {
    let r = solve(10e-6);
    assert!((r.offset - 18.98e-6).abs() < 0.01e-6, "{}", r.offset);
    assert!((r.top_ball - 537.0).abs() < 1.0, "{}", r.top_ball);
    assert_eq!(r.n_loaded, 3);
}

#[test]
fn sixty_micron_clearance() {
    let r = solve(60e-6);
    assert!((r.offset - 47.45e-6).abs() < 0.01e-6, "{}", r.offset);
    assert!((r.top_ball - 748.0).abs() < 1.0, "{}", r.top_ball);
    assert_eq!(r.n_loaded, 3);
}

#[test]
fn load_in_any_direction_and_with_shaft_support() {
    let mut params = BearingParams::default();
    params.shaft.stiffness = 7.42e7; // Sawalhi & Randall's shaft support
    let model = BearingModel::new(params).unwrap();
    let mut u = Inputs::default();
    u.shaft_load = [300.0, -800.0];
    u.housing_load = [50.0, 20.0];
    let eq = model.static_equilibrium(&u, 0.3, 1.0).unwrap();
    let f = model.contact_force(
        eq.shaft[0] - eq.housing[0],
        eq.shaft[1] - eq.housing[1],
        0.3,
        1.0,
    );
    let p = &params;
    // Residuals of all four static equations.
    assert!((u.shaft_load[0] - p.shaft.stiffness * eq.shaft[0] - f.fx).abs() < 1e-6);
    assert!((u.shaft_load[1] - p.shaft.stiffness * eq.shaft[1] - f.fy).abs() < 1e-6);
    assert!((u.housing_load[0] - p.housing.stiffness * eq.housing[0] + f.fx).abs() < 1e-6);
    assert!((u.housing_load[1] - p.housing.stiffness * eq.housing[1] + f.fy).abs() < 1e-6);
}

#[test]
fn prescribed_housing_and_floating_system() {
    let mut params = BearingParams::default();
    params.housing_coupling = Coupling::Prescribed;
    let model = BearingModel::new(params).unwrap();
    let mut u = Inputs::default();
    u.housing_motion.x = 5e-6;
    let eq = model.static_equilibrium(&u, 0.0, 0.0).unwrap();
    assert_eq!(eq.housing, [5e-6, 0.0]);
    assert!((eq.shaft[0] - eq.housing[0] - 18.98e-6).abs() < 0.01e-6);

    let mut params = BearingParams::default();
    params.housing.stiffness = 0.0;
    let model = BearingModel::new(params).unwrap();
    let err = model
        .static_equilibrium(&Inputs::default(), 0.0, 0.0)
        .unwrap_err();
    assert!(matches!(err, EquilibriumError::Unsupported { .. }), "{err}");
}
