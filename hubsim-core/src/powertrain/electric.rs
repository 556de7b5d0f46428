//! Electric drive: a traction motor with torque and power limits in driving and in
//! regeneration, its rotor inertia, and a single reduction to the differential.
//!
//! The command is the same 0–1 pedal as the engine's throttle, mapped linearly between the
//! regenerative limit (pedal 0: full regeneration) and the driving limit (pedal 1):
//! `T = T_regen(n) + θ·(T_drive(n) − T_regen(n))`, with `T_drive = min(T_max, P_max/ω)` and
//! `T_regen = −min(T_regen,max, P_regen,max/ω)`. So the robot driver's inverse map works
//! unchanged and brakes only beyond the regeneration limit. Mechanical power only (the
//! inverter and battery are not modelled).

use serde::Deserialize;

use crate::error::Result;
use crate::parameter_ranges::check;

/// Motor parameters as written in `[powertrain.motor]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorParams {
    /// Peak driving torque [N·m].
    pub max_torque_nm: f64,
    /// Peak driving power \[kW\].
    pub max_power_kw: f64,
    /// Peak regenerative torque [N·m] (positive number).
    pub max_regen_torque_nm: f64,
    /// Peak regenerative power \[kW\] (positive number).
    pub max_regen_power_kw: f64,
    /// Rotor inertia [kg·m²].
    pub inertia_kgm2: f64,
    /// Top speed of the motor \[rpm\].
    pub max_rpm: f64,
    /// Single reduction ratio motor → wheel.
    pub reduction_ratio: f64,
    /// Efficiency of the reduction [-].
    pub reduction_efficiency: f64,
}

impl MotorParams {
    /// A compact electric car's drive, assumed typical: 250 N·m, 100 kW, regeneration to
    /// 150 N·m / 60 kW, rotor 0.05 kg·m², 12 000 rpm, reduction 9.0 with 97 % efficiency.
    pub fn reference() -> Self {
        Self {
            max_torque_nm: 250.0,
            max_power_kw: 100.0,
            max_regen_torque_nm: 150.0,
            max_regen_power_kw: 60.0,
            inertia_kgm2: 0.05,
            max_rpm: 12_000.0,
            reduction_ratio: 9.0,
            reduction_efficiency: 0.97,
        }
    }

    /// Validates.
    pub fn validate(&self) -> Result<()> {
        check("powertrain.motor.max_torque_nm", self.max_torque_nm)?;
        check("powertrain.motor.max_power_kw", self.max_power_kw)?;
        check(
            "powertrain.motor.max_regen_torque_nm",
            self.max_regen_torque_nm,
        )?;
        check(
            "powertrain.motor.max_regen_power_kw",
            self.max_regen_power_kw,
        )?;
        check("powertrain.motor.inertia_kgm2", self.inertia_kgm2)?;
        check("powertrain.motor.max_rpm", self.max_rpm)?;
        check("powertrain.motor.reduction_ratio", self.reduction_ratio)?;
        check(
            "powertrain.motor.reduction_efficiency",
            self.reduction_efficiency,
        )
    }

    /// Driving torque limit at `n_rpm` [N·m]. Not inlined: inlined, the optimiser evaluates it
    /// speculatively beside the engine's map in every combustion step (measured: 40 % of a
    /// road step).
    #[inline(never)]
    pub fn drive_limit_nm(&self, n_rpm: f64) -> f64 {
        if n_rpm.abs() >= self.max_rpm {
            return 0.0;
        }
        let omega = n_rpm.abs() * std::f64::consts::PI / 30.0;
        self.max_torque_nm
            .min(1000.0 * self.max_power_kw / omega.max(1e-6))
    }

    /// Regenerative torque limit at `n_rpm` [N·m] (≤ 0). Not inlined, as above.
    #[inline(never)]
    pub fn regen_limit_nm(&self, n_rpm: f64) -> f64 {
        let omega = n_rpm.abs() * std::f64::consts::PI / 30.0;
        // No regeneration at standstill: it fades in over the first 100 rpm (no reversing).
        let fade = (n_rpm.abs() / 100.0).min(1.0);
        -fade
            * self
                .max_regen_torque_nm
                .min(1000.0 * self.max_regen_power_kw / omega.max(1e-6))
    }
}

impl Default for MotorParams {
    /// The reference values: a partial table overrides only the keys it gives.
    fn default() -> Self {
        Self::reference()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits() {
        let m = MotorParams::reference();
        // Base speed P/T = 100 kW / 250 N·m = 400 rad/s = 3820 rpm.
        assert_eq!(m.drive_limit_nm(2000.0), 250.0);
        let t = m.drive_limit_nm(8000.0);
        assert!((t - 100_000.0 / (8000.0 * std::f64::consts::PI / 30.0)).abs() < 1e-9);
        assert_eq!(m.regen_limit_nm(0.0), 0.0);
        assert_eq!(m.regen_limit_nm(2000.0), -150.0);
        assert_eq!(m.drive_limit_nm(12_500.0), 0.0);
    }
}
