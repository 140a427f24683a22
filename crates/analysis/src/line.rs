//! The amplitude of one spectral line at an exact frequency.

use std::f64::consts::PI;

/// The amplitude |X(f)| of the samples `x` at times `t` (from `settle` on) at exactly `f`, by a
/// Hann-windowed discrete-time Fourier transform (no bin rounding: a difference between two
/// runs is not confused with leakage), amplitude-correct for a sine. The mean is removed first.
pub fn line_at(t: &[f64], x: &[f64], f: f64, settle: f64) -> f64 {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(x)
        .filter(|(t, _)| **t >= settle)
        .map(|(a, b)| (*a, *b))
        .collect();
    let n = pts.len();
    if n < 2 {
        return f64::NAN;
    }
    let mean = pts.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let (mut re, mut im, mut wsum) = (0.0, 0.0, 0.0);
    for (i, (t, x)) in pts.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * PI * i as f64 / (n - 1) as f64).cos();
        let ph = -2.0 * PI * f * t;
        re += w * (x - mean) * ph.cos();
        im += w * (x - mean) * ph.sin();
        wsum += w;
    }
    2.0 * re.hypot(im) / wsum
}

/// The acceleration amplitude 2 pi f |V(f)| of velocity samples `v` ([`line_at`]).
pub fn line_amplitude(t: &[f64], v: &[f64], f: f64, settle: f64) -> f64 {
    2.0 * PI * f * line_at(t, v, f, settle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_between_bins_reads_its_amplitude() {
        let dt = 1e-4;
        let t: Vec<f64> = (0..20_000).map(|k| k as f64 * dt).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| 0.7 * (2.0 * PI * 89.79 * t + 0.3).sin() + 2.0)
            .collect();
        let a = line_at(&t, &x, 89.79, 0.0);
        assert!((a - 0.7).abs() < 1e-3, "{a}");
        // Away from the line: nearly nothing.
        assert!(line_at(&t, &x, 135.0, 0.0) < 1e-3);
        let v: Vec<f64> = x.iter().map(|x| x / (2.0 * PI * 89.79)).collect();
        assert!((line_amplitude(&t, &v, 89.79, 0.0) - 0.7).abs() < 1e-3);
    }
}
