//! The Dormand-Prince 5(4) pair: a fifth-order step with an embedded fourth-order solution
//! whose difference estimates the local error, seven stages of which the last is the first of
//! the next step (FSAL).
//!
//! Tableau: J. R. Dormand and P. J. Prince, "A family of embedded Runge-Kutta formulae",
//! J. Comput. Appl. Math. 6 (1980) 19-26; as tabulated in Hairer, Norsett & Wanner, *Solving
//! Ordinary Differential Equations I*, 2nd ed., Table II.5.2 (coefficients are facts; the code is
//! ours).

use super::{Integrator, OdeSystem};
use nalgebra::SVector;

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// The fifth-order weights b_i (= the last row a_7i, which makes the method FSAL).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// e_i = b_i - b*_i, b* the fourth-order weights (5179/57600, 0, 7571/16695, 393/640,
// -92097/339200, 187/2100, 1/40).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// The continuous extension of order 4 (Hairer, Norsett & Wanner, Sec. II.6, the dense output
// of DOPRI5): y(t + theta h) = y0 + theta (D + (1 - theta) (A + theta (B + (1 - theta) C)))
// with D = y1 - y0, A = h k1 - D, B = D - h k7 - A and C = h sum d_i k_i.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Dormand-Prince 5(4). As an [`Integrator`] it takes plain fifth-order steps (for order tests);
/// [`super::events::EventDriver`] uses [`Dopri5::step_with_error`] with error control.
#[derive(Debug, Clone, Copy, Default)]
pub struct Dopri5;

/// One step's result.
#[derive(Debug, Clone, Copy)]
pub struct Dopri5Step<const N: usize> {
    /// The fifth-order solution at t + h.
    pub y: SVector<f64, N>,
    /// f(t + h, y): the first stage of the next step.
    pub f: SVector<f64, N>,
    /// The local error estimate, fifth- minus fourth-order solution.
    pub error: SVector<f64, N>,
    /// h sum d_i k_i, the last coefficient of the continuous extension ([`Dense`]).
    pub dense: SVector<f64, N>,
}

/// The continuous extension of one accepted step: the solution anywhere inside it to fourth
/// order, from its ends and its stages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dense<const N: usize> {
    pub t0: f64,
    pub h: f64,
    y0: SVector<f64, N>,
    d: SVector<f64, N>,
    a: SVector<f64, N>,
    b: SVector<f64, N>,
    c: SVector<f64, N>,
}

impl<const N: usize> Dense<N> {
    /// From a step of size `h` from `(t0, y0)` with first stage `f0`.
    pub fn new(
        t0: f64,
        y0: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        s: &Dopri5Step<N>,
    ) -> Self {
        let d = s.y - y0;
        let a = f0 * h - d;
        let b = d - s.f * h - a;
        Self {
            t0,
            h,
            y0: *y0,
            d,
            a,
            b,
            c: s.dense,
        }
    }

    /// The solution at `t` (inside the step).
    #[inline]
    pub fn at(&self, t: f64) -> SVector<f64, N> {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        self.y0 + (self.d + (self.a + (self.b + self.c * th1) * th) * th1) * th
    }
}

impl Dopri5 {
    /// A step of size `h` from `(t, y)` whose first stage `f0 = f(t, y)` is known (FSAL).
    #[inline]
    pub fn step_with_error<const N: usize, F>(
        rhs: F,
        t: f64,
        y: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
    ) -> Dopri5Step<N>
    where
        F: Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        let k1 = *f0;
        let k2 = rhs(t + C2 * h, &(y + k1 * (A21 * h)));
        let k3 = rhs(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
        let k4 = rhs(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
        let k5 = rhs(
            t + C5 * h,
            &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
        );
        let k6 = rhs(
            t + h,
            &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
        );
        let y1 = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
        let k7 = rhs(t + h, &y1);
        let error = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
        let dense = (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h;
        Dopri5Step {
            y: y1,
            f: k7,
            error,
            dense,
        }
    }
}

impl<const N: usize> Integrator<N> for Dopri5 {
    fn step<S: OdeSystem<N>>(
        &self,
        system: &S,
        t: f64,
        y: &SVector<f64, N>,
        h: f64,
    ) -> SVector<f64, N> {
        system.begin_step(t, y, h);
        let f0 = system.rhs(t, y);
        Self::step_with_error(|t, y| system.rhs(t, y), t, y, &f0, h).y
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_problems::{oscillator_error_at_one, Oscillator};
    use super::*;

    fn error_at_one(h: f64) -> f64 {
        oscillator_error_at_one(&Dopri5, h)
    }

    #[test]
    fn fifth_order_on_the_oscillator() {
        // The observed order log2(e(h) / e(h/2)) approaches 5 as h shrinks.
        let order = (error_at_one(0.04) / error_at_one(0.02)).log2();
        assert!((order - 5.0).abs() < 0.15, "order {order}");
    }

    /// The embedded estimate is the error of the fourth-order solution: it shrinks as h^5 and
    /// is close to the actual error of y + (y5 - error) over one step.
    #[test]
    fn the_error_estimate_is_fifth_order_in_h_per_step() {
        let y0 = SVector::<f64, 2>::new(1.0, 0.0);
        let f0 = Oscillator.rhs(0.0, &y0);
        let est = |h: f64| {
            Dopri5::step_with_error(|t, y| Oscillator.rhs(t, y), 0.0, &y0, &f0, h)
                .error
                .norm()
        };
        let ratio = est(0.2) / est(0.1);
        assert!((ratio - 32.0).abs() < 4.0, "ratio {ratio}");
        // The fourth-order solution's true error matches the estimate to leading order.
        let h = 0.05;
        let s = Dopri5::step_with_error(|t, y| Oscillator.rhs(t, y), 0.0, &y0, &f0, h);
        let y4 = s.y - s.error;
        let exact = SVector::<f64, 2>::new(h.cos(), -h.sin());
        let true_err = (y4 - exact).norm();
        assert!(
            (true_err / s.error.norm() - 1.0).abs() < 0.05,
            "{true_err:e} vs {:e}",
            s.error.norm()
        );
        // The FSAL stage is f at the step's end.
        assert_eq!(s.f, Oscillator.rhs(h, &s.y));
    }

    /// The continuous extension meets both ends and is fourth order inside: its error at the
    /// middle of a step shrinks as h^5.
    #[test]
    fn the_dense_output_is_fourth_order() {
        let y0 = SVector::<f64, 2>::new(1.0, 0.0);
        let f0 = Oscillator.rhs(0.0, &y0);
        let mid_error = |h: f64| {
            let s = Dopri5::step_with_error(|t, y| Oscillator.rhs(t, y), 0.0, &y0, &f0, h);
            let d = Dense::new(0.0, &y0, &f0, h, &s);
            assert!((d.at(0.0) - y0).norm() < 1e-15);
            assert!((d.at(h) - s.y).norm() < 1e-15);
            let t = 0.37 * h;
            (d.at(t) - SVector::<f64, 2>::new(t.cos(), -t.sin())).norm()
        };
        let order = (mid_error(0.2) / mid_error(0.1)).log2();
        assert!((order - 5.0).abs() < 0.3, "local order {order}");
    }
}
