//! The Hertz load-deflection constant K of eq. (1), from the race and ball geometry by Harris's
//! procedure (Rolling Bearing Analysis, 4th ed., ch. 6), eqs. (2)-(3) of the paper.
//!
//! The paper reads the dimensionless deflection delta* from Harris's Table 6.1; here it comes
//! from the exact complete elliptic integrals: solve the curvature difference
//! `F(rho) = ((k^2+1) E(e) - 2 K(e)) / ((k^2-1) E(e))`, `e^2 = 1 - 1/k^2`, for the ellipticity k,
//! then `delta* = (2 K(e)/pi) (pi / (2 k^2 E(e)))^(1/3)`.

use super::elliptic::complete_elliptic;
use super::error::ModelError;
use super::geometry::{Geometry, Material};
use std::f64::consts::PI;

/// The contact of the balls with one race.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RaceContact {
    /// Curvature sum sum(rho), 1/m.
    pub curvature_sum: f64,
    /// Curvature difference F(rho).
    pub curvature_difference: f64,
    /// Ellipticity k = a/b of the contact ellipse.
    pub ellipticity: f64,
    /// Dimensionless deflection delta*.
    pub delta_star: f64,
    /// Load-deflection constant of this contact, N/m^1.5 (eq. 2).
    pub stiffness: f64,
}

/// Inner and outer contacts and the constant K of the ball between both races (eq. 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzConstants {
    pub inner: RaceContact,
    pub outer: RaceContact,
    /// K of eq. (3), N/m^1.5.
    pub combined: f64,
}

/// Harris's procedure for both races of a deep-groove bearing (contact angle 0).
pub fn hertz_constants(
    geometry: &Geometry,
    material: &Material,
) -> Result<HertzConstants, ModelError> {
    let d = geometry.ball_diameter;
    let gamma = geometry.gamma();
    let e_reduced = material.reduced_modulus();
    // Inner race: convex in the rolling direction (+), conforming groove (-1/f).
    let groove_i = 1.0 / geometry.inner_conformity;
    let race_i = 2.0 * gamma / (1.0 - gamma);
    let sum_i = (4.0 - groove_i + race_i) / d;
    let f_i = (groove_i + race_i) / (d * sum_i);
    // Outer race: concave in the rolling direction (-).
    let groove_o = 1.0 / geometry.outer_conformity;
    let race_o = 2.0 * gamma / (1.0 + gamma);
    let sum_o = (4.0 - groove_o - race_o) / d;
    let f_o = (groove_o - race_o) / (d * sum_o);
    let inner = race_contact("inner", sum_i, f_i, e_reduced)?;
    let outer = race_contact("outer", sum_o, f_o, e_reduced)?;
    // eq. (3): the deflections of the two contacts add, delta = (Q/K_i)^(2/3) + (Q/K_o)^(2/3).
    let combined = (inner.stiffness.powf(-2.0 / 3.0) + outer.stiffness.powf(-2.0 / 3.0)).powf(-1.5);
    Ok(HertzConstants {
        inner,
        outer,
        combined,
    })
}

fn race_contact(
    race: &'static str,
    curvature_sum: f64,
    f_rho: f64,
    e_reduced: f64,
) -> Result<RaceContact, ModelError> {
    if !(curvature_sum > 0.0 && f_rho > 0.0 && f_rho < 1.0) {
        return Err(ModelError::Ellipticity { race, f_rho });
    }
    let k = solve_ellipticity(f_rho).ok_or(ModelError::Ellipticity { race, f_rho })?;
    let (kk, ee) = complete_elliptic(1.0 - 1.0 / (k * k));
    let delta_star = (2.0 * kk / PI) * (PI / (2.0 * k * k * ee)).cbrt();
    // eq. (2)
    let stiffness =
        2.0 * 2f64.sqrt() * e_reduced / (3.0 * curvature_sum.sqrt()) * delta_star.powf(-1.5);
    Ok(RaceContact {
        curvature_sum,
        curvature_difference: f_rho,
        ellipticity: k,
        delta_star,
        stiffness,
    })
}

/// F(rho) as a function of the ellipticity k > 1.
fn curvature_difference(k: f64) -> f64 {
    let (kk, ee) = complete_elliptic(1.0 - 1.0 / (k * k));
    ((k * k + 1.0) * ee - 2.0 * kk) / ((k * k - 1.0) * ee)
}

/// Solves F(rho) = target for k by bisection on ln k: F rises monotonically from 0 (k -> 1) to
/// 1 (k -> infinity), so bisection cannot miss; 200 halvings of [ln 1, ln 1e6] reach the last bit.
fn solve_ellipticity(target: f64) -> Option<f64> {
    let (mut lo, mut hi) = (1e-9_f64, 1e6_f64.ln());
    if curvature_difference(hi.exp()) < target {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if curvature_difference(mid.exp()) < target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    Some((0.5 * (lo + hi)).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn defaults_match_the_spec_figures() {
        let h = hertz_constants(&Geometry::default(), &Material::default()).unwrap();
        assert!(
            rel(h.inner.curvature_sum, 272.4) < 5e-4,
            "{}",
            h.inner.curvature_sum
        );
        assert!(
            rel(h.outer.curvature_sum, 183.6) < 5e-4,
            "{}",
            h.outer.curvature_sum
        );
        assert!(
            rel(h.inner.curvature_difference, 0.9404) < 1e-4,
            "{}",
            h.inner.curvature_difference
        );
        assert!(
            rel(h.outer.curvature_difference, 0.9116) < 1e-4,
            "{}",
            h.outer.curvature_difference
        );
        assert!(
            rel(h.inner.delta_star, 0.6021) < 5e-4,
            "{}",
            h.inner.delta_star
        );
        assert!(
            rel(h.outer.delta_star, 0.6608) < 5e-4,
            "{}",
            h.outer.delta_star
        );
        assert!(
            rel(h.inner.stiffness, 2.822e10) < 5e-3,
            "{}",
            h.inner.stiffness
        );
        assert!(
            rel(h.outer.stiffness, 2.989e10) < 5e-3,
            "{}",
            h.outer.stiffness
        );
        assert!(rel(h.combined, 1.027e10) < 5e-3, "{}", h.combined);
    }

    #[test]
    fn ellipticity_solves_its_equation() {
        for &f in &[0.5, 0.9116, 0.9404, 0.99] {
            let k = solve_ellipticity(f).unwrap();
            assert!(
                (curvature_difference(k) - f).abs() < 1e-12,
                "F = {f}, k = {k}"
            );
        }
    }

    #[test]
    fn k_scales_with_the_reduced_modulus() {
        let g = Geometry::default();
        let base = hertz_constants(&g, &Material::default()).unwrap().combined;
        let m = Material {
            youngs_modulus: 105e9,
            poisson_ratio: 0.25,
        };
        let scaled = hertz_constants(&g, &m).unwrap().combined;
        let expected = base * m.reduced_modulus() / Material::default().reduced_modulus();
        assert!(rel(scaled, expected) < 1e-12, "{scaled} vs {expected}");
    }
}
