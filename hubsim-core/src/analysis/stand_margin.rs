//! The hub stand's loop margin at an operating point: the damping ratio and frequency of its
//! least damped closed-loop mode — controller step, hub-speed filter, drive lag and speed loop,
//! flange, rotor, hub, brake, shafts and the virtual tire together — from the stand's own step
//! linearised around the operating point.
//!
//! Method: two runs of the same mounting from the same state under the same commands, one with
//! the front-left rotor's speed raised by [`PERTURBATION_RADPS`]. Their difference `δ_k` obeys
//! the step linearised along the reference run, `δ_{k+1} = J_k·δ_k`; after the fast modes have
//! died out (the first [`SETTLE_S`]), the least damped mode remains, so the envelope of `|δ|`
//! decays (or grows) as `e^(σ·t)` and its zero crossings give the damped frequency `ω_d`. The
//! damping ratio is `ζ = −σ/√(σ² + ω_d²)`: negative for an unstable loop. A mode that has
//! decayed to rounding within the window is reported as damped faster than the window shows
//! (`ζ` from the decay measured until then). The runs are a few seconds of the stand's own
//! code, so the margin is of the loop as implemented, with every delay and filter in it.
//!
//! ```
//! use hubsim_core::analysis::stand_margin::{stand_margins, OperatingPoint};
//! use hubsim_core::mounting::hub::HubStandParams;
//! use hubsim_core::mounting::vehicle::MountedVehicle;
//!
//! let hub = MountedVehicle::reference()?.on_hub(&HubStandParams::default())?;
//! let at_rest = stand_margins(&hub, OperatingPoint::AtRestBraked { brake: 1.0 })?;
//! // The light dyno on the default flange, braked at rest: a stable loop.
//! assert!(at_rest.damping_ratio > 0.0, "{at_rest:?}");
//! # Ok::<(), hubsim_core::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::mounting::vehicle::{MountedState, MountedVehicle, VehicleCommand};
use crate::mounting::Ground;
use crate::surface::{CornerSurfaces, Surface};

/// The perturbation of the FL rotor's speed [rad/s].
pub const PERTURBATION_RADPS: f64 = 1e-4;
/// Time for the fast modes to die out before the decay is measured \[s\].
pub const SETTLE_S: f64 = 0.05;
/// The measured window \[s\].
pub const WINDOW_S: f64 = 1.0;

/// Where the loop is linearised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OperatingPoint {
    /// At rest in neutral, clutch open, the brakes at `brake` (0–1).
    AtRestBraked {
        /// Brake demand [-].
        brake: f64,
    },
    /// Rolling at `v_kmh` in `gear` with the clutch closed and a constant `throttle`.
    Rolling {
        /// Speed [km/h].
        v_kmh: f64,
        /// Gear.
        gear: u8,
        /// Throttle [-].
        throttle: f64,
    },
}

/// The least damped closed-loop mode at an operating point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LoopMargin {
    /// Damping ratio [-] (negative: unstable).
    pub damping_ratio: f64,
    /// Damped frequency \[Hz\].
    pub frequency_hz: f64,
    /// Envelope growth rate σ [1/s] (negative: decaying).
    pub growth_per_s: f64,
    /// The mode decayed to rounding before the window ended: it is at least this damped.
    pub faster_than_window: bool,
}

/// The operating points a hub stand is checked at before a run ([`check_stand`]), with their
/// names: at rest on a light brake, rolling in neutral at 20 km/h, in 2nd gear at 30 km/h.
pub const CHECKED_POINTS: [(&str, OperatingPoint); 3] = [
    (
        "at rest on the brake",
        OperatingPoint::AtRestBraked { brake: 0.3 },
    ),
    (
        "rolling in neutral at 20 km/h",
        OperatingPoint::Rolling {
            v_kmh: 20.0,
            gear: 0,
            throttle: 0.0,
        },
    ),
    (
        "in 2nd gear at 30 km/h",
        OperatingPoint::Rolling {
            v_kmh: 30.0,
            gear: 2,
            throttle: 0.2,
        },
    ),
];

/// Refuses a hub stand whose loop is unstable (negative damping) or diverges at any of
/// [`CHECKED_POINTS`], in one error naming the point, the mode and what to check; returns the
/// margins otherwise.
pub fn check_stand(vehicle: &MountedVehicle, dt_s: f64) -> Result<[LoopMargin; 3]> {
    let mut out = [LoopMargin {
        damping_ratio: 0.0,
        frequency_hz: 0.0,
        growth_per_s: 0.0,
        faster_than_window: false,
    }; 3];
    for (k, (name, point)) in CHECKED_POINTS.iter().enumerate() {
        let refuse = |what: String| {
            Error::UnstableStand {
            reason: format!(
                "the hub stand's loop is unstable {name} ({what}); check the parameters changed from the defaults — powertrain.shafts, hub.flange_*, hub.dyno, hub.* of the controller"
            ),
        }
        };
        let m = stand_margins_at_step(vehicle, *point, dt_s)
            .map_err(|e| refuse(format!("{e}{}", nyquist_note(vehicle, dt_s))))?;
        if m.damping_ratio < 0.0 {
            return Err(refuse(format!(
                "its least damped mode at {:.1} Hz has a damping ratio of {:.4}{}",
                m.frequency_hz,
                m.damping_ratio,
                nyquist_note(vehicle, dt_s)
            )));
        }
        out[k] = m;
    }
    Ok(out)
}

/// When a rotor's mode on its flange against a braked hub, `√(k_f/J_rotor)`, lies above 80 %
/// of the loop's Nyquist frequency `1/(2·dt)`, a sentence saying so: a digital loop cannot damp
/// a mode at its Nyquist frequency, and a stiffer flange needs a shorter step.
fn nyquist_note(vehicle: &MountedVehicle, dt_s: f64) -> String {
    let Ground::Hub(hub) = vehicle.ground() else {
        return String::new();
    };
    let (k_f, _) = hub.flange();
    let j = hub
        .dynos()
        .iter()
        .map(|d| d.rotor_inertia_kgm2)
        .fold(f64::INFINITY, f64::min);
    let mode_hz = (k_f / j).sqrt() / (2.0 * std::f64::consts::PI);
    let nyquist_hz = 0.5 / dt_s;
    if mode_hz > 0.8 * nyquist_hz {
        format!(
            "; the rotor's mode on the flange, {mode_hz:.0} Hz, is at the loop's Nyquist frequency, {nyquist_hz:.0} Hz at run.dt_ms = {}: a stiffer flange needs a shorter step (run.dt_ms), or a softer flange (hub.flange_stiffness_nm_per_rad)",
            1e3 * dt_s
        )
    } else {
        String::new()
    }
}

/// The stand's margin at `point` (a vehicle on the hub stand; dry asphalt, 1 ms step).
pub fn stand_margins(vehicle: &MountedVehicle, point: OperatingPoint) -> Result<LoopMargin> {
    stand_margins_at_step(vehicle, point, 1e-3)
}

/// The stand's margin at `point` with the controller and plant stepping at `dt_s`.
pub fn stand_margins_at_step(
    vehicle: &MountedVehicle,
    point: OperatingPoint,
    dt_s: f64,
) -> Result<LoopMargin> {
    if !matches!(vehicle.ground(), Ground::Hub(_)) {
        return Err(Error::InvalidSetting {
            field: "stand".into(),
            reason: "the loop margin is the hub stand's: mount the vehicle on it".into(),
        });
    }
    let dt = dt_s;
    let surfaces = CornerSurfaces::uniform(Surface::constant(0.85));
    let (mut a, cmd) = operating_state(vehicle, point, &surfaces, dt);
    let mut b = a;
    b.stand.hub.dyno[0].omega_radps += PERTURBATION_RADPS;
    let n = ((SETTLE_S + WINDOW_S) / dt).round() as usize;
    let mut diff = Vec::with_capacity(n);
    for _ in 0..n {
        vehicle.step(&mut a, &cmd, &surfaces, dt);
        vehicle.step(&mut b, &cmd, &surfaces, dt);
        diff.push(b.stand.hub.dyno[0].omega_radps - a.stand.hub.dyno[0].omega_radps);
    }
    if a.fault || b.fault {
        return Err(Error::UnstableStand {
            reason: format!("it diverges: {} leaves its bounds", b.fault_reason),
        });
    }
    Ok(margin_of(&diff, (SETTLE_S / dt) as usize, dt))
}

/// The state at the operating point, settled for 2 s, and the command that holds it.
fn operating_state(
    vehicle: &MountedVehicle,
    point: OperatingPoint,
    surfaces: &CornerSurfaces,
    dt: f64,
) -> (MountedState, VehicleCommand) {
    let (mut s, cmd) = match point {
        OperatingPoint::AtRestBraked { brake } => (
            vehicle.initial_state(0.0),
            VehicleCommand {
                brake,
                ..VehicleCommand::default()
            },
        ),
        OperatingPoint::Rolling {
            v_kmh,
            gear,
            throttle,
        } => (
            vehicle.rolling_state(v_kmh / 3.6, gear),
            VehicleCommand {
                throttle,
                clutch: 1.0,
                gear,
                ..VehicleCommand::default()
            },
        ),
    };
    for _ in 0..(2.0 / dt) as usize {
        vehicle.step(&mut s, &cmd, surfaces, dt);
    }
    (s, cmd)
}

/// The growth rate, frequency and damping ratio of the difference signal `d` (one sample per
/// step `dt`) after `skip` samples: the envelope is the largest |d| per half period, fitted
/// by least squares in its logarithm.
fn margin_of(d: &[f64], skip: usize, dt: f64) -> LoopMargin {
    let tail = &d[skip.min(d.len())..];
    let mut crossings = Vec::new();
    for k in 1..tail.len() {
        if (tail[k] > 0.0) != (tail[k - 1] > 0.0) {
            crossings.push(k);
        }
    }
    let floor = 1e-12 * PERTURBATION_RADPS.max(tail.iter().fold(0.0f64, |m, x| m.max(x.abs())));
    // Envelope points: the peak between successive crossings (or every 10 ms without them).
    let bounds: Vec<usize> = if crossings.len() >= 4 {
        crossings.clone()
    } else {
        (0..tail.len()).step_by(10).collect()
    };
    let mut pts = Vec::new();
    let mut faster = false;
    for w in bounds.windows(2) {
        let (k0, k1) = (w[0], w[1]);
        let (k, peak) = (k0..k1).fold((k0, 0.0f64), |acc, k| {
            if tail[k].abs() > acc.1 {
                (k, tail[k].abs())
            } else {
                acc
            }
        });
        if peak <= floor {
            faster = true;
            break;
        }
        pts.push((k as f64 * dt, peak.ln()));
    }
    let sigma = slope(&pts);
    let half_periods = crossings.len().saturating_sub(1) as f64;
    let span_s = match (crossings.first(), crossings.last()) {
        (Some(a), Some(b)) if b > a => (b - a) as f64 * dt,
        _ => 0.0,
    };
    let omega_d = if span_s > 0.0 {
        std::f64::consts::PI * half_periods / span_s
    } else {
        0.0
    };
    let zeta = if sigma == 0.0 && omega_d == 0.0 {
        0.0
    } else {
        -sigma / (sigma * sigma + omega_d * omega_d).sqrt()
    };
    LoopMargin {
        damping_ratio: zeta,
        frequency_hz: omega_d / (2.0 * std::f64::consts::PI),
        growth_per_s: sigma,
        faster_than_window: faster,
    }
}

/// Least-squares slope of `(x, y)` points (0 for fewer than two).
fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return 0.0;
    }
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |a, p| {
        (a.0 + (p.0 - mx) * (p.1 - my), a.1 + (p.0 - mx) * (p.0 - mx))
    });
    if sxx > 0.0 {
        sxy / sxx
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_damped_sine_gives_its_damping_ratio_and_frequency() {
        // ζ = 0.05 at 50 Hz: σ = −ζω_n, ω_d = ω_n√(1 − ζ²).
        let (zeta, f_n): (f64, f64) = (0.05, 50.0);
        let w_n = 2.0 * std::f64::consts::PI * f_n;
        let w_d = w_n * (1.0 - zeta * zeta).sqrt();
        let dt = 1e-3;
        let d: Vec<f64> = (0..1050)
            .map(|k| {
                let t = k as f64 * dt;
                (-zeta * w_n * t).exp() * (w_d * t).cos()
            })
            .collect();
        let m = margin_of(&d, 50, dt);
        assert!((m.damping_ratio - zeta).abs() < 0.005, "{m:?}");
        assert!(
            (m.frequency_hz - w_d / (2.0 * std::f64::consts::PI)).abs() < 1.0,
            "{m:?}"
        );
        // Growing: negative damping.
        let g: Vec<f64> = (0..1050)
            .map(|k| {
                let t = k as f64 * dt;
                (0.02 * w_n * t).exp() * (w_d * t).cos()
            })
            .collect();
        assert!(margin_of(&g, 50, dt).damping_ratio < -0.015);
    }
}
