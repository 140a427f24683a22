//! What a run is judged by: BPFO harmonics of the housing acceleration and the static force.

use super::system::Run;

pub use analysis::line_amplitude;

/// The measures of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measures {
    /// The first three BPFO harmonics of the housing acceleration, m/s^2.
    pub harmonics: [f64; 3],
    /// The magnitude of the mean bearing force after settling, N.
    pub static_force: f64,
}

impl Measures {
    /// The measures of `run` at the fault frequency `bpfo`, from `settle` on.
    pub fn of(run: &Run, bpfo: f64, settle: f64) -> Self {
        let harmonics =
            [1.0, 2.0, 3.0].map(|k| line_amplitude(&run.t, &run.housing_vx, k * bpfo, settle));
        let (mut fx, mut fy, mut n) = (0.0, 0.0, 0usize);
        for (t, f) in run.t.iter().zip(&run.force) {
            if *t >= settle {
                fx += f[0];
                fy += f[1];
                n += 1;
            }
        }
        let static_force = if n == 0 {
            f64::NAN
        } else {
            (fx / n as f64).hypot(fy / n as f64)
        };
        Self {
            harmonics,
            static_force,
        }
    }

    /// Relative errors against `reference`: the three harmonics and the static force.
    pub fn errors(&self, reference: &Measures) -> [f64; 4] {
        let h = |k: usize| self.harmonics[k] / reference.harmonics[k] - 1.0;
        [
            h(0),
            h(1),
            h(2),
            self.static_force / reference.static_force - 1.0,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn the_line_of_a_sine_is_its_acceleration_amplitude() {
        // v = V sin(2 pi f t): acceleration amplitude 2 pi f V, at any f between bins.
        let (f, amp, dt) = (89.79, 3e-4, 1e-4);
        let t: Vec<f64> = (0..15000).map(|i| i as f64 * dt).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|t| amp * (2.0 * PI * f * t).sin() + 0.01)
            .collect();
        let a = line_amplitude(&t, &v, f, 0.5);
        assert!((a / (2.0 * PI * f * amp) - 1.0).abs() < 1e-3, "{a}");
        // Far from the line, next to nothing.
        assert!(line_amplitude(&t, &v, 2.0 * f, 0.5) < 1e-3 * a);
    }
}
