//! The answer does not depend on the communication step the host picks: the solver keeps its
//! own step sequence across communication points (RK4 on its fixed grid, the event-located
//! solver on the steps its controller chooses), and the outputs at a communication point come
//! from a side step onto it.
//!
//! Scenario: the paper's large outer defect (2 mm at 0 degrees), 6206, 1500 rpm, 1000 N, 0.5 s.
//! Measures against the run at 1e-5 s, on the time points both runs share: housing.x (largest
//! difference over the largest |housing.x|), and the first three BPFO harmonics of the housing
//! acceleration (2 pi f |V(f)| of housing.vx after 0.1 s; the same samples for both runs, so a
//! difference is the solution's, not the sampling's).

use analysis::line_amplitude;
use bearing_fmu::model::{DefectFrequencies, DefectKind};
use bearing_fmu::sim::{Scenario, Simulator, SolverMethod};

const STOP: f64 = 0.5;
const SETTLE: f64 = 0.1;

fn scenario(method: SolverMethod) -> Scenario {
    let mut s = Scenario::default();
    s.params.defect.kind = DefectKind::Outer;
    s.params.defect.width = 2e-3;
    s.settings.method = method;
    s.settings.tolerance = 1e-8;
    s
}

/// (t, housing.x, housing.vx) at every communication point of step `h`.
fn run(s: &Scenario, h: f64) -> Vec<(f64, f64, f64)> {
    let mut sim = Simulator::new(s, 0.0).unwrap();
    let n = (STOP / h).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    for k in 1..=n {
        sim.advance_to(k as f64 * h).unwrap();
        let o = sim.outputs();
        out.push((sim.time(), o.housing.x, o.housing.vx));
    }
    out
}

/// The samples of `fine` at the times of `coarse` (every `ratio`-th).
fn thin(fine: &[(f64, f64, f64)], ratio: usize) -> Vec<(f64, f64, f64)> {
    fine.iter()
        .skip(ratio - 1)
        .step_by(ratio)
        .copied()
        .collect()
}

fn harmonics(run: &[(f64, f64, f64)], bpfo: f64) -> [f64; 3] {
    let t: Vec<f64> = run.iter().map(|r| r.0).collect();
    let v: Vec<f64> = run.iter().map(|r| r.2).collect();
    [1.0, 2.0, 3.0].map(|k| line_amplitude(&t, &v, k * bpfo, SETTLE))
}

fn check(method: SolverMethod) {
    let s = scenario(method);
    let bpfo = DefectFrequencies::at(&s.params.geometry.resolved().unwrap(), s.inputs.speed).bpfo;
    let reference = run(&s, 1e-5);
    let peak = reference.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
    for (h, ratio) in [(2e-5, 2), (1e-4, 10), (4e-4, 40), (8e-4, 80), (1e-3, 100)] {
        let coarse = run(&s, h);
        let fine = thin(&reference, ratio);
        assert_eq!(coarse.len(), fine.len());
        let mut worst = 0.0_f64;
        for (a, b) in coarse.iter().zip(&fine) {
            assert!((a.0 - b.0).abs() < 1e-12, "{} vs {}", a.0, b.0);
            worst = worst.max((a.1 - b.1).abs());
        }
        let rel_x = worst / peak;
        let (hc, hf) = (harmonics(&coarse, bpfo), harmonics(&fine, bpfo));
        let rel_h = (0..3)
            .map(|k| (hc[k] / hf[k] - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!("{method:?} h = {h:e}: housing.x {rel_x:.2e}, harmonics {rel_h:.2e} ({hc:?})");
        assert!(
            rel_x < 1e-6,
            "{method:?} at h = {h}: housing.x differs by {rel_x:e}"
        );
        assert!(
            rel_h < 1e-4,
            "{method:?} at h = {h}: harmonics differ by {rel_h:e}"
        );
    }
}

#[test]
fn rk4_results_do_not_depend_on_the_communication_step() {
    check(SolverMethod::Rk4);
}

#[test]
fn dopri5_results_do_not_depend_on_the_communication_step() {
    check(SolverMethod::Dopri5);
}
