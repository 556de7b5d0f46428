//! Dry clutch between engine and gearbox: a friction element ([`crate::friction`]) whose
//! capacity is the engagement (0 = pedal down, open; 1 = pedal up, closed) times the maximum
//! torque.

use serde::Deserialize;

use crate::error::Result;
use crate::parameter_ranges::check;

/// Clutch parameters as written in `[powertrain.clutch]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClutchParams {
    /// Torque capacity when fully engaged [N·m] (typically 1.3–1.8 × the engine's peak).
    pub max_torque_nm: f64,
}

impl ClutchParams {
    /// 1.6 × the reference engine's 250 N·m (assumed typical).
    pub fn reference() -> Self {
        Self {
            max_torque_nm: 400.0,
        }
    }

    /// Validates.
    pub fn validate(&self) -> Result<()> {
        check("powertrain.clutch.max_torque_nm", self.max_torque_nm)
    }

    /// Capacity at `engagement` (clamped to 0–1) [N·m].
    #[inline]
    pub fn capacity_nm(&self, engagement: f64) -> f64 {
        self.max_torque_nm * engagement.clamp(0.0, 1.0)
    }
}

impl Default for ClutchParams {
    /// The reference values (see `reference()`): a partial table in a scenario overrides only
    /// the keys it gives.
    fn default() -> Self {
        Self::reference()
    }
}
