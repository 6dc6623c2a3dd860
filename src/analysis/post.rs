//! Post-processing of time histories shared by the analyses: extrema, time means,
//! oscillation frequency.

/// Largest value of `x` (NaN-free input assumed; `None` when empty).
pub fn max(x: &[f64]) -> Option<f64> {
    x.iter().copied().reduce(f64::max)
}

/// Largest absolute value of `x`.
pub fn max_abs(x: &[f64]) -> Option<f64> {
    x.iter().map(|v| v.abs()).reduce(f64::max)
}

/// Time mean of x(t) over the sampled interval (trapezoidal rule).
pub fn time_mean(t: &[f64], x: &[f64]) -> Option<f64> {
    if t.len() < 2 || t.len() != x.len() {
        return None;
    }
    let span = t[t.len() - 1] - t[0];
    if span <= 0.0 {
        return None;
    }
    let area: f64 = t
        .windows(2)
        .zip(x.windows(2))
        .map(|(tw, xw)| 0.5 * (xw[0] + xw[1]) * (tw[1] - tw[0]))
        .sum();
    Some(area / span)
}

/// Frequency [Hz] from the times of successive extrema (peaks and troughs): each swing
/// between them is half a period. Unlike mean crossings this stays exact under Coulomb
/// friction, whose oscillation centre alternates from one half-cycle to the next. A swing
/// counts only when it exceeds `band`. `None` with fewer than two extrema.
pub fn extremum_frequency(t: &[f64], x: &[f64], band: f64) -> Option<f64> {
    extremum_swings(t, x, band).map(|(f, _)| f)
}

/// [`extremum_frequency`] and the number of half-cycles (swings) it was measured over: one
/// swing is two extrema, not yet an oscillation (a relaxation with a dip at its start).
pub fn extremum_swings(t: &[f64], x: &[f64], band: f64) -> Option<(f64, usize)> {
    if t.len() < 3 {
        return None;
    }
    // candidate extrema: slope sign changes, refined by a parabola through 3 samples
    let mut ext: Vec<(f64, f64)> = Vec::new();
    for k in 1..t.len() - 1 {
        let (a, b, c) = (x[k - 1], x[k], x[k + 1]);
        let is_max = b >= a && b > c;
        let is_min = b <= a && b < c;
        if !(is_max || is_min) {
            continue;
        }
        let denom = a - 2.0 * b + c;
        let shift = if denom != 0.0 {
            0.5 * (a - c) / denom
        } else {
            0.0
        };
        let tk = t[k] + shift.clamp(-1.0, 1.0) * 0.5 * (t[k + 1] - t[k - 1]);
        let xk = b - 0.25 * (a - c) * shift;
        match ext.last() {
            // keep alternating extrema whose swing exceeds the band; merge the rest
            Some(&(_, xl)) if (xk - xl).abs() <= band => {}
            Some(&(_, xl))
                if ext.len() >= 2 && (xk - xl).signum() == (xl - ext[ext.len() - 2].1).signum() =>
            {
                let n = ext.len();
                ext[n - 1] = (tk, xk);
            }
            _ => ext.push((tk, xk)),
        }
    }
    // the first entry is only a reference level if the signal starts at rest
    if ext.len() < 2 {
        return None;
    }
    let n = ext.len() - 1;
    Some((n as f64 / (2.0 * (ext[n].0 - ext[0].0)), n))
}

/// Relative deviation (ours − reference) / reference, in percent.
pub fn deviation_percent(ours: f64, reference: f64) -> f64 {
    100.0 * (ours - reference) / reference
}

/// Largest sliding mean of v(s) over windows of `window` metres (EN 14363's 2 m mean of
/// Y/Q and ΣY); trapezoidal weights; NaN when the run is shorter than one window.
pub fn sliding_mean_max(s: &[f64], v: &[f64], window: f64) -> f64 {
    let n = s.len().min(v.len());
    if n < 2 || s[n - 1] - s[0] < window {
        return f64::NAN;
    }
    let mut cum = vec![0.0; n];
    for k in 1..n {
        cum[k] = cum[k - 1] + 0.5 * (v[k] + v[k - 1]) * (s[k] - s[k - 1]);
    }
    let (mut best, mut a) = (f64::NEG_INFINITY, 0usize);
    for b in 1..n {
        while a + 1 < b && s[b] - s[a + 1] >= window {
            a += 1;
        }
        let len = s[b] - s[a];
        if len >= window {
            best = best.max((cum[b] - cum[a]) / len);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a frequency estimator biased by the sampling or by a decaying amplitude.
    #[test]
    fn frequency_of_decaying_cosine() {
        let f = 3.34;
        let t: Vec<f64> = (0..4000).map(|k| k as f64 * 5e-4).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| 0.02 + 0.02 * (-0.8 * t).exp() * (2.0 * std::f64::consts::PI * f * t).cos())
            .collect();
        let est = extremum_frequency(&t, &x, 1e-4).unwrap();
        assert!((est - f).abs() < 1e-3 * f, "{est}");
        let mean = time_mean(&t, &x).unwrap();
        assert!((mean - 0.02).abs() < 1e-3);
        assert_eq!(max(&[1.0, 3.0, 2.0]), Some(3.0));
        assert_eq!(max_abs(&[1.0, -3.0, 2.0]), Some(3.0));
    }

    /// Catches a frequency biased by Coulomb friction: the exact solution of a linear
    /// oscillator with dry friction has half-cycles of π/ω about alternating centres ±F/k.
    #[test]
    fn extremum_frequency_of_coulomb_oscillator() {
        let (w, fk, a0) = (2.0 * std::f64::consts::PI * 2.94, 0.00096, 0.0054);
        let half = std::f64::consts::PI / w;
        let mut t = Vec::new();
        let mut x = Vec::new();
        let (mut amp, mut sign) = (a0, 1.0);
        let mut k = 0;
        while amp > fk && k < 8 {
            // half-cycle about centre -sign·fk starting at the extremum sign·(amp)
            let c = -sign * fk;
            for s in 0..200 {
                let tau = s as f64 / 200.0 * half;
                t.push(k as f64 * half + tau);
                x.push(c + (sign * amp - c) * (w * tau).cos());
            }
            amp -= 2.0 * fk;
            sign = -sign;
            k += 1;
        }
        let est = extremum_frequency(&t, &x, 1e-5).unwrap();
        assert!((est - 2.94).abs() < 5e-3, "{est}");
    }

    /// Catches counting jitter inside the band as oscillation.
    #[test]
    fn no_frequency_without_oscillation() {
        let t: Vec<f64> = (0..100).map(|k| k as f64).collect();
        let x: Vec<f64> = t.iter().map(|k| 1e-6 * (k * 1.7).sin()).collect();
        assert!(extremum_frequency(&t, &x, 1e-3).is_none());
    }
}
