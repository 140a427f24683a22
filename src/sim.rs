//! The simulation driver shared by the native CLI and the FMU: a validated model, its state,
//! the inputs held over the current interval, and the outputs at the current instant.

#![forbid(unsafe_code)]

use crate::model::dynamics::{
    State, N_STATES, THETA_C, THETA_S, VXH, VXS, VYH, VYS, XH, XS, YH, YS,
};
use crate::model::{
    BearingModel, BearingParams, DefectFrequencies, EquilibriumError, Inputs, ModelError,
};
use crate::solver::{advance, OdeSystem, Rk4, SolverError};
use nalgebra::SVector;
use thiserror::Error;

/// Solver and start-up settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Internal RK4 step, s (the paper: 6 us).
    pub step: f64,
    /// Start at rest in static equilibrium under the initial loads (else at zero, the paper's).
    pub init_equilibrium: bool,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            step: 6e-6,
            init_equilibrium: false,
        }
    }
}

/// Everything a run is defined by: parameters, settings and the inputs' current values.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Scenario {
    pub params: BearingParams,
    pub settings: SimSettings,
    pub inputs: Inputs,
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    #[error(transparent)]
    Solver(#[from] SolverError),
    #[error("solver.step = {0} is out of range: must be in [1e-8 s, 1e-3 s]")]
    Step(f64),
    #[error("the solution diverged at t = {t} s: {what} = {value} is beyond {bound} (the model holds for displacements below 1 m and speeds below 1e4 m/s)")]
    Diverged {
        t: f64,
        what: &'static str,
        value: f64,
        bound: f64,
    },
    #[error("input {field} = {value} is not a finite number")]
    NonFiniteInput { field: &'static str, value: f64 },
}

/// Position, velocity and acceleration of one body.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyOutputs {
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub ax: f64,
    pub ay: f64,
}

/// The outputs at one instant (ball loads separately: [`Simulator::ball_loads`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    pub shaft: BodyOutputs,
    pub housing: BodyOutputs,
    /// Force of the balls on the housing (eqs. 12-13), N.
    pub bearing_force: [f64; 2],
    pub q_max: f64,
    pub n_loaded: usize,
    pub defect_engaged: bool,
    pub shaft_angle: f64,
    pub cage_angle: f64,
    pub frequencies: DefectFrequencies,
}

/// The model as an ODE system under held inputs.
struct HeldInputs<'a> {
    model: &'a BearingModel,
    inputs: &'a Inputs,
}

impl OdeSystem<N_STATES> for HeldInputs<'_> {
    #[inline(always)]
    fn rhs(&self, _t: f64, y: &SVector<f64, N_STATES>) -> SVector<f64, N_STATES> {
        self.model.derivatives(y, self.inputs)
    }
}

/// A running simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulator {
    model: BearingModel,
    settings: SimSettings,
    inputs: Inputs,
    time: f64,
    state: State,
}

impl Simulator {
    /// Validates the scenario and sets up the initial state at `start_time`.
    pub fn new(scenario: &Scenario, start_time: f64) -> Result<Self, SimError> {
        let s = &scenario.settings;
        if !(s.step.is_finite() && (1e-8..=1e-3).contains(&s.step)) {
            return Err(SimError::Step(s.step));
        }
        check_inputs(&scenario.inputs)?;
        let model = BearingModel::new(scenario.params)?;
        let mut state = State::zeros();
        if s.init_equilibrium {
            let eq = model.static_equilibrium(&scenario.inputs, 0.0, 0.0)?;
            (state[XS], state[YS]) = (eq.shaft[0], eq.shaft[1]);
            (state[XH], state[YH]) = (eq.housing[0], eq.housing[1]);
        }
        model.apply_prescribed(&mut state, &scenario.inputs);
        Ok(Self {
            model,
            settings: *s,
            inputs: scenario.inputs,
            time: start_time,
            state,
        })
    }

    /// Builds a simulator from its parts (restoring a saved state). Checks finiteness only.
    pub fn from_parts(scenario: &Scenario, time: f64, state: State) -> Result<Self, SimError> {
        let mut sim = Self::new(
            &Scenario {
                settings: SimSettings {
                    init_equilibrium: false,
                    ..scenario.settings
                },
                ..*scenario
            },
            time,
        )?;
        if let Some(index) = state.iter().position(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite {
                t: time,
                index,
                value: state[index],
            }
            .into());
        }
        check_plausible(&state, time)?;
        sim.settings = scenario.settings;
        sim.state = state;
        Ok(sim)
    }

    pub fn model(&self) -> &BearingModel {
        &self.model
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn state(&self) -> &State {
        &self.state
    }
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// Sets the time without integrating (to absorb the host's rounding of communication points).
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
    }

    /// New input values, held from now on. The motion of a prescribed body is taken from the
    /// inputs only by [`Simulator::prescribe`]: between communication points it moves on as
    /// `x_in + vx_in (t - t_k)` from the point t_k where its motion was given.
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), SimError> {
        check_inputs(&inputs)?;
        self.inputs = inputs;
        Ok(())
    }

    /// A host gave new prescribed motion now: the prescribed bodies among `shaft`, `housing`
    /// move to it (a body that is integrated is not affected).
    pub fn prescribe(&mut self, shaft: bool, housing: bool) {
        let mut y = self.state;
        self.model.apply_prescribed(&mut y, &self.inputs);
        if shaft {
            for i in [XS, YS, VXS, VYS] {
                self.state[i] = y[i];
            }
        }
        if housing {
            for i in [XH, YH, VXH, VYH] {
                self.state[i] = y[i];
            }
        }
    }

    /// Integrates to exactly `t_end`. On error the simulator keeps its state and time from
    /// before the call. Returns the number of RK4 steps.
    pub fn advance_to(&mut self, t_end: f64) -> Result<usize, SimError> {
        let mut t = self.time;
        let mut y = self.state;
        let system = HeldInputs {
            model: &self.model,
            inputs: &self.inputs,
        };
        let steps = advance(&Rk4, &system, &mut t, &mut y, t_end, self.settings.step)?;
        check_plausible(&y, t)?;
        self.time = t;
        self.state = y;
        Ok(steps)
    }

    /// The outputs now, the accelerations from the equations of motion.
    pub fn outputs(&self) -> Outputs {
        let y = self.state;
        let d = self.model.derivatives(&y, &self.inputs);
        let mut q_max = 0.0_f64;
        let mut n_loaded = 0;
        let mut engaged = false;
        let f =
            self.model
                .contact_with(y[XS] - y[XH], y[YS] - y[YH], y[THETA_C], y[THETA_S], |b| {
                    q_max = q_max.max(b.load);
                    n_loaded += usize::from(b.load > 0.0);
                    engaged |= b.in_defect;
                });
        let body = |x, yy, vx, vy| BodyOutputs {
            x: y[x],
            y: y[yy],
            vx: y[vx],
            vy: y[vy],
            ax: d[vx],
            ay: d[vy],
        };
        Outputs {
            shaft: body(XS, YS, VXS, VYS),
            housing: body(XH, YH, VXH, VYH),
            bearing_force: [f.fx, f.fy],
            q_max,
            n_loaded,
            defect_engaged: engaged,
            shaft_angle: y[THETA_S],
            cage_angle: y[THETA_C],
            frequencies: DefectFrequencies::at(&self.model.params.geometry, self.inputs.speed),
        }
    }

    /// The load of each ball now into `out` (balls beyond `out.len()` are skipped; entries beyond
    /// the ball count are set to 0).
    pub fn ball_loads(&self, out: &mut [f64]) {
        out.fill(0.0);
        let y = self.state;
        self.model
            .contact_with(y[XS] - y[XH], y[YS] - y[YH], y[THETA_C], y[THETA_S], |b| {
                if let Some(slot) = out.get_mut(b.index) {
                    *slot = b.load;
                }
            });
    }
}

/// A state the model can stand for: finite (the solver checks), displacements below 1 m and
/// velocities below 1e4 m/s. Beyond that the outputs (K delta^n, c v) could overflow even though
/// the state itself is finite, and the physics has long stopped meaning anything.
fn check_plausible(y: &State, t: f64) -> Result<(), SimError> {
    const LIMITS: [(usize, &str, f64); 10] = [
        (XS, "shaft.x", 1.0),
        (YS, "shaft.y", 1.0),
        (VXS, "shaft.vx", 1e4),
        (VYS, "shaft.vy", 1e4),
        (XH, "housing.x", 1.0),
        (YH, "housing.y", 1.0),
        (VXH, "housing.vx", 1e4),
        (VYH, "housing.vy", 1e4),
        (THETA_S, "shaft.angle", 1e15),
        (THETA_C, "cage.angle", 1e15),
    ];
    for (i, what, bound) in LIMITS {
        if y[i].is_nan() || y[i].abs() > bound {
            return Err(SimError::Diverged {
                t,
                what,
                value: y[i],
                bound,
            });
        }
    }
    Ok(())
}

fn check_inputs(u: &Inputs) -> Result<(), SimError> {
    let named = [
        ("shaft.speed", u.speed),
        ("shaft.F_ext_x", u.shaft_load[0]),
        ("shaft.F_ext_y", u.shaft_load[1]),
        ("housing.F_ext_x", u.housing_load[0]),
        ("housing.F_ext_y", u.housing_load[1]),
        ("shaft.x_in", u.shaft_motion.x),
        ("shaft.y_in", u.shaft_motion.y),
        ("shaft.vx_in", u.shaft_motion.vx),
        ("shaft.vy_in", u.shaft_motion.vy),
        ("housing.x_in", u.housing_motion.x),
        ("housing.y_in", u.housing_motion.y),
        ("housing.vx_in", u.housing_motion.vx),
        ("housing.vy_in", u.housing_motion.vy),
    ];
    match named.iter().find(|(_, v)| !v.is_finite()) {
        Some(&(field, value)) => Err(SimError::NonFiniteInput { field, value }),
        None => Ok(()),
    }
}
