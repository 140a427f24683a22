//! Test problems with known solutions, written as code, shared by the methods' tests.

use super::{advance, Integrator, OdeSystem};
use nalgebra::SVector;

/// y'' = -y from (1, 0): y = cos t.
pub struct Oscillator;

impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(y[1], -y[0])
    }
}

/// |y(1) - cos 1| of `method` at fixed steps `h` on [`Oscillator`].
pub fn oscillator_error_at_one<I: Integrator<2>>(method: &I, h: f64) -> f64 {
    let mut t = 0.0;
    let mut y = SVector::<f64, 2>::new(1.0, 0.0);
    advance(method, &Oscillator, &mut t, &mut y, 1.0, h).unwrap();
    assert_eq!(t, 1.0);
    (y[0] - 1f64.cos()).abs()
}
