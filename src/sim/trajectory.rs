//! The solver's own trajectory, kept apart from the communication points, so that the answer
//! does not depend on the step a host chooses.
//!
//! The solver steps on from a [`SolverPoint`] at or before the current communication point,
//! taking exactly the steps it would take in one long run: RK4 on the fixed grid
//! origin + k h, the event-located solver with the step sequence its controller chooses. A step
//! that would end after the next communication point is not taken; the outputs there come from
//! a copy that steps from the last point onto it (one short RK4 step, or the event-located
//! solver landing on it). When the inputs change at a communication point (a new speed or load,
//! prescribed motion) the trajectory restarts there: that change is the host's to make.

use super::system::{HeldInputs, Solved, JX, MX, N_SOLVED};
use super::{SimSettings, SolverMethod};
use crate::model::dynamics::{State, N_STATES};
use crate::solver::{
    advance_events, EventLimits, EventPoint, EventSystem, Integrator, Rk4, SolverError,
};

/// The largest step of the event-located solver, s: well below the period of the contact
/// resonance (about 0.6 ms for the 6206 under 1000 N), so that the contact crossings of a
/// ball that grazes the race inside one step are not stepped over.
pub const DOPRI5_MAX_STEP: f64 = 2e-4;
/// Its smallest step before it gives up, s.
pub const DOPRI5_MIN_STEP: f64 = 1e-14;
/// Its first step, s (the controller grows it by up to 5x a step).
pub const DOPRI5_FIRST_STEP: f64 = 1e-6;

/// A fixed step whose end is within this fraction of a step of the communication point ends
/// on it (rounding of k h against the host's time).
const SLIVER: f64 = 1e-9;

/// Where the solver's trajectory stands, at or before the communication point. Part of the
/// FMU state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverPoint {
    pub time: f64,
    pub state: State,
    /// RK4: the grid's origin; the point is at origin + index x step.
    pub origin: f64,
    pub index: u64,
    /// Event-located: which balls are inside the defect zone (bit i = ball i), the step the
    /// controller proposes and its memory (the last accepted error norm).
    pub zones: u64,
    pub proposed_step: f64,
    pub last_error: f64,
    /// The ball-force integrals from `time` to the communication point: J (x, y), and M about
    /// the communication point (x, y). The next interval's integrals start at `time` and
    /// subtract them.
    pub carry: [f64; 4],
}

impl SolverPoint {
    /// A trajectory that starts afresh at `(time, state)`, keeping the zone membership and the
    /// controller's proposal of `previous`.
    pub fn restart(time: f64, state: State, zones: u64, previous: Option<&SolverPoint>) -> Self {
        Self {
            time,
            state,
            origin: time,
            index: 0,
            zones,
            proposed_step: previous.map_or(DOPRI5_FIRST_STEP, |p| p.proposed_step),
            last_error: previous.map_or(1e-4, |p| p.last_error),
            carry: [0.0; 4],
        }
    }

    /// Checks a restored point: finite, not after `now`, a positive step.
    pub fn check(&self, now: f64) -> Result<(), String> {
        let finite = self.time.is_finite()
            && self.state.iter().all(|v| v.is_finite())
            && self.origin.is_finite()
            && self.carry.iter().all(|v| v.is_finite());
        if !finite {
            return Err("a non-finite value".into());
        }
        if self.time > now + 1e-9 * now.abs().max(1.0) || self.origin > self.time {
            return Err(format!(
                "solver time {} s after the communication point {now} s (or origin {} s after it)",
                self.time, self.origin
            ));
        }
        if !(self.proposed_step > 0.0 && self.proposed_step.is_finite())
            || !(self.last_error > 0.0 && self.last_error.is_finite())
        {
            return Err(format!(
                "step {} s, error memory {}",
                self.proposed_step, self.last_error
            ));
        }
        Ok(())
    }
}

/// What integrating one communication interval gives.
pub(super) struct Interval {
    /// The trajectory's new point (at or before `t_end`).
    pub point: SolverPoint,
    /// The solution at `t_end` (the model's states and the interval's force integrals, J and M
    /// about the interval's start).
    pub end: Solved,
    /// Solver steps taken, the copy's included.
    pub steps: usize,
}

fn solved_from(state: &State) -> Solved {
    let mut y = Solved::zeros();
    y.fixed_rows_mut::<N_STATES>(0).copy_from(state);
    y
}

fn check_finite(y: &Solved, t: f64) -> Result<(), SolverError> {
    match y.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SolverError::NonFinite {
            t,
            index,
            value: y[index],
        }),
        None => Ok(()),
    }
}

/// Integrates from `start` (at or before `system.t0`, the interval's start) to `t_end`.
/// `after_step(t, y)` runs after every step, the copy's included.
pub(super) fn integrate<E, F>(
    system: &HeldInputs<'_>,
    settings: &SimSettings,
    start: SolverPoint,
    t_end: f64,
    mut after_step: F,
) -> Result<Interval, E>
where
    E: From<SolverError>,
    F: FnMut(f64, &Solved) -> Result<(), E>,
{
    let t0 = system.t0;
    if !t_end.is_finite() || t_end < t0 {
        return Err(SolverError::Backwards {
            from: t0,
            to: t_end,
        }
        .into());
    }
    let mut point = start;
    let mut y = solved_from(&start.state);
    let mut steps = 0;
    let (main, end) = match settings.method {
        SolverMethod::Rk4 => {
            let h = settings.step;
            let mut landed = point.time >= t_end;
            while !landed {
                let t_next = point.origin + (point.index + 1) as f64 * h;
                if t_next > t_end + SLIVER * h {
                    break;
                }
                if t_next <= point.time {
                    return Err(SolverError::NoProgress { t: point.time, h }.into());
                }
                y = Rk4.step(system, point.time, &y, t_next - point.time);
                check_finite(&y, t_next)?;
                point.index += 1;
                point.time = t_next;
                steps += 1;
                landed = t_next >= t_end - SLIVER * h;
                after_step(if landed { t_end } else { t_next }, &y)?;
            }
            let end = if landed {
                y
            } else {
                let e = Rk4.step(system, point.time, &y, t_end - point.time);
                check_finite(&e, t_end)?;
                steps += 1;
                after_step(t_end, &e)?;
                e
            };
            (y, end)
        }
        SolverMethod::Dopri5 => {
            let limits = EventLimits {
                h_max: DOPRI5_MAX_STEP,
                h_min: DOPRI5_MIN_STEP,
            };
            let mut ep = EventPoint {
                t: point.time,
                y,
                f: system.rhs_in(point.zones, point.time, &y),
                mode: point.zones,
                h: point.proposed_step,
                err_prev: point.last_error,
            };
            let main = advance_events(system, &mut ep, t_end, false, limits, &mut after_step)?;
            let mut copy = ep;
            let landing = advance_events(system, &mut copy, t_end, true, limits, &mut after_step)?;
            steps += main.accepted + landing.accepted;
            (point.time, point.zones) = (ep.t, ep.mode);
            (point.proposed_step, point.last_error) = (ep.h, ep.err_prev);
            (ep.y, copy.y)
        }
    };
    point.state = main.fixed_rows::<N_STATES>(0).into_owned();
    // The copy's share of the integrals, [point.time, t_end], is carried into the next
    // interval; M about t_end there: int (t - t_end) F = int (t - t0) F - (t_end - t0) J.
    let share = |k: usize| end[k] - main[k];
    let (jx, jy) = (share(JX), share(JX + 1));
    point.carry = [
        jx,
        jy,
        share(MX) - (t_end - t0) * jx,
        share(MX + 1) - (t_end - t0) * jy,
    ];
    let mut end = end;
    for (k, c) in [JX, JX + 1, MX, MX + 1].into_iter().zip(start.carry) {
        end[k] -= c;
    }
    Ok(Interval { point, end, steps })
}

const _: () = assert!(N_SOLVED == N_STATES + 4);
