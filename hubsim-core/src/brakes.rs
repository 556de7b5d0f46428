//! Friction brakes per wheel. A brake demand (0–1, pedal; or given as a master-cylinder pressure,
//! or as a front-wheel torque) gives each wheel a torque capacity `demand·max_torque` with the
//! front/rear split in the maximum torques; each brake is a
//! friction element ([`crate::friction`]) between the hub and the body, so a braked wheel at
//! rest stays at rest (no creep) and one that turns is slowed by the capacity. On a hub stand
//! the brakes stay on the hub and act exactly so.

use serde::Deserialize;

use crate::error::Result;
use crate::parameter_ranges::check;

/// Brake parameters as written in `[brakes]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrakeParams {
    /// Torque capacity of each front brake at full demand [N·m].
    pub front_max_torque_nm: f64,
    /// Torque capacity of each rear brake at full demand [N·m].
    pub rear_max_torque_nm: f64,
    /// Master-cylinder pressure of full demand \[bar\]: a demand given as a pressure `p` is
    /// `p/max_pressure_bar` (brake torque linear in pressure).
    pub max_pressure_bar: f64,
}

impl BrakeParams {
    /// Assumed typical for a compact car: enough to lock the wheels on dry asphalt
    /// (front wheel 1.0·5600 N·0.306 m ≈ 1700 N·m under hard braking), 70/30 front/rear.
    pub fn reference() -> Self {
        Self {
            front_max_torque_nm: 2000.0,
            rear_max_torque_nm: 850.0,
            max_pressure_bar: 120.0,
        }
    }

    /// Validates.
    pub fn validate(&self) -> Result<()> {
        check("brakes.front_max_torque_nm", self.front_max_torque_nm)?;
        check("brakes.rear_max_torque_nm", self.rear_max_torque_nm)?;
        check("brakes.max_pressure_bar", self.max_pressure_bar)
    }

    /// The demand (0–1) of a brake pressure \[bar\], limited to full demand.
    pub fn demand_of_pressure(&self, pressure_bar: f64) -> f64 {
        (pressure_bar / self.max_pressure_bar).clamp(0.0, 1.0)
    }

    /// The demand (0–1) that gives a front-wheel brake torque (N·m); the rear follows the
    /// front/rear split of the maximum torques.
    pub fn demand_of_front_torque(&self, torque_nm: f64) -> f64 {
        (torque_nm / self.front_max_torque_nm.max(1e-9)).clamp(0.0, 1.0)
    }

    /// Capacity of each wheel's brake (FL, FR, RL, RR) at `demand` (clamped to 0–1) [N·m].
    #[inline]
    pub fn capacities_nm(&self, demand: f64) -> [f64; 4] {
        let d = demand.clamp(0.0, 1.0);
        let (f, r) = (d * self.front_max_torque_nm, d * self.rear_max_torque_nm);
        [f, f, r, r]
    }

    /// The total brake force at the contact patches for `demand` at wheel radius `r_m` \[N\].
    pub fn max_force_n(&self, r_m: f64) -> f64 {
        2.0 * (self.front_max_torque_nm + self.rear_max_torque_nm) / r_m
    }
}

impl Default for BrakeParams {
    /// The reference values (see `reference()`): a partial table in a scenario overrides only
    /// the keys it gives.
    fn default() -> Self {
        Self::reference()
    }
}
