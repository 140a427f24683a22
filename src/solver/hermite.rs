//! Cubic Hermite interpolation over one step and its first root: how a state-event function
//! known only at a step's two ends (value and slope) is located inside it.

/// The cubic through (0, `v0`) and (`h`, `v1`) with slopes `s0`, `s1`, at `tau` in [0, h].
#[inline]
pub fn cubic(v0: f64, s0: f64, v1: f64, s1: f64, h: f64, tau: f64) -> f64 {
    let s = tau / h;
    let s2 = s * s;
    let s3 = s2 * s;
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    h00 * v0 + h10 * h * s0 + h01 * v1 + h11 * h * s1
}

/// A root in (0, h) of the cubic Hermite interpolant, given that its end values `v0` and `v1`
/// lie on different sides of zero (`v0 > 0` differs from `v1 > 0`); None otherwise. Found by the
/// Illinois variant of regula falsi to `1e-12 h` (or 100 iterations), so the root is as exact
/// as the interpolant.
pub fn first_root(v0: f64, s0: f64, v1: f64, s1: f64, h: f64) -> Option<f64> {
    if (v0 > 0.0) == (v1 > 0.0) || h <= 0.0 {
        return None;
    }
    let (mut a, mut fa) = (0.0, v0);
    let (mut b, mut fb) = (h, v1);
    let mut side = 0i8;
    for _ in 0..100 {
        let c = (a * fb - b * fa) / (fb - fa);
        let c = if c.is_finite() && c > a && c < b {
            c
        } else {
            0.5 * (a + b)
        };
        let fc = cubic(v0, s0, v1, s1, h, c);
        if (fc > 0.0) == (fa > 0.0) {
            (a, fa) = (c, fc);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (c, fc);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if b - a <= 1e-12 * h {
            break;
        }
    }
    Some(0.5 * (a + b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interpolant_is_exact_for_cubics_and_meets_its_ends() {
        let p = |t: f64| 0.3 - 2.0 * t + 0.5 * t * t - 1.5 * t * t * t;
        let dp = |t: f64| -2.0 + t - 4.5 * t * t;
        let h = 0.7;
        for k in 0..=10 {
            let tau = h * k as f64 / 10.0;
            let got = cubic(p(0.0), dp(0.0), p(h), dp(h), h, tau);
            assert!((got - p(tau)).abs() < 1e-14, "{tau}");
        }
    }

    #[test]
    fn finds_the_root_of_a_sine_to_the_interpolants_accuracy() {
        // sin(t - 0.31) on [0, 0.5]: root at 0.31.
        let f = |t: f64| (t - 0.31_f64).sin();
        let df = |t: f64| (t - 0.31_f64).cos();
        let h = 0.5;
        let root = first_root(f(0.0), df(0.0), f(h), df(h), h).unwrap();
        // The cubic Hermite error is about h^4/384 max|f''''|: 1.6e-4 here.
        assert!((root - 0.31).abs() < 2e-4, "{root}");
        // Same sign at both ends: no root reported.
        assert!(first_root(1.0, -1.0, 1.0, 1.0, 1.0).is_none());
    }
}
