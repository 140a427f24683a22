//! Complete elliptic integrals of the first and second kind, by the arithmetic-geometric mean.
//!
//! Parameter convention: `m = e^2` (the square of the modulus), as in Abramowitz & Stegun 17.
//! The AGM iteration (A&S 17.6) converges quadratically: about six iterations reach machine
//! precision for the ellipticities of ball-race contacts.

use std::f64::consts::FRAC_PI_2;

/// `(K(m), E(m))` for `0 <= m < 1`.
pub fn complete_elliptic(m: f64) -> (f64, f64) {
    debug_assert!((0.0..1.0).contains(&m), "elliptic parameter m = {m}");
    let mut a = 1.0_f64;
    let mut b = (1.0 - m).sqrt();
    // E = K (1 - sum_{n>=0} 2^(n-1) c_n^2), c_0^2 = m   (A&S 17.6.3-17.6.4)
    let mut sum = 0.5 * m;
    let mut weight = 0.5_f64;
    for _ in 0..64 {
        let c = 0.5 * (a - b);
        if c.abs() <= f64::EPSILON * a {
            break;
        }
        let a_next = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = a_next;
        weight *= 2.0;
        sum += weight * c * c;
    }
    let k = FRAC_PI_2 / a;
    (k, k * (1.0 - sum))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        // m = 0: K = E = pi/2.
        let (k, e) = complete_elliptic(0.0);
        assert!((k - FRAC_PI_2).abs() < 1e-15 && (e - FRAC_PI_2).abs() < 1e-15);
        // m = 0.5: K = 1.854074677301372, E = 1.350643881047675 (A&S table 17.1).
        let (k, e) = complete_elliptic(0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-14, "{k}");
        assert!((e - 1.350_643_881_047_675).abs() < 1e-14, "{e}");
        // m = 0.99: K = 3.695637362989875, E = 1.015993545025224.
        let (k, e) = complete_elliptic(0.99);
        assert!((k - 3.695_637_362_989_875).abs() < 1e-13, "{k}");
        assert!((e - 1.015_993_545_025_224).abs() < 1e-13, "{e}");
    }

    #[test]
    fn legendre_relation() {
        // E K' + E' K - K K' = pi/2 for complementary parameters m, 1 - m.
        for &m in &[0.1, 0.3, 0.7, 0.9] {
            let (k, e) = complete_elliptic(m);
            let (kp, ep) = complete_elliptic(1.0 - m);
            assert!((e * kp + ep * k - k * kp - FRAC_PI_2).abs() < 1e-13);
        }
    }
}
