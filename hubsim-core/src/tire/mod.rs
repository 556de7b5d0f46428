//! Longitudinal tire models: one interface, seven models (DOMAIN.md §3, D5–D10).
//!
//! Every model answers the same three questions through [`LongitudinalTire`]:
//! * the longitudinal force `Fx` \[N\] at a slip κ (ISO sign, positive in traction), a normal load
//!   `Fz` \[N\], a friction scale from the road surface and, where the model has them, slip angle,
//!   camber and inflation pressure ([`TireInput`]);
//! * the slip stiffness `∂Fx/∂κ` at κ = 0 [N per unit slip];
//! * the peak `(κ_peak, Fx_peak)` in traction at a given load ([`Peak`]).
//!
//! ## How the road surface enters
//! `TireInput::mu_scale` is the surface's normalized friction μ_n (D11; 1.0 is the surface the
//! tire's parameters describe). On every model that has a separate peak parameter it scales the
//! peak friction and leaves the slip stiffness at the curve's origin unchanged (κ = 0, or
//! κ = −Sh where the model has a horizontal shift), as the Magic Formula scaling factor λμ does
//! (Pacejka 2012, §4.3.2: `Bx = Kxκ/(Cx·Dx)`): linear, stand, Pacejka '89, Magic Formula with
//! constants and MF 5.2/6.x. Burckhardt and the table have no separate peak parameter: there
//! the surface scales the whole curve. The friction scale is limited to
//! `μ_n ≤` [`MU_SCALE_MAX`] (below [`MU_SCALE_MIN`] there is no force) and the load to [`FZ_LIMIT_N`] (both reported by
//! [`InputLimits::check`]).
//!
//! ## Evaluation speed
//! The Magic Formula models (Pacejka '89, constants, MF 5.2/6.x) and Burckhardt evaluate
//! `atan`, `sin` and `exp` with inline polynomial kernels (within 4 units in the last place of
//! the standard library, checked by the tests) instead of library calls, and MF folds its
//! coefficient products once when it is built. Through [`Tire`], on x86-64 processors with
//! fused multiply–add (detected at run time) the kernels use it; the results then differ
//! from the portable form by a few units in the last place, far below any physical meaning.
//! The README's performance table gives the ns per evaluation (`cargo bench --bench
//! tire_models`).
//!
//! ## Out-of-range inputs
//! Each model has a documented valid range ([`InputLimits`]): slip beyond it is clamped to the
//! bound; loads above the model's maximum are extrapolated in proportion to load from the
//! maximum; `Fz ≤ 0` (a lifted wheel) gives `Fx = 0`. [`InputLimits::check`] tells a caller which
//! inputs were clamped, so that nothing is clamped without a trace.

mod burckhardt;
mod kernels;
mod linear;
mod magic;
pub mod mf;
mod pacejka89;
mod peak;
mod shape;
mod stand;
mod table;
pub mod tir;

pub use burckhardt::{BurckhardtParams, BurckhardtSet, BurckhardtTire};
pub use linear::{LinearParams, LinearTire};
pub use magic::{MagicParams, MagicSet, MagicTire};
pub use mf::{MfTire, MfVersion};
pub use pacejka89::{Pacejka89Params, Pacejka89Tire};
pub use peak::{find_peak, Peak};
pub use stand::{StandParams, StandTire};
pub use table::TableTire;

/// Largest surface friction scale a model evaluates; larger values are clamped to it.
pub const MU_SCALE_MAX: f64 = 4.0;

/// Smallest surface friction scale that transmits force; below it `Fx = 0` (no friction).
pub const MU_SCALE_MIN: f64 = 1e-6;

/// Largest normal load any model evaluates \[N\] (1000 t on one wheel): larger loads are
/// clamped to it, so that every finite input gives a finite force.
pub const FZ_LIMIT_N: f64 = 1e7;

/// What a tire model is given at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TireInput {
    /// Longitudinal slip κ [-], ISO 8855 sign (positive in traction).
    pub slip: f64,
    /// Normal load Fz \[N\] (≥ 0; ≤ 0 means the wheel is off the ground).
    pub fz_n: f64,
    /// Friction scale of the road surface, μ_n (D11) [-]; 1.0 = the tire's reference surface.
    pub mu_scale: f64,
    /// Slip angle α \[rad\] (combined slip, MF models only).
    pub alpha_rad: f64,
    /// Camber (inclination) angle γ \[rad\] (MF models only).
    pub camber_rad: f64,
    /// Inflation pressure \[Pa\]; `None` uses the tire's own (MF 6.x: `INFLPRES` or `NOMPRES`).
    pub pressure_pa: Option<f64>,
}

impl TireInput {
    /// Pure longitudinal slip on the reference surface, no slip angle, no camber, nominal pressure.
    pub fn new(slip: f64, fz_n: f64) -> Self {
        Self {
            slip,
            fz_n,
            mu_scale: 1.0,
            alpha_rad: 0.0,
            camber_rad: 0.0,
            pressure_pa: None,
        }
    }

    /// The same input on a surface with normalized friction `mu_scale`.
    pub fn with_mu(mut self, mu_scale: f64) -> Self {
        self.mu_scale = mu_scale;
        self
    }

    /// The same input with a slip angle \[rad\].
    pub fn with_alpha(mut self, alpha_rad: f64) -> Self {
        self.alpha_rad = alpha_rad;
        self
    }

    /// The same input with a camber angle \[rad\].
    pub fn with_camber(mut self, camber_rad: f64) -> Self {
        self.camber_rad = camber_rad;
        self
    }

    /// The same input with an inflation pressure \[Pa\].
    pub fn with_pressure(mut self, pressure_pa: f64) -> Self {
        self.pressure_pa = Some(pressure_pa);
        self
    }

    /// The same input at another slip.
    pub fn at_slip(mut self, slip: f64) -> Self {
        self.slip = slip;
        self
    }
}

/// Which optional inputs a model uses; the others are ignored by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities {
    /// Slip angle (combined-slip weighting).
    pub alpha: bool,
    /// Camber angle.
    pub camber: bool,
    /// Inflation pressure.
    pub pressure: bool,
}

/// The range inside which a model is evaluated as it stands (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputLimits {
    /// Smallest slip evaluated [-]; smaller slips are clamped to it.
    pub slip_min: f64,
    /// Largest slip evaluated [-]; larger slips are clamped to it.
    pub slip_max: f64,
    /// Largest load evaluated as it stands \[N\]; above it `Fx` grows in proportion to load, up to
    /// [`FZ_LIMIT_N`], above which the load is clamped.
    pub fz_max_n: f64,
    /// Slip-angle range \[rad\] (models that use slip angle).
    pub alpha_rad: (f64, f64),
    /// Camber range \[rad\] (models that use camber).
    pub camber_rad: (f64, f64),
    /// Pressure range \[Pa\] (models that use pressure).
    pub pressure_pa: (f64, f64),
}

impl InputLimits {
    /// Limits of a model that accepts slip in `[-1, 1]` at any load.
    pub const UNIT_SLIP: InputLimits = InputLimits {
        slip_min: -1.0,
        slip_max: 1.0,
        fz_max_n: FZ_LIMIT_N,
        alpha_rad: (f64::NEG_INFINITY, f64::INFINITY),
        camber_rad: (f64::NEG_INFINITY, f64::INFINITY),
        pressure_pa: (0.0, f64::INFINITY),
    };

    /// Which inputs lie outside the limits (and so are clamped or extrapolated).
    pub fn check(&self, input: &TireInput) -> Clamped {
        let outside = |x: f64, (lo, hi): (f64, f64)| x < lo || x > hi;
        Clamped {
            slip: outside(input.slip, (self.slip_min, self.slip_max)),
            fz: input.fz_n > self.fz_max_n,
            alpha: outside(input.alpha_rad, self.alpha_rad),
            camber: outside(input.camber_rad, self.camber_rad),
            pressure: input
                .pressure_pa
                .is_some_and(|p| outside(p, self.pressure_pa)),
            mu: input.mu_scale > MU_SCALE_MAX,
        }
    }
}

/// Which inputs of one evaluation were outside the model's limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Clamped {
    /// Slip was clamped to the valid range.
    pub slip: bool,
    /// Load was above the maximum and `Fx` was extrapolated in proportion to load.
    pub fz: bool,
    /// Slip angle was clamped.
    pub alpha: bool,
    /// Camber was clamped.
    pub camber: bool,
    /// Pressure was clamped.
    pub pressure: bool,
    /// The surface friction scale was above [`MU_SCALE_MAX`] and was clamped to it.
    pub mu: bool,
}

impl Clamped {
    /// True if anything was clamped.
    pub fn any(&self) -> bool {
        self.slip || self.fz || self.alpha || self.camber || self.pressure || self.mu
    }
}

/// The interface every longitudinal tire model implements.
///
/// `fx_n` is infallible and allocation-free; for every finite input it returns a finite force.
pub trait LongitudinalTire {
    /// Longitudinal force Fx \[N\] (positive forward, i.e. positive in traction).
    fn fx_n(&self, input: &TireInput) -> f64;

    /// Slip stiffness ∂Fx/∂κ at κ = 0 [N per unit slip], for the other inputs as given
    /// (`input.slip` is ignored).
    fn slip_stiffness_n(&self, input: &TireInput) -> f64;

    /// The range inside which the model is evaluated as it stands.
    fn limits(&self) -> InputLimits;

    /// Which optional inputs the model uses.
    fn capabilities(&self) -> Capabilities {
        Capabilities::default()
    }

    /// The traction peak (κ_peak, Fx_peak) for the other inputs as given, searched on
    /// `0 ≤ κ ≤ slip_max` (see [`find_peak`]).
    fn peak(&self, input: &TireInput) -> Peak {
        find_peak(
            |k| self.fx_n(&input.at_slip(k)),
            self.limits().slip_max.max(0.0),
        )
    }
}

/// Any of the tire models, dispatched without dynamic allocation.
///
/// The MF variant is much larger than the others (about 70 coefficients); it stays inline on
/// purpose: a stand holds four tires, built once, and the per-step evaluation then reads the
/// coefficients without a pointer indirection.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Tire {
    /// Linear slip slope, saturating smoothly (D5).
    Linear(LinearTire),
    /// Two-number stand model (D6).
    Stand(StandTire),
    /// Pacejka '89/'94 with b0…b13 (D7).
    Pacejka89(Pacejka89Tire),
    /// Magic Formula with constants B, C, D, E (D8).
    Magic(MagicTire),
    /// MF 5.2 / 6.1 / 6.2 from a `.tir` file (D9).
    Mf(MfTire),
    /// Burckhardt (D10).
    Burckhardt(BurckhardtTire),
    /// Table Fx(κ, Fz), bilinear.
    Table(TableTire),
}

impl Tire {
    /// The model's name as written in a TOML tire file (`model = "…"`), or `"mf"` for `.tir`.
    pub fn model_name(&self) -> &'static str {
        match self {
            Tire::Linear(_) => "linear",
            Tire::Stand(_) => "stand",
            Tire::Pacejka89(_) => "pacejka89",
            Tire::Magic(_) => "magic",
            Tire::Mf(_) => "mf",
            Tire::Burckhardt(_) => "burckhardt",
            Tire::Table(_) => "table",
        }
    }

    fn inner(&self) -> &dyn LongitudinalTire {
        match self {
            Tire::Linear(t) => t,
            Tire::Stand(t) => t,
            Tire::Pacejka89(t) => t,
            Tire::Magic(t) => t,
            Tire::Mf(t) => t,
            Tire::Burckhardt(t) => t,
            Tire::Table(t) => t,
        }
    }
}

/// The models that evaluate with the inline kernels, in either form ([`kernels`]).
pub(crate) trait KernelModel {
    /// `Fx` \[N\] with the kernels in the form `FUSED`.
    fn fx_n_with<const FUSED: bool>(&self, input: &TireInput) -> f64;
}

/// `t`'s force in the fused form where the processor has FMA, else in the portable one.
#[inline(always)]
fn kernel_fx_n<T: KernelModel>(t: &T, input: &TireInput) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if !kernels::PORTABLE_FUSED && kernels::has_fma() {
        // SAFETY: `has_fma` has just found FMA on this processor.
        return unsafe { fused_fx_n(t, input) };
    }
    t.fx_n_with::<{ kernels::PORTABLE_FUSED }>(input)
}

/// `t`'s force compiled for processors with fused multiply–add.
///
/// # Safety
/// The processor must have FMA ([`kernels::has_fma`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn fused_fx_n<T: KernelModel>(t: &T, input: &TireInput) -> f64 {
    t.fx_n_with::<true>(input)
}

impl LongitudinalTire for Tire {
    /// The model's force. On x86-64 processors with fused multiply–add the Magic Formula
    /// models use it (module docs, "Evaluation speed").
    #[inline]
    fn fx_n(&self, input: &TireInput) -> f64 {
        match self {
            Tire::Linear(t) => t.fx_n(input),
            Tire::Stand(t) => t.fx_n(input),
            Tire::Pacejka89(t) => kernel_fx_n(t, input),
            Tire::Magic(t) => kernel_fx_n(t, input),
            Tire::Mf(t) => kernel_fx_n(t, input),
            Tire::Burckhardt(t) => t.fx_n(input),
            Tire::Table(t) => t.fx_n(input),
        }
    }

    fn slip_stiffness_n(&self, input: &TireInput) -> f64 {
        self.inner().slip_stiffness_n(input)
    }

    fn limits(&self) -> InputLimits {
        self.inner().limits()
    }

    fn capabilities(&self) -> Capabilities {
        self.inner().capabilities()
    }

    fn peak(&self, input: &TireInput) -> Peak {
        self.inner().peak(input)
    }
}

/// Load-proportional extrapolation above a model's maximum load (module docs): evaluates
/// `fx_at(min(Fz, Fz_max))` and scales it by `Fz/Fz_max` when `Fz > Fz_max`.
#[inline]
pub(crate) fn with_load_cap(fz_n: f64, fz_max_n: f64, fx_at: impl Fn(f64) -> f64) -> f64 {
    // One call site, so that the model's evaluation is inlined here.
    let (fz_eval_n, scale) = if fz_n > fz_max_n {
        (fz_max_n, fz_n / fz_max_n)
    } else {
        (fz_n, 1.0)
    };
    fx_at(fz_eval_n) * scale
}

/// The normal load of `input`, limited to [`FZ_LIMIT_N`] (module docs).
#[inline]
pub(crate) fn fz_of(input: &TireInput) -> f64 {
    input.fz_n.min(FZ_LIMIT_N)
}

/// The surface friction scale of `input`, limited to [`MU_SCALE_MAX`] (module docs).
#[inline]
pub(crate) fn mu_of(input: &TireInput) -> f64 {
    input.mu_scale.min(MU_SCALE_MAX)
}

/// Clamps `x` into `[lo, hi]`; a NaN stays NaN so that the component stepping the tire sees it
/// and contains it (DESIGN.md §3), instead of a plausible force at a bound.
#[inline]
pub(crate) fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}
