//! The communication grid, the same one the crate's importer (`fmi::importer::simulate`) and
//! fmpy step an FMU on: t_n = T0 + n DT for n = 0..N with N = (T - T0)/DT rounded when that is
//! a whole number up to rounding error (1e-9 relative), else rounded up with a shorter last step
//! that ends at T. The step from t_n is DT except the last, which is min(T - t_(N-1), DT).

use crate::error::{CliError, Result};

/// More rows than this is certainly a mistake in the arguments (and would not fit in memory
/// of anything that reads the CSV).
const MAX_STEPS: usize = 1_000_000_000;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub start: f64,
    pub stop: f64,
    pub interval: f64,
    /// The number of communication steps N (the CSV has N + 1 rows).
    pub steps: usize,
}

impl Grid {
    pub fn new(start: f64, stop: f64, interval: f64) -> Result<Self> {
        if !start.is_finite() {
            return Err(CliError::Usage(format!(
                "--start-time {start} is not a finite number"
            )));
        }
        if !stop.is_finite() || stop < start {
            return Err(CliError::Usage(format!(
                "--stop-time {stop} must be a finite number >= --start-time {start}"
            )));
        }
        if !(interval.is_finite() && interval > 0.0) {
            return Err(CliError::Usage(format!(
                "--output-interval {interval} must be a finite number > 0"
            )));
        }
        let ratio = (stop - start) / interval;
        if ratio > MAX_STEPS as f64 {
            return Err(CliError::Usage(format!(
                "--output-interval {interval} from {start} s to {stop} s gives {ratio:.3e} rows \
                 (at most {MAX_STEPS:e})"
            )));
        }
        let nearest = ratio.round();
        let steps = if (ratio - nearest).abs() <= 1e-9 * nearest.max(1.0) {
            nearest
        } else {
            ratio.ceil()
        } as usize;
        Ok(Self {
            start,
            stop,
            interval,
            steps,
        })
    }

    /// The communication point t_n = T0 + n DT.
    pub fn point(&self, n: usize) -> f64 {
        self.start + n as f64 * self.interval
    }

    /// The step size from t_n (n < N): DT, the last one shortened to end at T.
    pub fn step(&self, n: usize) -> f64 {
        let h = if n + 1 == self.steps {
            (self.stop - self.point(n)).min(self.interval)
        } else {
            self.interval
        };
        if h > 0.0 {
            h
        } else {
            self.interval
        }
    }

    /// The time after the last step: t_(N-1) + h_(N-1) (T0 when N = 0).
    pub fn end(&self) -> f64 {
        match self.steps {
            0 => self.start,
            n => self.point(n - 1) + self.step(n - 1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_ratios_round_and_end_at_the_stop_time() {
        let g = Grid::new(0.0, 0.36, 1e-4).unwrap();
        assert_eq!(g.steps, 3600);
        assert_eq!(g.end(), 0.36);
        assert_eq!(g.point(3), 3.0 * 1e-4);
        let g = Grid::new(0.0, 1.0, 0.1).unwrap();
        assert_eq!(g.steps, 10);
        let g = Grid::new(2.0, 2.0, 0.1).unwrap();
        assert_eq!((g.steps, g.end()), (0, 2.0));
    }

    #[test]
    fn other_ratios_shorten_the_last_step() {
        let g = Grid::new(0.0, 1.0, 0.3).unwrap();
        assert_eq!(g.steps, 4);
        assert!((g.step(3) - 0.1).abs() < 1e-12);
        assert_eq!(g.end(), 1.0);
    }

    #[test]
    fn bad_grids_are_usage_errors() {
        for (a, b, h) in [
            (0.0, 1.0, 0.0),
            (0.0, 1.0, -1.0),
            (0.0, -1.0, 0.1),
            (f64::NAN, 1.0, 0.1),
            (0.0, f64::INFINITY, 0.1),
            (0.0, 1.0, f64::NAN),
            (0.0, 1e6, 1e-6),
        ] {
            let e = Grid::new(a, b, h).unwrap_err();
            assert_eq!(e.exit_code(), crate::error::EXIT_USAGE, "{e}");
        }
    }
}
