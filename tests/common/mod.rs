//! Shared helpers of the integration tests: run a scenario and sample it.
#![allow(dead_code)]

use bearing_fmu::sim::{Outputs, Scenario, Simulator};

/// Samples the outputs every `dt` from 0 to `stop` (inclusive), stepping the simulator to each
/// sample time t_n = n dt.
pub fn run(scenario: &Scenario, stop: f64, dt: f64) -> Vec<(f64, Outputs)> {
    let mut sim = Simulator::new(scenario, 0.0).expect("valid scenario");
    let n = (stop / dt).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    out.push((0.0, sim.outputs()));
    for k in 1..=n {
        let t = k as f64 * dt;
        sim.advance_to(t).expect("finite solution");
        out.push((t, sim.outputs()));
    }
    out
}

/// The samples after `settle` seconds, mapped by `f`.
pub fn settled<F: Fn(&Outputs) -> f64>(samples: &[(f64, Outputs)], settle: f64, f: F) -> Vec<f64> {
    samples
        .iter()
        .filter(|(t, _)| *t >= settle - 1e-12)
        .map(|(_, o)| f(o))
        .collect()
}
