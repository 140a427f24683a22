//! Integrators. One file per method behind the shared [`Integrator`] trait: [`Rk4`] (the paper's
//! fixed step) and [`Dopri5`] (an embedded 5(4) pair). The driver [`advance`] takes fixed steps
//! and shortens the last one so that it never passes the requested time; [`events`] drives
//! Dopri5 with error control, stepping exactly onto switches and crossings.

#![forbid(unsafe_code)]

pub mod dopri5;
pub mod events;
pub mod hermite;
pub mod rk4;
#[cfg(test)]
mod test_problems;

pub use dopri5::Dopri5;
pub use events::{advance_events, EventLimits, EventPoint, EventStats, EventSystem, StepEnds};
pub use rk4::Rk4;

use nalgebra::SVector;
use thiserror::Error;

/// A first-order system y' = f(t, y).
pub trait OdeSystem<const N: usize> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;

    /// Called by every method before the stages of a step of size `h` from `(t, y)`: a system may
    /// precompute there what its right-hand side needs at every stage of the step (the bearing:
    /// the cage angle's sine and cosine, which then only rotate from stage to stage). The
    /// right-hand side must give the same values without it.
    #[inline(always)]
    fn begin_step(&self, _t: f64, _y: &SVector<f64, N>, _h: f64) {}
}

/// One step of a one-step method.
pub trait Integrator<const N: usize> {
    /// The state after one step of size `h` from `(t, y)`.
    fn step<S: OdeSystem<N>>(
        &self,
        system: &S,
        t: f64,
        y: &SVector<f64, N>,
        h: f64,
    ) -> SVector<f64, N>;
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    #[error("the solution became non-finite at t = {t} s (state {index} = {value})")]
    NonFinite { t: f64, index: usize, value: f64 },
    #[error("invalid step size {h} s: it must be finite and > 0")]
    InvalidStep { h: f64 },
    #[error("cannot integrate from t = {from} s back to t = {to} s")]
    Backwards { from: f64, to: f64 },
    #[error("t = {t} s is too large for a step of {h} s: t + h rounds back to t")]
    NoProgress { t: f64, h: f64 },
    #[error(
        "the error-controlled step fell below {h} s at t = {t} s without meeting the tolerance"
    )]
    StepTooSmall { t: f64, h: f64 },
}

/// A step shorter than this fraction of `h_max` is merged into the previous one, so rounding in
/// `t` never produces a sliver step.
const SLIVER: f64 = 1e-9;

/// Integrates from `(t, y)` to exactly `t_end` with steps of at most `h_max`; the last step is
/// shortened to land on `t_end`. Returns the number of steps taken.
pub fn advance<const N: usize, S: OdeSystem<N>, I: Integrator<N>>(
    integrator: &I,
    system: &S,
    t: &mut f64,
    y: &mut SVector<f64, N>,
    t_end: f64,
    h_max: f64,
) -> Result<usize, SolverError> {
    advance_with(integrator, system, t, y, t_end, h_max, |_, _| Ok(()))
}

/// [`advance`], calling `after_step(t, y)` after every accepted step: an error from it stops the
/// integration there (`t`, `y` hold that step's end) and is returned. The caller's checks of
/// the physics (a plausibility bound, events to report) run at the solver's resolution without
/// the solver knowing the model.
pub fn advance_with<const N: usize, S, I, E, F>(
    integrator: &I,
    system: &S,
    t: &mut f64,
    y: &mut SVector<f64, N>,
    t_end: f64,
    h_max: f64,
    mut after_step: F,
) -> Result<usize, E>
where
    S: OdeSystem<N>,
    I: Integrator<N>,
    E: From<SolverError>,
    F: FnMut(f64, &SVector<f64, N>) -> Result<(), E>,
{
    if !(h_max.is_finite() && h_max > 0.0) {
        return Err(SolverError::InvalidStep { h: h_max }.into());
    }
    if !t_end.is_finite() || t_end < *t {
        return Err(SolverError::Backwards {
            from: *t,
            to: t_end,
        }
        .into());
    }
    let mut steps = 0;
    while *t < t_end {
        let remaining = t_end - *t;
        let last = remaining <= h_max * (1.0 + SLIVER);
        let h = if last { remaining } else { h_max };
        let next = integrator.step(system, *t, y, h);
        if let Some(index) = next.iter().position(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite {
                t: *t + h,
                index,
                value: next[index],
            }
            .into());
        }
        let t_next = if last { t_end } else { *t + h };
        if t_next <= *t {
            // At large t a step can vanish in rounding; stop instead of looping forever.
            return Err(SolverError::NoProgress { t: *t, h }.into());
        }
        *y = next;
        *t = t_next;
        steps += 1;
        after_step(*t, y)?;
    }
    Ok(steps)
}
