//! Time alignment of two measured signals (DOMAIN.md §5: CAN-bus wheel speeds arrive later
//! than the dyno's signals and must be aligned before slip is computed).
//!
//! Both signals are resampled by linear interpolation onto a common grid over the time both
//! cover; the normalised cross-correlation of their deviations from their means is evaluated for
//! every lag up to `max_lag_s`, and the peak is refined by a parabola through the three best
//! lags. The delay `d` is positive when `b` lags `a`: `b(t) ≈ a(t − d)`.

use crate::error::{Error, Result};

/// The estimated delay.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Delay {
    /// `b` lags `a` by this much \[s\] (negative: `b` leads).
    pub delay_s: f64,
    /// Normalised correlation at the peak [-] (1 = identical shapes).
    pub correlation: f64,
    /// Grid step used \[s\].
    pub grid_s: f64,
}

/// Linear interpolation of `(t, x)` (times increasing) at `t0`.
pub fn interpolate(t: &[f64], x: &[f64], t0: f64) -> f64 {
    let k = t.partition_point(|&ti| ti <= t0);
    if k == 0 {
        return x[0];
    }
    if k >= t.len() {
        return x[t.len() - 1];
    }
    let (ta, tb) = (t[k - 1], t[k]);
    x[k - 1] + (x[k] - x[k - 1]) * (t0 - ta) / (tb - ta)
}

/// Estimates the delay of `b` against `a`, each given with its own increasing time stamps.
pub fn estimate_delay(
    t_a: &[f64],
    a: &[f64],
    t_b: &[f64],
    b: &[f64],
    max_lag_s: f64,
    grid_s: f64,
) -> Result<Delay> {
    let err = |reason: String| Error::InvalidParameter {
        field: "align".into(),
        value: max_lag_s,
        reason,
    };
    if t_a.len() < 10 || t_b.len() < 10 || a.len() != t_a.len() || b.len() != t_b.len() {
        return Err(err("each signal needs at least 10 samples".into()));
    }
    if !(grid_s > 0.0 && max_lag_s > 0.0) {
        return Err(err(
            "the grid step and the largest lag must be positive".into()
        ));
    }
    let start = t_a[0].max(t_b[0]);
    let end = t_a[t_a.len() - 1].min(t_b[t_b.len() - 1]);
    if end - start < 4.0 * max_lag_s {
        return Err(err(format!(
            "the signals overlap for {:.3} s; the search over ±{max_lag_s} s needs at least {:.3} s",
            (end - start).max(0.0),
            4.0 * max_lag_s
        )));
    }
    let n = ((end - start) / grid_s) as usize;
    if n > 5_000_000 {
        return Err(err(format!(
            "{n} grid points: use a coarser grid (--grid-ms) or a shorter window"
        )));
    }
    let ga: Vec<f64> = (0..n)
        .map(|k| interpolate(t_a, a, start + k as f64 * grid_s))
        .collect();
    let gb: Vec<f64> = (0..n)
        .map(|k| interpolate(t_b, b, start + k as f64 * grid_s))
        .collect();
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let (ma, mb) = (mean(&ga), mean(&gb));
    let da: Vec<f64> = ga.iter().map(|v| v - ma).collect();
    let db: Vec<f64> = gb.iter().map(|v| v - mb).collect();
    let lags = (max_lag_s / grid_s).round() as isize;
    let corr = |lag: isize| -> f64 {
        // Σ a(k)·b(k + lag) over the overlap, normalised by the two energies there.
        let (mut s, mut ea, mut eb) = (0.0, 0.0, 0.0);
        for k in 0..n as isize {
            let j = k + lag;
            if j < 0 || j >= n as isize {
                continue;
            }
            let (x, y) = (da[k as usize], db[j as usize]);
            s += x * y;
            ea += x * x;
            eb += y * y;
        }
        if ea > 0.0 && eb > 0.0 {
            s / (ea * eb).sqrt()
        } else {
            0.0
        }
    };
    let values: Vec<f64> = (-lags..=lags).map(corr).collect();
    let (best, &peak) = values
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.total_cmp(y.1))
        .ok_or_else(|| err("no lag to evaluate".into()))?;
    if peak <= 0.0 {
        return Err(err(
            "the signals do not correlate (flat, or unrelated): no delay can be estimated".into(),
        ));
    }
    let mut offset = 0.0;
    if best > 0 && best + 1 < values.len() {
        let (y0, y1, y2) = (values[best - 1], values[best], values[best + 1]);
        let den = y0 - 2.0 * y1 + y2;
        if den < 0.0 {
            offset = 0.5 * (y0 - y2) / den;
        }
    }
    Ok(Delay {
        delay_s: (best as f64 - lags as f64 + offset) * grid_s,
        correlation: peak,
        grid_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_known_delay_between_differently_sampled_signals() {
        // a: 100 Hz, b: 50 Hz, b = a delayed by 73 ms with an offset and a gain.
        let f = |t: f64| (0.7 * t).sin() + 0.4 * (2.3 * t).sin() + 0.2 * (5.1 * t).cos();
        let t_a: Vec<f64> = (0..3000).map(|k| f64::from(k) * 0.01).collect();
        let a: Vec<f64> = t_a.iter().map(|&t| f(t)).collect();
        let t_b: Vec<f64> = (0..1500).map(|k| f64::from(k) * 0.02 + 0.005).collect();
        let b: Vec<f64> = t_b.iter().map(|&t| 3.0 + 2.0 * f(t - 0.073)).collect();
        let d = estimate_delay(&t_a, &a, &t_b, &b, 0.5, 0.005).expect("delay");
        assert!((d.delay_s - 0.073).abs() < 0.002, "{d:?}");
        assert!(d.correlation > 0.99);
        let d = estimate_delay(&t_b, &b, &t_a, &a, 0.5, 0.005).expect("delay");
        assert!((d.delay_s + 0.073).abs() < 0.002, "{d:?}");
    }

    #[test]
    fn flat_or_short_signals_are_errors() {
        let t: Vec<f64> = (0..100).map(f64::from).collect();
        let flat = vec![1.0; 100];
        assert!(estimate_delay(&t, &flat, &t, &flat, 5.0, 0.5).is_err());
        assert!(estimate_delay(&t[..5], &flat[..5], &t, &flat, 1.0, 0.5).is_err());
    }
}
