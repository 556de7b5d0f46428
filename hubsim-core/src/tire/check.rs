//! The check that a tire built from a file gives sane forces everywhere it may be evaluated:
//! a tire whose coefficients are each finite can still give an infinite, NaN or absurd force
//! (a product of large coefficients overflows, a scale factor reverses the sign), and the
//! per-step evaluation cannot report it. So a file's tire is evaluated once, when it is built,
//! on a grid over its inputs ([`check_forces`]), and refused at the first point that fails.
//!
//! ## The grid
//! * slip κ: 0, ±0.001, ±0.01, ±0.02, ±0.05, ±0.1, ±0.15, ±0.2, ±0.3, ±0.5, ±0.7, ±1 and the
//!   model's own bounds;
//! * load Fz: 0, 1 % … 300 % of the nominal load, the model's maximum load, 1.5 times it and
//!   [`FZ_LIMIT_N`] (the largest load any model evaluates);
//! * surface μ_n: 0.05, 0.1, 0.3, 0.5, 0.8, 1.0 and 1.2 (ice to a dry high-grip test track) at
//!   α = γ = 0 and the tire's own pressure; 0.05, 1.0 and 1.2 at the other combinations below;
//! * slip angle, camber and pressure (where the model uses them): 0 (or the tire's own
//!   pressure), each bound of the model's range (within ±π/2 for the angles) and the corners
//!   where both angles are at a bound.
//!
//! ## What a force must be
//! Finite, and `|Fx| ≤` [`FX_PER_FZ_MAX`]` · max(1, μ_n) · Fz + 1 N`: rubber on a road gives
//! friction coefficients of 0.05 (ice) to about 1.2 (dry asphalt), racing slicks reach about
//! 1.8; 3 leaves room for every published tire and for the vertical shift, and a force beyond
//! it means the coefficients are wrong (a typo, a unit error). The 1 N allows for a tire at
//! (nearly) no load. At α = 0 and γ = 0 the slip stiffness must also be finite and not
//! negative: a negative one means the force opposes the slip (traction that brakes).

use super::model::{LongitudinalTire, TireInput, FZ_LIMIT_N};

/// Largest friction coefficient `|Fx|/Fz` a tire may show on its reference surface (μ_n ≤ 1)
/// on the check's grid (module docs).
pub const FX_PER_FZ_MAX: f64 = 3.0;

/// The surfaces of the grid (μ_n).
const MU_GRID: [f64; 7] = [0.05, 0.1, 0.3, 0.5, 0.8, 1.0, 1.2];

/// The surfaces of the grid at slip angle, camber or pressure other than 0 / the tire's own.
const MU_EXTREMES: [f64; 3] = [0.05, 1.0, 1.2];

/// The loads of the grid as fractions of the nominal load.
const LOAD_FRACTIONS: [f64; 11] = [0.0, 0.01, 0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0];

/// The positive slips of the grid (each also negative): dense where the curve rises and
/// peaks, sparse where it slides.
const SLIPS: [f64; 11] = [0.001, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.7, 1.0];

/// The first point of the grid at which a tire's force (or slip stiffness) is not sane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceFault {
    /// The input at that point.
    pub input: TireInput,
    /// What the tire gave there \[N\] (or \[N per unit slip\] for the slip stiffness).
    pub value: f64,
    /// Which quantity failed.
    pub kind: FaultKind,
}

/// What was wrong at a [`ForceFault`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// The force is infinite or NaN.
    NotFinite,
    /// `|Fx|` exceeds the bound of the module docs.
    TooLarge,
    /// The slip stiffness at κ = 0 is infinite, NaN or negative.
    SlipStiffness,
}

impl std::fmt::Display for ForceFault {
    /// `the force Fx is infinite (the formula overflows) at κ = 0.05, Fz = 4000 N, …` on one
    /// line.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let i = &self.input;
        let at = format!(
            "κ = {}, Fz = {} N, μ_n = {}, α = {} rad, γ = {} rad{}",
            fmt_value(i.slip),
            fmt_value(i.fz_n),
            fmt_value(i.mu_scale),
            fmt_value(i.alpha_rad),
            fmt_value(i.camber_rad),
            i.pressure_pa
                .map_or(String::new(), |p| format!(", p = {} Pa", fmt_value(p)))
        );
        let v = self.value;
        let shown = if v.is_nan() {
            "undefined (the formula gives 0/0 or ∞ − ∞)".to_string()
        } else if v.is_infinite() {
            let sign = if v < 0.0 { "minus " } else { "" };
            format!("{sign}infinite (the formula overflows)")
        } else {
            format!("{} N", fmt_sig(v))
        };
        match self.kind {
            FaultKind::NotFinite => write!(f, "the force Fx is {shown} at {at}"),
            FaultKind::TooLarge => write!(
                f,
                "the force is Fx = {shown} at {at}: more than {FX_PER_FZ_MAX}·max(1, μ_n)·Fz + 1 N = {} N, no tire grips that much",
                fmt_sig(force_bound_n(i))
            ),
            FaultKind::SlipStiffness if v.is_finite() => write!(
                f,
                "the slip stiffness is {} N per unit slip at {at}: it must not be negative (a negative one makes the force oppose the slip)",
                fmt_sig(v)
            ),
            FaultKind::SlipStiffness => write!(
                f,
                "the slip stiffness is {shown} at {at}: it must be finite and not negative"
            ),
        }
    }
}

/// A number for a message: plain for ordinary magnitudes, in exponent form for very large or
/// very small ones (`1e308`, not 309 digits); `∞`, `−∞` and `undefined` for the others.
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v.is_nan() {
        return "undefined".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "∞" } else { "−∞" }.into();
    }
    if v.is_finite() && a != 0.0 && !(1e-4..1e7).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A computed number for a message, to 6 significant digits (`-122.263`, `1.1739e308`).
pub fn fmt_sig(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() || a == 0.0 || !(1e-4..1e7).contains(&a) {
        return fmt_value(v);
    }
    let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The largest `|Fx|` allowed at `input` (module docs).
fn force_bound_n(input: &TireInput) -> f64 {
    FX_PER_FZ_MAX * input.mu_scale.max(1.0) * input.fz_n.max(0.0) + 1.0
}

/// Evaluates `tire` on the grid of the module docs, the loads relative to `fz_nominal_n`
/// (the file's nominal load; a passenger-car wheel load, 4000 N, for models without one), and
/// returns the first point at which the force or the slip stiffness is not sane.
pub fn check_forces(
    tire: &dyn LongitudinalTire,
    fz_nominal_n: f64,
) -> std::result::Result<(), ForceFault> {
    let slips = slip_grid(tire);
    let loads = load_grid(tire, fz_nominal_n);
    for (i, base) in corner_inputs(tire).into_iter().enumerate() {
        // Every surface at α = γ = 0 and the tire's own pressure; the extreme surfaces (where
        // the friction scale acts most) at the other corners, to keep the check quick.
        let mus: &[f64] = if i == 0 { &MU_GRID } else { &MU_EXTREMES };
        for &fz_n in &loads {
            for &mu in mus {
                let at = TireInput {
                    fz_n,
                    mu_scale: mu,
                    ..base
                };
                check_stiffness(tire, &at)?;
                for &slip in &slips {
                    check_point(tire, &at.at_slip(slip))?;
                }
            }
        }
    }
    Ok(())
}

/// The force at one point of the grid.
fn check_point(
    tire: &dyn LongitudinalTire,
    input: &TireInput,
) -> std::result::Result<(), ForceFault> {
    let fx_n = tire.fx_n(input);
    let kind = if !fx_n.is_finite() {
        FaultKind::NotFinite
    } else if fx_n.abs() > force_bound_n(input) {
        FaultKind::TooLarge
    } else {
        return Ok(());
    };
    Err(ForceFault {
        input: *input,
        value: fx_n,
        kind,
    })
}

/// The slip stiffness at one load and surface, at α = 0 and γ = 0 only (at a large slip angle
/// the combined-slip weighting may legitimately be small or of either sign).
fn check_stiffness(
    tire: &dyn LongitudinalTire,
    input: &TireInput,
) -> std::result::Result<(), ForceFault> {
    if input.alpha_rad != 0.0 || input.camber_rad != 0.0 || input.pressure_pa.is_some() {
        return Ok(());
    }
    let k = tire.slip_stiffness_n(&input.at_slip(0.0));
    if k.is_finite() && k >= 0.0 {
        return Ok(());
    }
    Err(ForceFault {
        input: input.at_slip(0.0),
        value: k,
        kind: FaultKind::SlipStiffness,
    })
}

/// κ = 0, ± the slips of [`SLIPS`] and the model's bounds (if within ±10).
fn slip_grid(tire: &dyn LongitudinalTire) -> Vec<f64> {
    let limits = tire.limits();
    let mut slips = vec![0.0];
    slips.extend(SLIPS.iter().flat_map(|s| [-s, *s]));
    slips.extend(
        [limits.slip_min, limits.slip_max]
            .into_iter()
            .filter(|s| s.is_finite() && s.abs() <= 10.0),
    );
    slips
}

/// Loads relative to the nominal load, the model's maximum, 1.5 times it, and the limit.
fn load_grid(tire: &dyn LongitudinalTire, fz_nominal_n: f64) -> Vec<f64> {
    let fz_max_n = tire.limits().fz_max_n;
    let mut loads: Vec<f64> = LOAD_FRACTIONS.iter().map(|f| f * fz_nominal_n).collect();
    loads.extend(
        [fz_max_n, 1.5 * fz_max_n]
            .into_iter()
            .filter(|f| f.is_finite() && *f > 0.0 && *f < FZ_LIMIT_N),
    );
    loads.push(FZ_LIMIT_N);
    loads
}

/// The slip-angle, camber and pressure combinations of the grid (κ and Fz are set later).
fn corner_inputs(tire: &dyn LongitudinalTire) -> Vec<TireInput> {
    let caps = tire.capabilities();
    let limits = tire.limits();
    let bounds = |(lo, hi): (f64, f64), used: bool| -> Vec<f64> {
        let half_pi = std::f64::consts::FRAC_PI_2;
        if !used {
            return Vec::new();
        }
        [lo.max(-half_pi), hi.min(half_pi)]
            .into_iter()
            .filter(|v| *v != 0.0)
            .collect()
    };
    let alphas = bounds(limits.alpha_rad, caps.alpha);
    let cambers = bounds(limits.camber_rad, caps.camber);
    let base = TireInput::new(0.0, 0.0);
    let mut inputs = vec![base];
    inputs.extend(alphas.iter().map(|&a| base.with_alpha(a)));
    inputs.extend(cambers.iter().map(|&g| base.with_camber(g)));
    for &a in &alphas {
        inputs.extend(cambers.iter().map(|&g| base.with_alpha(a).with_camber(g)));
    }
    if caps.pressure {
        let (lo, hi) = limits.pressure_pa;
        inputs.extend(
            [lo, hi]
                .into_iter()
                .filter(|p| p.is_finite() && *p > 0.0)
                .map(|p| base.with_pressure(p)),
        );
    }
    inputs
}
