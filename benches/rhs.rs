//! The cost of the model's inner loop:
//! - `rhs/*`: the model's right-hand side alone (`BearingModel::derivatives`, zone test and
//!   trigonometry included);
//! - `rk4_step/*`: one classical RK4 step of the model's 10 states;
//! - `interval_1e-4s/{rk4,dopri5}/*`: one 1e-4 s communication interval of the simulator, what
//!   the FMU's fmi2DoStep runs (RK4: 16 or 17 steps of 6 us on its grid; dopri5 at the default
//!   tolerance: its own steps, the output from the continuous extension). Divide by the steps
//!   per interval (printed by the `steps` line before the groups) for ns per solver step;
//! - `balls/{N}/rk4_interval_1e-3s`: 1e-3 s of RK4 (167 steps) against the ball count.
//!
//! Run with `cargo bench --bench rhs`; the figures are recorded in BENCHMARKS.md.

use std::hint::black_box;

use bearing_fmu::model::dynamics::{State, N_STATES};
use bearing_fmu::model::{BearingModel, DefectKind, Inputs};
use bearing_fmu::sim::{Scenario, Simulator, SolverMethod};
use bearing_fmu::solver::{Integrator, OdeSystem, Rk4};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use nalgebra::SVector;

/// The model as an ODE system under held inputs.
struct Held<'a> {
    model: &'a BearingModel,
    inputs: &'a Inputs,
}

impl OdeSystem<N_STATES> for Held<'_> {
    #[inline(always)]
    fn rhs(&self, _t: f64, y: &SVector<f64, N_STATES>) -> SVector<f64, N_STATES> {
        self.model.derivatives(y, self.inputs)
    }
}

/// The 6206 (9 balls) at 1500 rpm under 1000 N with the paper's large (2 mm) defect or none,
/// run for 50 ms so that the shaft has dropped through the clearance and several balls are
/// loaded.
fn scenario(kind: DefectKind, method: SolverMethod) -> Scenario {
    let mut s = Scenario::default();
    s.params.defect.kind = kind;
    s.params.defect.width = 2e-3;
    s.settings.method = method;
    s
}

fn loaded(s: &Scenario) -> Simulator {
    let mut sim = Simulator::new(s, 0.0).expect("the scenario is valid");
    sim.advance_to(0.05).expect("finite solution");
    assert!(sim.outputs().n_loaded > 0, "no ball loaded");
    sim
}

/// Solver steps per 1e-4 s interval, averaged over 0.1 s from the loaded state.
fn steps_per_interval(sim: &Simulator) -> f64 {
    let mut s = sim.clone();
    let mut steps = 0;
    for k in 1..=1000 {
        steps += s
            .advance_to(0.05 + k as f64 * 1e-4)
            .expect("finite solution");
    }
    steps as f64 / 1000.0
}

fn benches(c: &mut Criterion) {
    for (label, kind) in [
        ("no_defect", DefectKind::None),
        ("outer_defect", DefectKind::Outer),
    ] {
        let sim = loaded(&scenario(kind, SolverMethod::Rk4));
        let model = sim.model();
        let inputs = *sim.inputs();
        let y: State = *sim.state();

        c.bench_function(&format!("rhs/9_balls/{label}"), |b| {
            b.iter(|| model.derivatives(black_box(&y), black_box(&inputs)))
        });

        let system = Held {
            model,
            inputs: &inputs,
        };
        let h = sim.settings().step;
        c.bench_function(&format!("rk4_step/9_balls/{label}"), |b| {
            b.iter(|| Rk4.step(&system, black_box(0.05), black_box(&y), black_box(h)))
        });

        for (name, method) in [("rk4", SolverMethod::Rk4), ("dopri5", SolverMethod::Dopri5)] {
            let sim = loaded(&scenario(kind, method));
            eprintln!(
                "steps interval_1e-4s/{name}/{label}: {:.2} solver steps per 1e-4 s",
                steps_per_interval(&sim)
            );
            // Consecutive intervals, as a host steps: the trajectory goes on from one to the
            // next (a step kept for one interval's output serves the next).
            c.bench_function(&format!("interval_1e-4s/{name}/{label}"), |b| {
                b.iter_custom(|iters| {
                    let mut s = sim.clone();
                    let start = std::time::Instant::now();
                    for k in 1..=iters {
                        black_box(
                            s.advance_to(black_box(0.05 + k as f64 * 1e-4))
                                .expect("finite solution"),
                        );
                    }
                    start.elapsed()
                })
            });
        }
    }

    // Cost against the ball count: the 6206's pitch circle, the ball diameter shrunk where Nb
    // balls of 9.5 mm would not fit.
    for nb in [7usize, 9, 12, 16, 20] {
        let mut s = scenario(DefectKind::Outer, SolverMethod::Rk4);
        let dm = s.params.geometry.pitch_diameter;
        let fit = 0.95 * dm * (std::f64::consts::PI / nb as f64).sin();
        s.params.geometry.n_balls = nb;
        s.params.geometry.ball_diameter = s.params.geometry.ball_diameter.min(fit);
        let sim = loaded(&s);
        c.bench_function(&format!("balls/{nb}/rk4_interval_1e-3s"), |b| {
            b.iter_batched_ref(
                || sim.clone(),
                |s| s.advance_to(black_box(0.051)).expect("finite solution"),
                BatchSize::SmallInput,
            )
        });
    }
}

criterion_group!(rhs, benches);
criterion_main!(rhs);
