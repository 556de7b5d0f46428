//! Rolling-resistance torque of one wheel: a constant coefficient, the SAE J2452 pressure–load–
//! speed form, or the Magic Formula `QSY` form from a `.tir` file.
//!
//! Every form is smooth through zero speed: the torque is multiplied by `tanh(v/v_s)` with
//! `v_s` = [`V_SMOOTH_MPS`], so that it vanishes at standstill (a wheel at rest on the flat is
//! not pushed backwards) and changes sign without a jump (no chatter when creeping).
//!
//! Sign: the returned torque opposes the rolling direction (negative for forward rolling).

use serde::Deserialize;

use crate::error::{check_positive, check_range, Result};

/// Speed scale of the smooth sign [m/s]: at 0.1 m/s the torque has 76 % of its rolling value,
/// at 0.3 m/s 99.5 %.
pub const V_SMOOTH_MPS: f64 = 0.1;

/// What the rolling-resistance models need at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollingInput {
    /// Forward speed of the wheel centre [m/s].
    pub v_mps: f64,
    /// Normal load \[N\].
    pub fz_n: f64,
    /// Longitudinal force \[N\] (QSY2 term).
    pub fx_n: f64,
    /// Radius at which the rolling-resistance force acts \[m\] (constant and J2452 forms).
    pub r_m: f64,
    /// Inflation pressure \[Pa\]; `None` uses the model's own.
    pub pressure_pa: Option<f64>,
    /// Camber \[rad\] (QSY5, QSY6 terms).
    pub camber_rad: f64,
}

/// Parameters as written under `[rolling_resistance]` of a TOML tire file.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum RollingResistanceParams {
    /// `F = c_rr·Fz`.
    Constant {
        /// Rolling-resistance coefficient c_rr [-] (passenger car tires ≈ 0.007–0.012).
        coefficient: f64,
    },
    /// SAE J2452: `F = P^α · Fz^β · (a + b·V + c·V²)` with P in kPa, Fz in N, V in km/h, F in N.
    SaeJ2452 {
        /// Pressure exponent α [-].
        alpha: f64,
        /// Load exponent β [-].
        beta: f64,
        /// Constant term a.
        a: f64,
        /// Speed term b [1/(km/h)].
        b: f64,
        /// Speed-squared term c [1/(km/h)²].
        c: f64,
        /// Inflation pressure used when the input gives none \[kPa\].
        pressure_kpa: f64,
    },
    /// The `QSY` coefficients of the tire's own `.tir` file.
    Mf,
}

impl RollingResistanceParams {
    /// Validates the constant and J2452 forms (the MF form is validated with its file).
    pub fn validate(&self) -> Result<()> {
        match *self {
            RollingResistanceParams::Constant { coefficient } => {
                check_range("rolling_resistance.coefficient", coefficient, 0.0, 0.1)
            }
            RollingResistanceParams::SaeJ2452 {
                alpha,
                beta,
                a,
                b,
                c,
                pressure_kpa,
            } => {
                check_range("rolling_resistance.alpha", alpha, -2.0, 2.0)?;
                check_range("rolling_resistance.beta", beta, 0.0, 2.0)?;
                check_range("rolling_resistance.a", a, -1e3, 1e3)?;
                check_range("rolling_resistance.b", b, -1e3, 1e3)?;
                check_range("rolling_resistance.c", c, -1e3, 1e3)?;
                check_positive("rolling_resistance.pressure_kpa", pressure_kpa)
            }
            RollingResistanceParams::Mf => Ok(()),
        }
    }
}

/// The Magic Formula rolling-resistance coefficients of a `.tir` file (Pacejka 2012, eq. 4.E70
/// for MF 6.1; the MF 5.2 form is the same with `QSY5…QSY8` absent and the load exponent 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QsyParams {
    /// True for MF 6.x (pressure term and load exponent QSY7).
    pub six: bool,
    /// QSY1 … QSY8.
    pub qsy: [f64; 8],
    /// λMy.
    pub lmy: f64,
    /// FNOMIN \[N\].
    pub fnomin_n: f64,
    /// UNLOADED_RADIUS \[m\].
    pub unloaded_radius_m: f64,
    /// LONGVL [m/s].
    pub longvl_mps: f64,
    /// NOMPRES \[Pa\] (MF 6.x).
    pub nompres_pa: f64,
}

impl QsyParams {
    /// |My| [N·m] by 4.E70:
    /// `Fz0·R0·(QSY1 + QSY2·Fx/Fz0 + QSY3·|V/V0| + QSY4·(V/V0)⁴ + (QSY5 + QSY6·Fz/Fz0)·γ²)
    ///  ·(Fz/Fz0)^QSY7·(p/p0)^QSY8·λMy`.
    fn magnitude_nm(&self, input: &RollingInput) -> f64 {
        let q = &self.qsy;
        let fz0 = self.fnomin_n;
        let v_ratio = input.v_mps / self.longvl_mps;
        let v4 = v_ratio * v_ratio * v_ratio * v_ratio;
        let gamma2 = input.camber_rad * input.camber_rad;
        let load_ratio = input.fz_n / fz0;
        let poly = q[0]
            + q[1] * input.fx_n / fz0
            + q[2] * v_ratio.abs()
            + q[3] * v4
            + (q[4] + q[5] * load_ratio) * gamma2;
        let pressure_term = match (self.six, input.pressure_pa) {
            (true, Some(p)) if q[7] != 0.0 => (p / self.nompres_pa).powf(q[7]),
            _ => 1.0,
        };
        let load_term = if q[6] == 1.0 {
            load_ratio
        } else {
            load_ratio.powf(q[6])
        };
        fz0 * self.unloaded_radius_m * poly * load_term * pressure_term * self.lmy
    }
}

/// A validated rolling-resistance model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RollingResistance {
    /// `F = c_rr·Fz`.
    Constant {
        /// c_rr [-].
        coefficient: f64,
    },
    /// SAE J2452 (see [`RollingResistanceParams::SaeJ2452`]).
    SaeJ2452 {
        /// α, β, a, b, c.
        coefficients: [f64; 5],
        /// Default pressure \[kPa\].
        pressure_kpa: f64,
    },
    /// MF QSY form.
    Mf(QsyParams),
}

impl RollingResistance {
    /// Builds the model; `qsy` supplies the coefficients for the MF form.
    pub fn new(params: &RollingResistanceParams, qsy: Option<&QsyParams>) -> Result<Self> {
        params.validate()?;
        Ok(match *params {
            RollingResistanceParams::Constant { coefficient } => {
                RollingResistance::Constant { coefficient }
            }
            RollingResistanceParams::SaeJ2452 {
                alpha,
                beta,
                a,
                b,
                c,
                pressure_kpa,
            } => RollingResistance::SaeJ2452 {
                coefficients: [alpha, beta, a, b, c],
                pressure_kpa,
            },
            RollingResistanceParams::Mf => match qsy {
                Some(q) => RollingResistance::Mf(*q),
                None => {
                    return Err(crate::Error::InvalidSetting {
                        field: "rolling_resistance.model".into(),
                        reason: "`mf` needs a .tir tire (its QSY coefficients)".into(),
                    })
                }
            },
        })
    }

    /// Rolling-resistance torque about the axle [N·m], opposing the rolling direction, smooth
    /// through zero speed. Zero for `Fz ≤ 0`.
    pub fn torque_nm(&self, input: &RollingInput) -> f64 {
        if input.fz_n <= 0.0 {
            return 0.0;
        }
        let magnitude_nm = match *self {
            RollingResistance::Constant { coefficient } => coefficient * input.fz_n * input.r_m,
            RollingResistance::SaeJ2452 {
                coefficients: [alpha, beta, a, b, c],
                pressure_kpa,
            } => {
                let p_kpa = input.pressure_pa.map_or(pressure_kpa, |p| p / 1000.0);
                let v_kmh = input.v_mps.abs() * 3.6;
                p_kpa.powf(alpha)
                    * input.fz_n.powf(beta)
                    * (a + b * v_kmh + c * v_kmh * v_kmh)
                    * input.r_m
            }
            RollingResistance::Mf(ref q) => q.magnitude_nm(input),
        };
        -magnitude_nm * crate::smooth::smooth_sign(input.v_mps / V_SMOOTH_MPS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn input(v_mps: f64) -> RollingInput {
        RollingInput {
            v_mps,
            fz_n: 4000.0,
            fx_n: 0.0,
            r_m: 0.3,
            pressure_pa: None,
            camber_rad: 0.0,
        }
    }

    #[test]
    fn constant_coefficient_hand_value() {
        // 0.01 · 4000 N · 0.3 m = 12 N·m, opposing forward rolling.
        let rr = RollingResistance::new(
            &RollingResistanceParams::Constant { coefficient: 0.01 },
            None,
        )
        .expect("valid");
        assert_relative_eq!(rr.torque_nm(&input(20.0)), -12.0, max_relative = 1e-12);
        assert_relative_eq!(rr.torque_nm(&input(-20.0)), 12.0, max_relative = 1e-12);
    }

    #[test]
    fn smooth_and_zero_at_standstill() {
        let rr = RollingResistance::new(
            &RollingResistanceParams::Constant { coefficient: 0.01 },
            None,
        )
        .expect("valid");
        assert_eq!(rr.torque_nm(&input(0.0)), 0.0);
        // The slope through zero is finite: |dT/dv| = 12/0.1 = 120 N·m per m/s at v = 0.
        let slope = (rr.torque_nm(&input(1e-6)) - rr.torque_nm(&input(-1e-6))) / 2e-6;
        assert_relative_eq!(slope, -120.0, max_relative = 1e-6);
    }

    #[test]
    fn sae_j2452_hand_value() {
        // α = −0.4, β = 0.9, a = 0.1619, b = 3e-4, c = 3e-6 at 240 kPa, 4000 N, 80 km/h:
        // 240^−0.4 = 0.111665, 4000^0.9 = 1745.235, (0.1619 + 0.024 + 0.0192) = 0.2051
        // → F = 39.970 N, T = 11.991 N·m at r = 0.3 m (hand calculation).
        let rr = RollingResistance::new(
            &RollingResistanceParams::SaeJ2452 {
                alpha: -0.4,
                beta: 0.9,
                a: 0.1619,
                b: 3e-4,
                c: 3e-6,
                pressure_kpa: 240.0,
            },
            None,
        )
        .expect("valid");
        assert_relative_eq!(
            rr.torque_nm(&input(80.0 / 3.6)),
            -11.991_03,
            max_relative = 1e-6
        );
    }

    #[test]
    fn mf_qsy_hand_value() {
        // MF 5.2 form with QSY1 = 0.01, QSY3 = 0.002 at V = V0: My = R0·Fz·(0.01 + 0.002)
        // = 0.3 m · 4000 N · 0.012 = 14.4 N·m.
        let q = QsyParams {
            six: false,
            qsy: [0.01, 0.0, 0.002, 0.0, 0.0, 0.0, 1.0, 0.0],
            lmy: 1.0,
            fnomin_n: 5000.0,
            unloaded_radius_m: 0.3,
            longvl_mps: 16.7,
            nompres_pa: 0.0,
        };
        let rr = RollingResistance::new(&RollingResistanceParams::Mf, Some(&q)).expect("valid");
        assert_relative_eq!(rr.torque_nm(&input(16.7)), -14.4, max_relative = 1e-9);
        assert!(RollingResistance::new(&RollingResistanceParams::Mf, None).is_err());
    }
}
