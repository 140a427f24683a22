//! The classical fourth-order Runge-Kutta method (the paper's "Runge-Kutta method in Matlab" at a
//! fixed 6 us step).

use super::{Integrator, OdeSystem};
use nalgebra::SVector;

#[derive(Debug, Clone, Copy, Default)]
pub struct Rk4;

impl<const N: usize> Integrator<N> for Rk4 {
    #[inline]
    fn step<S: OdeSystem<N>>(
        &self,
        system: &S,
        t: f64,
        y: &SVector<f64, N>,
        h: f64,
    ) -> SVector<f64, N> {
        let half = 0.5 * h;
        system.begin_step(t, y, h);
        let k1 = system.rhs(t, y);
        let k2 = system.rhs(t + half, &(y + k1 * half));
        let k3 = system.rhs(t + half, &(y + k2 * half));
        let k4 = system.rhs(t + h, &(y + k3 * h));
        y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
    }
}

#[cfg(test)]
mod tests {
    use super::super::advance;
    use super::super::test_problems::{oscillator_error_at_one, Oscillator};
    use super::*;

    fn error_at_one(h: f64) -> f64 {
        oscillator_error_at_one(&Rk4, h)
    }

    #[test]
    fn fourth_order_on_the_oscillator() {
        let ratio = error_at_one(0.02) / error_at_one(0.01);
        assert!((ratio - 16.0).abs() < 0.8, "ratio {ratio}");
    }

    #[test]
    fn never_steps_past_the_end_and_shortens_the_last_step() {
        struct Recorder(std::cell::RefCell<Vec<f64>>);
        impl OdeSystem<1> for Recorder {
            fn rhs(&self, t: f64, _y: &SVector<f64, 1>) -> SVector<f64, 1> {
                self.0.borrow_mut().push(t);
                SVector::<f64, 1>::new(1.0)
            }
        }
        let rec = Recorder(Default::default());
        let mut t = 0.0;
        let mut y = SVector::<f64, 1>::zeros();
        let steps = advance(&Rk4, &rec, &mut t, &mut y, 1e-4, 6e-6).unwrap();
        assert_eq!(steps, 17); // 16 full steps of 6 us and one of 4 us
        assert_eq!(t, 1e-4);
        assert!(rec.0.borrow().iter().all(|&s| s <= 1e-4 + 1e-18));
        assert!((y[0] - 1e-4).abs() < 1e-18);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let mut t = 0.0;
        let mut y = SVector::<f64, 2>::new(1.0, 0.0);
        assert!(advance(&Rk4, &Oscillator, &mut t, &mut y, 1.0, 0.0).is_err());
        assert!(advance(&Rk4, &Oscillator, &mut t, &mut y, 1.0, f64::NAN).is_err());
        assert!(advance(&Rk4, &Oscillator, &mut t, &mut y, -1.0, 0.1).is_err());
    }
}
