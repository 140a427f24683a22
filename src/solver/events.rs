//! The event-located, error-controlled driver: Dormand-Prince 5(4) steps whose size the local
//! error estimate controls, stopping exactly on the instants where the right-hand side is not
//! smooth, so that no step straddles one.
//!
//! Two kinds of instants, as the system reports them ([`EventSystem`]):
//! - *switches*, where a discrete mode changes by a law known in advance (a ball reaching a
//!   defect-zone edge at a known angle rate): the step is shortened to end there and the mode
//!   flips. Inside a step the right-hand side uses the mode frozen, never a condition, so a
//!   jump is never sampled on the wrong side;
//! - *crossings*, where a state-event function crosses zero (a ball's deflection: contact onset
//!   and loss, a kink of K max(delta, 0)^1.5): found after a trial step from the cubic Hermite
//!   interpolant of the function's end values and slopes, and the step is retaken to end there.
//!
//! The step sequence depends only on the point it starts from, never on where the caller wants
//! to stop: [`advance_events`] with `land = false` takes the steps that end no later than
//! `t_end` and leaves the rest for the next call, so a host's communication points do not
//! change the solution (a copy lands on `t_end` for the output: `land = true`).

use super::dopri5::{Dense, Dopri5};
use super::hermite;
use super::SolverError;
use nalgebra::SVector;

/// A system with discrete modes and the instants where they change.
pub trait EventSystem<const N: usize> {
    type Mode: Copy + PartialEq + std::fmt::Debug;

    /// dy/dt with the mode held.
    fn rhs_in(&self, mode: Self::Mode, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;

    /// As [`super::OdeSystem::begin_step`]: called before the stages of every trial step.
    #[inline(always)]
    fn begin_step(&self, _t: f64, _y: &SVector<f64, N>, _h: f64) {}

    /// The next switch after `t` (at most `horizon` later): its time and the mode after it.
    fn next_switch(
        &self,
        mode: Self::Mode,
        t: f64,
        y: &SVector<f64, N>,
        horizon: f64,
    ) -> Option<(f64, Self::Mode)>;

    /// The first crossing inside a step, from its ends; None if there is none.
    fn first_crossing(&self, mode: Self::Mode, step: &StepEnds<'_, N>) -> Option<f64>;

    /// The local error of a step in units of the tolerance (accepted if <= 1).
    fn error_norm(
        &self,
        y0: &SVector<f64, N>,
        y1: &SVector<f64, N>,
        error: &SVector<f64, N>,
    ) -> f64;
}

/// A trial step's two ends: time, state and slope.
pub struct StepEnds<'a, const N: usize> {
    pub t0: f64,
    pub y0: &'a SVector<f64, N>,
    pub f0: &'a SVector<f64, N>,
    pub t1: f64,
    pub y1: &'a SVector<f64, N>,
    pub f1: &'a SVector<f64, N>,
}

impl<const N: usize> StepEnds<'_, N> {
    /// The first root in (t0, t1) of a function with these end values and slopes
    /// ([`hermite::first_root`]), as a time.
    pub fn root(&self, v0: f64, s0: f64, v1: f64, s1: f64) -> Option<f64> {
        hermite::first_root(v0, s0, v1, s1, self.t1 - self.t0).map(|tau| self.t0 + tau)
    }
}

/// Where the driver stands: everything the next step depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventPoint<const N: usize, M> {
    pub t: f64,
    pub y: SVector<f64, N>,
    /// f(t, y) in `mode` (the first stage of the next step).
    pub f: SVector<f64, N>,
    pub mode: M,
    /// The step the controller proposes next, s.
    pub h: f64,
    /// The previous accepted step's error norm (the controller's memory), > 0.
    pub err_prev: f64,
}

/// Limits of the driver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventLimits {
    pub h_max: f64,
    pub h_min: f64,
}

/// What an advance did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EventStats {
    pub accepted: usize,
    pub rejected: usize,
    /// Steps retaken to end on a crossing.
    pub retaken: usize,
    pub switches: usize,
}

/// A crossing closer than this fraction of the step to either end is taken as being at that
/// end: the part of the step it straddles is too short to matter, and it stops the driver from
/// chasing the same root in ever shorter steps.
const CROSSING_MARGIN: f64 = 1e-3;
/// At most this many retakes of one step to land on crossings.
const MAX_RETAKES: usize = 4;
/// Step-size controller (Hairer & Wanner's PI controller for DOPRI5: alpha = 0.2 - 0.75 beta).
const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
const ALPHA: f64 = 0.2 - 0.75 * BETA;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 5.0;
/// Steps shorter than this fraction of h_max at t_end are merged (as in [`super::advance`]).
const SLIVER: f64 = 1e-9;

/// Advances `point` towards `t_end`. With `land` it ends exactly on `t_end`; without, it takes
/// only the steps the controller would take anyway that end no later than `t_end` (plus those
/// cut short by a switch or crossing), so the trajectory is the same whatever `t_end` is.
/// `after_step(t, y)` runs after every accepted step; its error stops the advance.
pub fn advance_events<const N: usize, S, E, F>(
    system: &S,
    point: &mut EventPoint<N, S::Mode>,
    t_end: f64,
    land: bool,
    limits: EventLimits,
    mut after_step: F,
) -> Result<EventStats, E>
where
    S: EventSystem<N>,
    E: From<SolverError>,
    F: FnMut(f64, &SVector<f64, N>) -> Result<(), E>,
{
    let mut stats = EventStats::default();
    if !t_end.is_finite() || t_end < point.t {
        return Err(SolverError::Backwards {
            from: point.t,
            to: t_end,
        }
        .into());
    }
    let sliver = SLIVER * limits.h_max;
    while point.t < t_end {
        // When the last step would reach beyond t_end only by a sliver, it lands on t_end.
        let remaining = t_end - point.t;
        let proposal = point.h.min(limits.h_max);
        let reaches_end = proposal >= remaining - sliver;
        if reaches_end && !land {
            break;
        }
        let end = reaches_end.then_some(t_end);
        if accept_step(system, point, end, limits, &mut stats)?.is_some() {
            after_step(point.t, &point.y)?;
        }
    }
    Ok(stats)
}

/// The next step of the trajectory from `point`, as [`advance_events`] would take it with no
/// end in sight, and its continuous extension: how a caller that needs the solution inside
/// that step (a communication point) gets it without a step of its own. `point` is not
/// changed; the step is returned as the point after it.
pub fn next_step<const N: usize, S, E>(
    system: &S,
    point: &EventPoint<N, S::Mode>,
    limits: EventLimits,
) -> Result<(EventPoint<N, S::Mode>, Dense<N>, EventStats), E>
where
    S: EventSystem<N>,
    E: From<SolverError>,
{
    let mut stats = EventStats::default();
    let mut next = *point;
    loop {
        if let Some(dense) = accept_step(system, &mut next, None, limits, &mut stats)? {
            return Ok((next, dense, stats));
        }
    }
}

/// One accepted step from `point` (or a switch at `point.t` itself, which returns None): of
/// the proposed size, or landing on `end` when given, shortened by a switch, a rejection or a
/// crossing. Updates `point` and returns the step's continuous extension.
fn accept_step<const N: usize, S, E>(
    system: &S,
    point: &mut EventPoint<N, S::Mode>,
    end: Option<f64>,
    limits: EventLimits,
    stats: &mut EventStats,
) -> Result<Option<Dense<N>>, E>
where
    S: EventSystem<N>,
    E: From<SolverError>,
{
    let sliver = SLIVER * limits.h_max;
    let proposal = point.h.min(limits.h_max);
    let mut h = match end {
        Some(t_end) => t_end - point.t,
        None => proposal,
    };
    // A switch inside the step shortens it.
    let mut switch = system
        .next_switch(point.mode, point.t, &point.y, h)
        .filter(|&(ts, _)| ts - point.t <= h);
    if let Some((ts, mode)) = switch {
        if ts - point.t <= sliver.min(1e-15 * point.t.abs().max(1.0)) {
            // Already there (within rounding): flip without stepping.
            point.mode = mode;
            point.f = system.rhs_in(mode, point.t, &point.y);
            stats.switches += 1;
            return Ok(None);
        }
        h = ts - point.t;
    }
    // `cut`: the step was shortened for an end, a switch or a crossing, so its error says
    // nothing about the step the controller should propose.
    let mut cut = h < proposal;
    let mut rejected = false;
    let mut retakes = 0;
    loop {
        system.begin_step(point.t, &point.y, h);
        let trial = Dopri5::step_with_error(
            |t, y| system.rhs_in(point.mode, t, y),
            point.t,
            &point.y,
            &point.f,
            h,
        );
        let finite = trial.y.iter().all(|v| v.is_finite());
        let err = if finite {
            system.error_norm(&point.y, &trial.y, &trial.error)
        } else {
            f64::INFINITY
        };
        // A NaN error (a non-finite trial) is a rejection too.
        let accepted = err <= 1.0;
        if !accepted {
            stats.rejected += 1;
            rejected = true;
            let fac = if err.is_finite() {
                (SAFETY * err.powf(-ALPHA)).max(FAC_MIN)
            } else {
                FAC_MIN
            };
            h *= fac.min(1.0);
            switch = None;
            if h < limits.h_min {
                return Err(if finite {
                    SolverError::StepTooSmall { t: point.t, h }
                } else {
                    let index = trial.y.iter().position(|v| !v.is_finite()).unwrap_or(0);
                    SolverError::NonFinite {
                        t: point.t + h,
                        index,
                        value: trial.y[index],
                    }
                }
                .into());
            }
            continue;
        }
        let t1 = point.t + h;
        let ends = StepEnds {
            t0: point.t,
            y0: &point.y,
            f0: &point.f,
            t1,
            y1: &trial.y,
            f1: &trial.f,
        };
        if retakes < MAX_RETAKES {
            if let Some(tc) = system.first_crossing(point.mode, &ends) {
                let margin = CROSSING_MARGIN * h;
                if tc - point.t > margin && t1 - tc > margin {
                    h = tc - point.t;
                    switch = None;
                    cut = true;
                    retakes += 1;
                    stats.retaken += 1;
                    continue;
                }
            }
        }
        // Accepted. It ends on `end` only if it was not shortened (by a rejection, a switch or
        // a crossing) on the way.
        let t_next = match (switch, end) {
            (Some((ts, _)), _) => ts,
            (None, Some(t_end)) if (t_end - t1).abs() <= sliver => t_end,
            _ => t1,
        };
        if t_next <= point.t {
            return Err(SolverError::NoProgress { t: point.t, h }.into());
        }
        let dense = Dense::new(point.t, &point.y, &point.f, h, &trial);
        let err_used = err.max(1e-10);
        if !cut {
            let fac = SAFETY * err_used.powf(-ALPHA) * point.err_prev.powf(BETA);
            // After a rejection the step does not grow at once (Hairer & Wanner).
            let fac_max = if rejected { 1.0 } else { FAC_MAX };
            point.h = h * fac.clamp(FAC_MIN, fac_max);
            point.err_prev = err_used;
        } else if rejected {
            point.h = h;
        }
        point.t = t_next;
        point.y = trial.y;
        point.f = trial.f;
        if let Some((_, mode)) = switch {
            point.mode = mode;
            point.f = system.rhs_in(mode, point.t, &point.y);
            stats.switches += 1;
        }
        stats.accepted += 1;
        return Ok(Some(dense));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type V2 = SVector<f64, 2>;

    /// x' = v, v' = -x + u with u = +1 or -1 by mode; the mode flips when t passes each
    /// multiple of `period` (a switch known in advance), and nothing crosses.
    struct Forced {
        period: f64,
        tol: f64,
    }

    impl EventSystem<2> for Forced {
        type Mode = bool;
        fn rhs_in(&self, mode: bool, _t: f64, y: &V2) -> V2 {
            V2::new(y[1], -y[0] + if mode { 1.0 } else { -1.0 })
        }
        fn next_switch(&self, mode: bool, t: f64, _y: &V2, _h: f64) -> Option<(f64, bool)> {
            let k = (t / self.period + 1e-12).floor() + 1.0;
            Some((k * self.period, !mode))
        }
        fn first_crossing(&self, _mode: bool, _s: &StepEnds<'_, 2>) -> Option<f64> {
            None
        }
        fn error_norm(&self, _y0: &V2, _y1: &V2, e: &V2) -> f64 {
            e.norm() / self.tol
        }
    }

    /// The exact solution of [`Forced`] from (1, 0) at t with mode true first: piecewise
    /// x = u + (x_k - u) cos + v_k sin.
    fn forced_exact(period: f64, t_end: f64) -> V2 {
        let (mut x, mut v, mut u, mut t) = (1.0_f64, 0.0_f64, 1.0_f64, 0.0_f64);
        while t < t_end - 1e-15 {
            let dt = period.min(t_end - t);
            let (s, c) = dt.sin_cos();
            (x, v) = (u + (x - u) * c + v * s, -(x - u) * s + v * c);
            t += dt;
            u = -u;
        }
        V2::new(x, v)
    }

    fn start(system: &Forced) -> EventPoint<2, bool> {
        let y = V2::new(1.0, 0.0);
        EventPoint {
            t: 0.0,
            y,
            f: system.rhs_in(true, 0.0, &y),
            mode: true,
            h: 1e-3,
            err_prev: 1e-4,
        }
    }

    const LIMITS: EventLimits = EventLimits {
        h_max: 0.5,
        h_min: 1e-14,
    };

    #[test]
    fn steps_onto_switches_and_meets_the_tolerance() {
        for tol in [1e-6, 1e-9] {
            let system = Forced { period: 0.37, tol };
            let mut p = start(&system);
            let stats = advance_events::<2, _, SolverError, _>(
                &system,
                &mut p,
                3.0,
                true,
                LIMITS,
                |_, _| Ok(()),
            )
            .unwrap();
            assert_eq!(p.t, 3.0);
            assert_eq!(stats.switches, 8, "{stats:?}");
            let err = (p.y - forced_exact(0.37, 3.0)).norm();
            // Global error a small multiple of the tolerance (jumps located exactly).
            assert!(err < 20.0 * tol, "tol {tol}: error {err:e}");
        }
    }

    /// A landing step that the error test rejects and shortens must not be taken as having
    /// reached the end (the state would be that of an earlier time).
    #[test]
    fn a_rejected_landing_step_does_not_claim_the_end() {
        let system = Forced {
            period: 10.0,
            tol: 1e-10,
        };
        let mut p = start(&system);
        // From rest at x = 0 under u = 1: x = 1 - cos t.
        p.y = V2::new(0.0, 0.0);
        p.f = system.rhs_in(true, 0.0, &p.y);
        // An absurdly optimistic proposal: the first landing try is rejected.
        p.h = 0.5;
        let stats =
            advance_events::<2, _, SolverError, _>(&system, &mut p, 0.4, true, LIMITS, |_, _| {
                Ok(())
            })
            .unwrap();
        assert!(stats.rejected >= 1, "{stats:?}");
        assert_eq!(p.t, 0.4);
        let err = (p.y - V2::new(1.0 - 0.4_f64.cos(), 0.4_f64.sin())).norm();
        assert!(err < 1e-8, "error {err:e}");
    }

    #[test]
    fn the_trajectory_does_not_depend_on_where_the_caller_stops() {
        let system = Forced {
            period: 0.37,
            tol: 1e-8,
        };
        // One call to 2.0 (not landing) against many calls at 0.013 s spacing.
        let mut a = start(&system);
        advance_events::<2, _, SolverError, _>(&system, &mut a, 2.0, false, LIMITS, |_, _| Ok(()))
            .unwrap();
        let mut b = start(&system);
        let mut t = 0.0;
        while t < 2.0 {
            t = (t + 0.013_f64).min(2.0);
            advance_events::<2, _, SolverError, _>(
                &system,
                &mut b,
                t,
                false,
                LIMITS,
                |_, _| Ok(()),
            )
            .unwrap();
            // A landed copy for the output does not disturb the trajectory.
            let mut probe = b;
            advance_events::<2, _, SolverError, _>(&system, &mut probe, t, true, LIMITS, |_, _| {
                Ok(())
            })
            .unwrap();
            assert_eq!(probe.t, t);
        }
        assert_eq!(a, b);
        assert!(a.t <= 2.0 && a.t > 1.5);
    }

    /// x' = -1 from x = 1 with a crossing function x - 0.25: the driver must end a step on
    /// t = 0.75.
    struct Falling;
    impl EventSystem<1> for Falling {
        type Mode = ();
        fn rhs_in(&self, _m: (), t: f64, _y: &SVector<f64, 1>) -> SVector<f64, 1> {
            SVector::<f64, 1>::new(-1.0 - 0.1 * t)
        }
        fn next_switch(&self, _m: (), _t: f64, _y: &SVector<f64, 1>, _h: f64) -> Option<(f64, ())> {
            None
        }
        fn first_crossing(&self, _m: (), s: &StepEnds<'_, 1>) -> Option<f64> {
            s.root(s.y0[0] - 0.25, s.f0[0], s.y1[0] - 0.25, s.f1[0])
        }
        fn error_norm(
            &self,
            _a: &SVector<f64, 1>,
            _b: &SVector<f64, 1>,
            e: &SVector<f64, 1>,
        ) -> f64 {
            e.norm() / 1e-8
        }
    }

    #[test]
    fn lands_on_a_crossing() {
        let y = SVector::<f64, 1>::new(1.0);
        let mut p = EventPoint {
            t: 0.0,
            y,
            f: Falling.rhs_in((), 0.0, &y),
            mode: (),
            h: 0.4,
            err_prev: 1e-4,
        };
        let mut ends = vec![];
        let stats =
            advance_events::<1, _, SolverError, _>(&Falling, &mut p, 1.0, true, LIMITS, |t, y| {
                ends.push((t, y[0]));
                Ok(())
            })
            .unwrap();
        assert!(stats.retaken >= 1, "{stats:?}");
        // x(t) = 1 - t - 0.05 t^2 = 0.25 at t = 0.72800...
        let t_star = (-1.0 + (1.0_f64 + 4.0 * 0.05 * 0.75).sqrt()) / (2.0 * 0.05);
        assert!(
            ends.iter()
                .any(|&(t, x)| (t - t_star).abs() < 1e-9 && (x - 0.25).abs() < 1e-9),
            "{ends:?}"
        );
    }
}
