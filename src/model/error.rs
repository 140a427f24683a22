//! Typed errors of the physics core. Every variant names the parameter it is about, by the same
//! structured name the FMU and the CLI use (`bearing.D`, `shaft.m`, ...).

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    #[error("{field} = {value} is not a finite number")]
    NotFinite { field: &'static str, value: f64 },

    #[error("{field} = {value} is out of range: {requirement}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        requirement: &'static str,
    },

    #[error("{field} = {value} is inconsistent with the rest of the geometry: {requirement} (expected {expected})")]
    InconsistentGeometry {
        field: &'static str,
        value: f64,
        expected: f64,
        requirement: &'static str,
    },

    #[error("the Hertz ellipticity could not be solved for curvature difference F(rho) = {f_rho} ({race} race)")]
    Ellipticity { race: &'static str, f_rho: f64 },
}

/// Errors of the static-equilibrium solver.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EquilibriumError {
    #[error("no static equilibrium: shaft.k and housing.k are both 0, so the net load ({fx} N, {fy} N) has nothing to react against")]
    Unsupported { fx: f64, fy: f64 },

    #[error(
        "static equilibrium did not converge after {iterations} iterations (residual {residual} N)"
    )]
    NoConvergence { iterations: usize, residual: f64 },
}

/// Checks that a value is finite and inside `[min, max]`.
pub(crate) fn check_range(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
    requirement: &'static str,
) -> Result<f64, ModelError> {
    if !value.is_finite() {
        return Err(ModelError::NotFinite { field, value });
    }
    if value < min || value > max {
        return Err(ModelError::OutOfRange {
            field,
            value,
            requirement,
        });
    }
    Ok(value)
}

/// Checks that a value is finite and strictly positive.
pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<f64, ModelError> {
    if !value.is_finite() {
        return Err(ModelError::NotFinite { field, value });
    }
    if value <= 0.0 {
        return Err(ModelError::OutOfRange {
            field,
            value,
            requirement: "must be > 0",
        });
    }
    Ok(value)
}

/// Checks that a value is finite and not negative.
pub(crate) fn check_non_negative(field: &'static str, value: f64) -> Result<f64, ModelError> {
    check_range(field, value, 0.0, f64::INFINITY, "must be >= 0")
}
