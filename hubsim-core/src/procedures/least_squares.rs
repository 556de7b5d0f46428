//! Ordinary least squares for the identification procedures: `y ≈ X·c` with a handful of
//! regressors, the coefficients' standard errors from the residual variance, and the residuals
//! (so that every identified value comes with an uncertainty and a plot a person can check).

use crate::error::{Error, Result};

/// A fitted linear model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LinearFit {
    /// Coefficients, in the order of the regressors.
    pub coefficients: Vec<f64>,
    /// Their standard errors.
    pub std_errors: Vec<f64>,
    /// Their covariance matrix.
    pub covariance: Vec<Vec<f64>>,
    /// `y − X·c` per point.
    pub residuals: Vec<f64>,
    /// RMS of the residuals.
    pub rms_residual: f64,
    /// The share of the variance of `y` (about its mean) the fit explains, `1 − SSres/SStot`
    /// (1 for a perfect fit; 0 or less when it explains nothing, as a fit through the origin
    /// can be worse than the mean).
    pub r_squared: f64,
}

/// Fits `y ≈ Σ_k c_k·x_k` for the regressor columns `columns` (each as long as `y`).
///
/// Errors: fewer points than twice the regressors plus one, non-finite values, or regressors
/// that do not determine the coefficients (a singular normal matrix). `what` names the fit in
/// the message.
pub fn fit(columns: &[&[f64]], y: &[f64], what: &str) -> Result<LinearFit> {
    let p = columns.len();
    let n = y.len();
    let err = |reason: String| Error::Data {
        what: what.into(),
        reason,
    };
    if p == 0 || columns.iter().any(|c| c.len() != n) {
        return Err(err("regressors and data differ in length".into()));
    }
    if n < 2 * p + 1 {
        return Err(err(format!(
            "{n} usable points; the fit of {p} coefficient(s) needs at least {}",
            2 * p + 1
        )));
    }
    if y.iter()
        .chain(columns.iter().flat_map(|c| c.iter()))
        .any(|v| !v.is_finite())
    {
        return Err(err("a value is not finite".into()));
    }
    let scale = unit_rms_scales(columns);
    let (a, b) = scaled_normal_equations(columns, y, &scale);
    let inv = invert(&a).ok_or_else(|| {
        err(
            "the data do not determine the coefficients (the regressors are not independent)"
                .into(),
        )
    })?;
    let c_scaled: Vec<f64> = (0..p)
        .map(|j| (0..p).map(|k| inv[j][k] * b[k]).sum())
        .collect();
    let coefficients: Vec<f64> = (0..p).map(|j| c_scaled[j] / scale[j]).collect();
    let residuals: Vec<f64> = (0..n)
        .map(|i| y[i] - (0..p).map(|j| coefficients[j] * columns[j][i]).sum::<f64>())
        .collect();
    let ss: f64 = residuals.iter().map(|r| r * r).sum();
    let var = ss / (n - p) as f64;
    let covariance: Vec<Vec<f64>> = (0..p)
        .map(|j| {
            (0..p)
                .map(|k| var * inv[j][k] / (scale[j] * scale[k]))
                .collect()
        })
        .collect();
    let std_errors: Vec<f64> = (0..p).map(|j| covariance[j][j].sqrt()).collect();
    if !ss.is_finite()
        || coefficients
            .iter()
            .chain(&std_errors)
            .any(|v| !v.is_finite())
    {
        return Err(err(
            "the data do not determine the coefficients: the fit overflows (values too large, or the regressors nearly dependent)"
                .into(),
        ));
    }
    Ok(LinearFit {
        r_squared: r_squared(y, ss),
        coefficients,
        std_errors,
        covariance,
        rms_residual: (ss / n as f64).sqrt(),
        residuals,
    })
}

/// The scale of each column to unit RMS, so that the normal equations are well conditioned
/// (1 for a column of zeros).
fn unit_rms_scales(columns: &[&[f64]]) -> Vec<f64> {
    columns
        .iter()
        .map(|c| {
            let rms = (c.iter().map(|v| v * v).sum::<f64>() / c.len().max(1) as f64).sqrt();
            if rms > 0.0 {
                rms
            } else {
                1.0
            }
        })
        .collect()
}

/// The normal equations `(XᵀX)·c = Xᵀy` of the columns divided by `scale`.
fn scaled_normal_equations(
    columns: &[&[f64]],
    y: &[f64],
    scale: &[f64],
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let p = columns.len();
    let mut a = vec![vec![0.0; p]; p];
    let mut b = vec![0.0; p];
    for (i, yi) in y.iter().enumerate() {
        for j in 0..p {
            let xj = columns[j][i] / scale[j];
            b[j] += xj * yi;
            for k in 0..p {
                a[j][k] += xj * columns[k][i] / scale[k];
            }
        }
    }
    (a, b)
}

/// `1 − ss/SStot` with SStot the sum of squares of `y` about its mean (1 for an exact fit of
/// a constant `y`, 0 for an inexact one).
fn r_squared(y: &[f64], ss: f64) -> f64 {
    let mean_y = y.iter().sum::<f64>() / y.len().max(1) as f64;
    let ss_tot: f64 = y.iter().map(|v| (v - mean_y).powi(2)).sum();
    if ss_tot > 0.0 {
        1.0 - ss / ss_tot
    } else if ss == 0.0 {
        1.0
    } else {
        0.0
    }
}

/// [`fit`], then refitted without the points whose residual exceeds 3 robust standard
/// deviations (1.4826 × the median absolute residual), up to three times: spikes in measured
/// signals do not pull the fit. Returns the fit and which points it kept.
pub fn fit_robust(columns: &[&[f64]], y: &[f64], what: &str) -> Result<(LinearFit, Vec<bool>)> {
    let n = y.len();
    let mut keep = vec![true; n];
    let mut current = fit(columns, y, what)?;
    for _ in 0..3 {
        let mut abs: Vec<f64> = current.residuals.iter().map(|r| r.abs()).collect();
        abs.sort_by(f64::total_cmp);
        let sigma = 1.4826 * abs[abs.len() / 2];
        if sigma == 0.0 {
            break;
        }
        // Residuals of the points kept so far, mapped back to all points.
        let mut changed = false;
        let mut k = 0;
        for flag in keep.iter_mut() {
            if *flag {
                if current.residuals[k].abs() > 3.0 * sigma {
                    *flag = false;
                    changed = true;
                }
                k += 1;
            }
        }
        if !changed {
            break;
        }
        let cols: Vec<Vec<f64>> = columns
            .iter()
            .map(|c| (0..n).filter(|&i| keep[i]).map(|i| c[i]).collect())
            .collect();
        let refs: Vec<&[f64]> = cols.iter().map(Vec::as_slice).collect();
        let ys: Vec<f64> = (0..n).filter(|&i| keep[i]).map(|i| y[i]).collect();
        current = fit(&refs, &ys, what)?;
    }
    Ok((current, keep))
}

/// Gauss–Jordan inverse with partial pivoting; `None` if singular.
fn invert(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let p = a.len();
    let mut m: Vec<Vec<f64>> = a
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let mut r = row.clone();
            r.extend((0..p).map(|j| f64::from(u8::from(i == j))));
            r
        })
        .collect();
    let norm = a
        .iter()
        .flat_map(|r| r.iter())
        .fold(0.0f64, |x, v| x.max(v.abs()));
    for col in 0..p {
        let pivot = (col..p).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[pivot][col].abs() <= 1e-12 * norm.max(1e-300) {
            return None;
        }
        m.swap(col, pivot);
        let d = m[col][col];
        for v in m[col].iter_mut() {
            *v /= d;
        }
        for r in 0..p {
            if r != col {
                let f = m[r][col];
                if f != 0.0 {
                    for k in 0..2 * p {
                        m[r][k] -= f * m[col][k];
                    }
                }
            }
        }
    }
    Some(m.into_iter().map(|r| r[p..].to_vec()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r_squared_is_the_share_of_the_variance_explained() {
        let x: Vec<f64> = (0..20).map(f64::from).collect();
        let ones = vec![1.0; 20];
        // y = 1 + 2x exactly: all of it.
        let y: Vec<f64> = x.iter().map(|x| 1.0 + 2.0 * x).collect();
        assert!((fit(&[&ones, &x], &y, "t").expect("fit").r_squared - 1.0).abs() < 1e-12);
        // y = ±1 alternating, hardly related to x: R² = (Σ(x − x̄)·y)²/(Σ(x − x̄)²·Σy²)
        // = (−10)²/(665·20) = 0.00752.
        let y: Vec<f64> = (0..20)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let r2 = fit(&[&ones, &x], &y, "t").expect("fit").r_squared;
        assert!((r2 - 100.0 / 13_300.0).abs() < 1e-12, "{r2}");
    }

    #[test]
    fn recovers_a_line_and_its_standard_error() {
        // y = 2 + 3x with alternating ±0.1: the slope's standard error from the textbook formula
        // σ/√Σ(x − x̄)² with σ² = Σr²/(n − 2).
        let x: Vec<f64> = (0..21).map(f64::from).collect();
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, v)| 2.0 + 3.0 * v + if i % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let ones = vec![1.0; x.len()];
        let f = fit(&[&ones, &x], &y, "line").expect("fit");
        assert!((f.coefficients[1] - 3.0).abs() < 1e-3, "{f:?}");
        assert!((f.coefficients[0] - 2.0).abs() < 0.02, "{f:?}");
        let ss: f64 = f.residuals.iter().map(|r| r * r).sum();
        let sxx: f64 = x.iter().map(|v| (v - 10.0).powi(2)).sum();
        let se = (ss / 19.0 / sxx).sqrt();
        assert!(
            (f.std_errors[1] - se).abs() < 1e-12,
            "{} vs {se}",
            f.std_errors[1]
        );
    }

    #[test]
    fn too_few_points_and_dependent_regressors_are_errors() {
        let x = [1.0, 2.0];
        assert!(fit(&[&x], &[1.0, 2.0], "t").is_err());
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let twice: Vec<f64> = x.iter().map(|v| 2.0 * v).collect();
        let e = fit(&[&x, &twice], &x, "t").expect_err("singular");
        assert!(e.to_string().contains("independent"), "{e}");
    }
}
