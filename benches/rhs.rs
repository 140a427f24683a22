//! The cost of the model's inner loop: the right-hand side alone, one RK4 step, and one
//! communication step of the simulator (1e-4 s = 17 RK4 steps of the default 6 us).
//!
//! Run with `cargo bench --bench rhs`; the figures are recorded in BENCHMARKS.md.

use std::hint::black_box;

use bearing_fmu::model::dynamics::{State, N_STATES};
use bearing_fmu::model::{BearingModel, DefectKind, Inputs};
use bearing_fmu::sim::{Scenario, Simulator};
use bearing_fmu::solver::{Integrator, OdeSystem, Rk4};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use nalgebra::SVector;

/// The model as an ODE system under held inputs (as the simulator wraps it).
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

/// A simulator of the 6206 (9 balls) at 1500 rpm under 1000 N, run for 50 ms so that the shaft
/// has dropped through the clearance and several balls are loaded.
fn loaded(kind: DefectKind) -> Simulator {
    let mut scenario = Scenario::default();
    scenario.params.defect.kind = kind;
    let mut sim = Simulator::new(&scenario, 0.0).expect("the default scenario is valid");
    sim.advance_to(0.05).expect("finite solution");
    assert!(sim.outputs().n_loaded > 0, "no ball loaded");
    sim
}

fn benches(c: &mut Criterion) {
    for (label, kind) in [
        ("no_defect", DefectKind::None),
        ("outer_defect", DefectKind::Outer),
    ] {
        let sim = loaded(kind);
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

        c.bench_function(&format!("advance_to_1e-4s/9_balls/{label}"), |b| {
            b.iter_batched_ref(
                || sim.clone(),
                |s| {
                    let t = s.time();
                    s.advance_to(black_box(t + 1e-4)).expect("finite solution")
                },
                BatchSize::SmallInput,
            )
        });
    }
}

criterion_group!(rhs, benches);
criterion_main!(rhs);
