//! The hub stand: the vehicle's wheels removed and a dynamometer bolted to each hub, driven by
//! the controller model ([`crate::controller`]) so that the driveline sees wheels, tires and a
//! road that are not there (DESIGN.md §1, DOMAIN.md §§1, 4).
//!
//! Per corner, the plant: the hub (hub, brake disc and adapter, inertia `J_hub`) driven by the
//! half-shaft and braked by the vehicle's brake; a torque flange (stiffness `k_f`, damping `c_f`)
//! to the dyno rotor (`J_rotor`), whose drive applies a lagged torque within its limits
//! ([`crate::dyno`]):
//!
//! ```text
//! J_hub·dω_hub/dt  = T_shaft − T_brake − T_f        T_f = k_f·φ + c_f·(ω_hub − ω_rotor)
//! J_rotor·dω_r/dt  = T_f + T_drive                   dφ/dt = ω_hub − ω_rotor
//! ```
//!
//! The flange is measured (Gaussian noise of a set standard deviation, then a first-order
//! filter) and the measurement goes to the controller model, which integrates the virtual wheel
//! with the inertia the real hub does not have, `J_sim = J_wheel − J_hub` (the hub's own inertia
//! is real and upstream of the flange: counted once), the tire, the vehicle and the road load,
//! and returns a speed set-point and a torque feed-forward per dyno. The drive's speed
//! controller follows them. The controller uses the measurement of the end of the previous step
//! (one step of delay, as on a real stand).
//!
//! The flange mode is stiff (`√(k_f·(1/J_hub + 1/J_rotor))`, 2.77 krad/s for the defaults with
//! the light dyno), so the hub–flange–rotor part is integrated in sub-steps (semi-implicit Euler,
//! `ω·dt_sub ≤ 0.5`) within the plant step; the shaft torque is held over the step, as every
//! coupling force of the mountings is.
//!
//! Assumed defaults (typical, not from a data sheet; the scenario can set each): `J_hub`
//! 0.15 kg·m² (hub, brake disc, adapter plate), `k_f` 1 MN·m/rad for flange and adapter
//! together, `c_f` 36 N·m·s/rad (ζ ≈ 0.05 of the flange mode), noise 0.5 N·m standard deviation
//! (≈ 0.01 % of a 5 kN·m flange), filter 0.5 ms.

use serde::Deserialize;

use crate::controller::{
    Controller, ControllerInput, ControllerMode, ControllerState, CornerSettings,
};
use crate::dyno::{drive_demand, step_rotor, DynoParams, DynoState};
use crate::error::{check_range, Result};
use crate::mounting::vehicle::{
    braked_body, MountedState, MountedVehicle, StepSignals, VehicleCommand,
};
use crate::surface::CornerSurfaces;

/// Which dynamometer: a name of a bundled sizing example or a full `[hub.dyno]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(
    untagged,
    expecting = "a dyno name (\"light_330kw\", \"heavy_223kw\") or a [hub.dyno] table"
)]
pub enum DynoChoice {
    /// `light_330kw` or `heavy_223kw` (DOMAIN.md §4).
    Named(String),
    /// Every parameter given.
    Custom(DynoParams),
}

impl DynoChoice {
    /// The parameters.
    pub fn resolve(&self) -> Result<DynoParams> {
        let p = match self {
            DynoChoice::Named(n) => match n.as_str() {
                "light_330kw" | "light" => DynoParams::light_330kw(),
                "heavy_223kw" | "heavy" => DynoParams::heavy_223kw(),
                other => {
                    return Err(crate::Error::InvalidParameter {
                        field: "hub.dyno".into(),
                        value: f64::NAN,
                        reason: format!(
                            "unknown dyno `{other}`; bundled: light_330kw (1.0 kg·m², 4200 N·m), heavy_223kw (8.8 kg·m², 8109 N·m), or give a [hub.dyno] table"
                        ),
                    })
                }
            },
            DynoChoice::Custom(p) => *p,
        };
        p.validate()?;
        Ok(p)
    }
}

fn light() -> DynoChoice {
    DynoChoice::Named("light_330kw".into())
}
fn hub_inertia() -> f64 {
    0.15
}
fn flange_stiffness() -> f64 {
    1.0e6
}
fn flange_damping() -> f64 {
    36.0
}
fn noise() -> f64 {
    0.5
}
fn filter_ms() -> f64 {
    0.5
}
fn yes() -> bool {
    true
}
fn fault_hold() -> f64 {
    0.1
}
fn ramp_down() -> f64 {
    600.0
}

/// The hub stand as written in `[hub]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HubStandParams {
    /// The dynamometer on every hub (default `light_330kw`).
    #[serde(default = "light")]
    pub dyno: DynoChoice,
    /// Inertia of what turns with the hub upstream of the flange [kg·m²] (default 0.15).
    #[serde(default = "hub_inertia")]
    pub hub_inertia_kgm2: f64,
    /// Torsional stiffness of flange and adapter [N·m/rad] (default 1e6).
    #[serde(default = "flange_stiffness")]
    pub flange_stiffness_nm_per_rad: f64,
    /// Their damping [N·m·s/rad] (default 36).
    #[serde(default = "flange_damping")]
    pub flange_damping_nms_per_rad: f64,
    /// Standard deviation of the flange's measurement noise [N·m] (default 0.5).
    #[serde(default = "noise")]
    pub torque_noise_nm: f64,
    /// Time constant of the measurement filter \[ms\] (default 0.5).
    #[serde(default = "filter_ms")]
    pub torque_filter_ms: f64,
    /// Inertia the controller simulates per corner [kg·m²] (default: the wheel's inertia less
    /// the hub's, `J_wheel − J_hub`).
    #[serde(default)]
    pub simulated_inertia_kgm2: Option<f64>,
    /// Damping of the virtual wheel to the measured hub speed [N·m·s/rad] (default 0: the hub
    /// speed is not used).
    #[serde(default)]
    pub damping_nms_per_rad: f64,
    /// Controller mode: `wheel_slip` (default), `rigid` (wheel-slip mode without slip),
    /// `road_load_torque` (torque mode with inertia compensation, no slip).
    #[serde(default)]
    pub mode: HubMode,
    /// Lead the torque feed-forward by the drive's time constant plus one step (the measured
    /// torque in it is one step old), default true. Without it the light dyno's driveline mode
    /// on a tip-in is 0.8 % low in frequency and 6 % low in damping, with it 0.4 % and +4 %.
    #[serde(default = "yes")]
    pub lag_compensation: bool,
    /// Time without a good measurement before the controller ramps down \[s\] (default 0.1).
    #[serde(default = "fault_hold")]
    pub fault_hold_s: f64,
    /// Ramp-down rate [rpm/s] (default 600).
    #[serde(default = "ramp_down")]
    pub ramp_down_rpm_per_s: f64,
}

impl Default for HubStandParams {
    fn default() -> Self {
        Self {
            dyno: light(),
            hub_inertia_kgm2: hub_inertia(),
            flange_stiffness_nm_per_rad: flange_stiffness(),
            flange_damping_nms_per_rad: flange_damping(),
            torque_noise_nm: noise(),
            torque_filter_ms: filter_ms(),
            simulated_inertia_kgm2: None,
            damping_nms_per_rad: 0.0,
            mode: HubMode::WheelSlip,
            lag_compensation: true,
            fault_hold_s: fault_hold(),
            ramp_down_rpm_per_s: ramp_down(),
        }
    }
}

/// The controller modes a scenario can choose for a driven run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HubMode {
    /// Wheel-slip simulation with speed following.
    #[default]
    WheelSlip,
    /// Wheel-slip mode with a rigid tire (no slip).
    Rigid,
    /// Road-load torque with inertia compensation.
    RoadLoadTorque,
}

/// The validated hub stand.
#[derive(Debug, Clone)]
pub struct HubStand {
    /// The controller model.
    pub controller: Controller,
    /// The dyno on each corner.
    pub dynos: [DynoParams; 4],
    /// Hub inertia [kg·m²].
    pub hub_inertia_kgm2: f64,
    /// Flange stiffness [N·m/rad].
    pub flange_stiffness_nm_per_rad: f64,
    /// Flange damping [N·m·s/rad].
    pub flange_damping_nms_per_rad: f64,
    /// Noise standard deviation [N·m].
    pub torque_noise_nm: f64,
    /// Filter time constant \[s\].
    pub torque_filter_s: f64,
    /// Lead the feed-forward by the drive's time constant and the measurement's delay.
    pub lag_compensation: bool,
}

/// The hub stand's state (plain numbers).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HubState {
    /// The controller model.
    pub controller: ControllerState,
    /// The dynos.
    pub dyno: [DynoState; 4],
    /// Flange twist (hub ahead of rotor) \[rad\].
    pub flange_twist_rad: [f64; 4],
    /// The flange measurement after noise and filter [N·m] — what the controller reads next
    /// step. (A test may overwrite it to inject faults.)
    pub measured_torque_nm: [f64; 4],
    /// The feed-forward of the last step [N·m].
    pub last_feed_forward_nm: [f64; 4],
    /// State of the noise generator (xorshift64*).
    pub noise_state: u64,
}

impl HubStand {
    /// Builds the stand for `vehicle` (its tires, rolling resistance, transient slip, road load
    /// and geometry go into the controller model).
    pub fn new(vehicle: &MountedVehicle, p: &HubStandParams) -> Result<Self> {
        let dyno = p.dyno.resolve()?;
        check_range("hub.hub_inertia_kgm2", p.hub_inertia_kgm2, 1e-3, 100.0)?;
        check_range(
            "hub.flange_stiffness_nm_per_rad",
            p.flange_stiffness_nm_per_rad,
            1e3,
            1e8,
        )?;
        check_range(
            "hub.flange_damping_nms_per_rad",
            p.flange_damping_nms_per_rad,
            0.0,
            1e5,
        )?;
        check_range("hub.torque_noise_nm", p.torque_noise_nm, 0.0, 1e3)?;
        check_range("hub.torque_filter_ms", p.torque_filter_ms, 0.0, 100.0)?;
        check_range("hub.damping_nms_per_rad", p.damping_nms_per_rad, 0.0, 1e4)?;
        check_range("hub.fault_hold_s", p.fault_hold_s, 0.0, 10.0)?;
        check_range("hub.ramp_down_rpm_per_s", p.ramp_down_rpm_per_s, 1.0, 1e5)?;
        let mut corners = [CornerSettings {
            simulated_inertia_kgm2: 0.0,
            damping_nms_per_rad: p.damping_nms_per_rad,
        }; 4];
        for i in 0..4 {
            let j = match p.simulated_inertia_kgm2 {
                Some(j) => j,
                None => vehicle.vehicle.wheel_inertia_kgm2[i] - p.hub_inertia_kgm2,
            };
            if !(j.is_finite() && j >= 0.05) {
                return Err(crate::Error::InvalidParameter {
                    field: "hub.simulated_inertia_kgm2".into(),
                    value: j,
                    reason: format!(
                        "the virtual wheel needs at least 0.05 kg·m²; the default is the wheel's inertia ({:.3} kg·m²) less the hub's ({:.3} kg·m²) — set it, or a smaller hub_inertia_kgm2",
                        vehicle.vehicle.wheel_inertia_kgm2[i], p.hub_inertia_kgm2
                    ),
                });
            }
            corners[i].simulated_inertia_kgm2 = j;
        }
        let driven = [0, 1, 2, 3].map(|i| vehicle.drive.drives_axle(i / 2));
        let peak: f64 = dyno.peak_torque_nm;
        let controller = Controller {
            vehicle: vehicle.vehicle.clone(),
            tires: vehicle.tires.clone(),
            rolling: vehicle.rolling,
            transient: vehicle.transient,
            corners,
            dynos: [dyno; 4],
            driven,
            mode: match p.mode {
                HubMode::RoadLoadTorque => ControllerMode::RoadLoadTorque,
                _ => ControllerMode::WheelSlip,
            },
            rigid: p.mode == HubMode::Rigid,
            // A hub torque beyond three times the dyno's peak torque is not a measurement.
            max_hub_torque_nm: 3.0 * peak,
            fault_hold_s: p.fault_hold_s,
            ramp_down_rpm_per_s: p.ramp_down_rpm_per_s,
            body: vehicle.body,
            bumps: vehicle.bumps.clone(),
        };
        Ok(Self {
            controller,
            dynos: [dyno; 4],
            hub_inertia_kgm2: p.hub_inertia_kgm2,
            flange_stiffness_nm_per_rad: p.flange_stiffness_nm_per_rad,
            flange_damping_nms_per_rad: p.flange_damping_nms_per_rad,
            torque_noise_nm: p.torque_noise_nm,
            torque_filter_s: 1e-3 * p.torque_filter_ms,
            lag_compensation: p.lag_compensation,
        })
    }

    /// Angular frequency of the stiffest flange mode [rad/s]: `√(k_f·(1/J_hub + 1/J_rotor))`.
    pub fn flange_mode_radps(&self) -> f64 {
        self.dynos
            .iter()
            .map(|d| {
                (self.flange_stiffness_nm_per_rad
                    * (1.0 / self.hub_inertia_kgm2 + 1.0 / d.rotor_inertia_kgm2))
                    .sqrt()
            })
            .fold(0.0, f64::max)
    }

    /// Sub-steps of the hub–flange–rotor part in a plant step `dt_s` (`ω·dt_sub ≤ 0.5`).
    pub fn substeps(&self, dt_s: f64) -> usize {
        ((self.flange_mode_radps() * dt_s / 0.5).ceil() as usize).max(1)
    }

    /// Sets the stand's part of a state rolling at `s.v_mps` (hubs at the vehicle's wheel
    /// speeds, rotors with them, the controller's vehicle at the same speed).
    pub(crate) fn initialise(&self, _m: &MountedVehicle, s: &mut MountedState) {
        let h = &mut s.stand.hub;
        h.controller = self.controller.initial_state(s.v_mps);
        for i in 0..4 {
            h.dyno[i] = DynoState {
                omega_radps: s.omega_wheel_radps[i],
                setpoint_radps: s.omega_wheel_radps[i],
                ..DynoState::default()
            };
        }
        h.noise_state = 0x9E37_79B9_7F4A_7C15;
    }

    /// Kinetic energy of the hubs and rotors \[J\].
    pub(crate) fn kinetic_energy_j(&self, s: &MountedState) -> f64 {
        (0..4)
            .map(|i| {
                let w_h = s.omega_wheel_radps[i];
                let w_r = s.stand.hub.dyno[i].omega_radps;
                0.5 * self.hub_inertia_kgm2 * w_h * w_h
                    + 0.5 * self.dynos[i].rotor_inertia_kgm2 * w_r * w_r
            })
            .sum()
    }

    /// Elastic energy of the flanges \[J\].
    pub(crate) fn elastic_energy_j(&self, s: &MountedState) -> f64 {
        s.stand
            .hub
            .flange_twist_rad
            .iter()
            .map(|p| 0.5 * self.flange_stiffness_nm_per_rad * p * p)
            .sum()
    }

    /// One plant-and-controller step: the controller with last step's measurements, the drives'
    /// speed controllers, then hubs, flanges and rotors in sub-steps, then the measurement.
    pub(crate) fn step_corners(
        &self,
        m: &MountedVehicle,
        s: &mut MountedState,
        cmd: &VehicleCommand,
        surfaces: &CornerSurfaces,
        dt: f64,
        sig: &mut StepSignals,
    ) {
        let h = &mut s.stand.hub;
        let c = &self.controller;
        // 1. The controller model.
        let v0 = h.controller.v_mps;
        let measured_speed = if c.corners.iter().any(|k| k.damping_nms_per_rad > 0.0)
            || c.mode == ControllerMode::RoadLoadTorque
        {
            s.omega_wheel_radps
        } else {
            [f64::NAN; 4]
        };
        let input = ControllerInput {
            hub_torque_nm: h.measured_torque_nm,
            hub_speed_radps: measured_speed,
            mu: surfaces.mu_at(v0),
            load_offsets_n: cmd.load_offsets_n,
            grade_rad: cmd.grade_rad,
        };
        let omega_sim0 = h.controller.omega_radps;
        let out = c.step(&mut h.controller, &input, dt);
        let v1 = h.controller.v_mps;
        let v_avg = 0.5 * (v0 + v1);
        for i in 0..4 {
            let r = m.radius(i);
            let w_avg = 0.5 * (omega_sim0[i] + h.controller.omega_radps[i]);
            s.energy.simulated_slip_loss_j += out.fx_n[i] * (w_avg * r - v_avg) * dt;
        }
        sig.fx_n = out.fx_n;
        sig.slip = out.slip;
        sig.fz_n = out.fz_n;
        sig.road_force_n = out.road_force_n;
        sig.dyno.target_radps = h.controller.omega_radps;
        sig.dyno.setpoint_radps = out.speed_setpoint_radps;
        sig.dyno.controller_limited = out.limited;
        sig.dyno.rejected = out.rejected;
        sig.dyno.ramping_down = out.ramping_down;

        // 2. The drives' speed controllers (in the torque mode the drive applies the demand).
        let mut demand = [0.0; 4];
        for i in 0..4 {
            let (d, limits) = if matches!(c.mode, ControllerMode::RoadLoadTorque) {
                let t_max = self.dynos[i].torque_limit_nm(h.dyno[i].omega_radps);
                let t = out.torque_nm[i];
                let mut l = crate::dyno::DynoLimits::default();
                if t.abs() > t_max {
                    l.torque_excess_nm = t.abs() - t_max;
                }
                (t.clamp(-t_max, t_max), l)
            } else {
                // Lag compensation: the drive's torque follows its demand with the time constant
                // τ, and the measured torque in the feed-forward is one step old, so the
                // feed-forward is sent ahead by (τ + dt)·dT_ff/dt.
                let ff = out.torque_nm[i];
                let lead_s = if self.lag_compensation {
                    self.dynos[i].torque_time_constant_s + dt
                } else {
                    0.0
                };
                let lead = lead_s * (ff - h.last_feed_forward_nm[i]) / dt;
                h.last_feed_forward_nm[i] = ff;
                drive_demand(
                    &self.dynos[i],
                    &mut h.dyno[i],
                    out.speed_setpoint_radps[i],
                    ff + lead,
                    dt,
                )
            };
            demand[i] = d;
            // What the controller had to cut, and what the drive met.
            let e = &out.excess[i];
            sig.dyno.limits[i] = crate::dyno::DynoLimits {
                torque_excess_nm: limits.torque_excess_nm.max(e.torque_excess_nm),
                power_excess_nm: limits.power_excess_nm.max(e.power_excess_nm),
                acceleration_excess_rpm_per_s: limits
                    .acceleration_excess_rpm_per_s
                    .max(e.acceleration_excess_rpm_per_s),
            };
        }

        // 3. Hubs, flanges, rotors.
        let n = self.substeps(dt);
        let dts = dt / n as f64;
        let caps = m.brakes.capacities_nm(cmd.brake);
        let (k_f, c_f, j_h) = (
            self.flange_stiffness_nm_per_rad,
            self.flange_damping_nms_per_rad,
            self.hub_inertia_kgm2,
        );
        let mut hub_work = 0.0;
        for i in 0..4 {
            let t_shaft = sig.hub_torque_nm[i];
            let mut t_brake_sum = 0.0;
            for _ in 0..n {
                let w_h0 = s.omega_wheel_radps[i];
                let w_r0 = h.dyno[i].omega_radps;
                let rel0 = w_h0 - w_r0;
                let t_f = k_f * h.flange_twist_rad[i] + c_f * rel0;
                let (w_h1, t_b, holding) = braked_body(j_h, w_h0, t_shaft - t_f, caps[i], dts);
                s.omega_wheel_radps[i] = w_h1;
                s.brake_holding[i] = holding;
                step_rotor(&self.dynos[i], &mut h.dyno[i], demand[i], t_f, dts);
                let w_r1 = h.dyno[i].omega_radps;
                let rel1 = w_h1 - w_r1;
                let h_avg = 0.5 * (w_h0 + w_h1);
                s.energy.brake_loss_j += t_b * h_avg * dts;
                s.energy.flange_damping_loss_j += c_f * rel0 * 0.5 * (rel0 + rel1) * dts;
                s.energy.dyno_absorbed_j -= h.dyno[i].torque_nm * 0.5 * (w_r0 + w_r1) * dts;
                hub_work += t_shaft * h_avg * dts;
                t_brake_sum += t_b;
                h.flange_twist_rad[i] += dts * rel1;
            }
            sig.brake_torque_nm[i] = t_brake_sum / n as f64;
            sig.dyno.speed_radps[i] = h.dyno[i].omega_radps;
            sig.dyno.torque_nm[i] = h.dyno[i].torque_nm;
        }
        s.energy.wheel_work_positive_j += hub_work.max(0.0);

        // 4. The flange measurement for the next step: noise, then the filter.
        let a = dt / (self.torque_filter_s + dt);
        for i in 0..4 {
            let rel = s.omega_wheel_radps[i] - h.dyno[i].omega_radps;
            let t_f = k_f * h.flange_twist_rad[i] + c_f * rel;
            let noisy = t_f + self.torque_noise_nm * gaussian(&mut h.noise_state);
            h.measured_torque_nm[i] += a * (noisy - h.measured_torque_nm[i]);
            sig.dyno.flange_torque_nm[i] = h.measured_torque_nm[i];
        }

        // 5. What the stand shows as the vehicle: the controller's virtual vehicle.
        s.a_mps2 = h.controller.a_mps2;
        s.v_mps = v1;
        s.x_m = h.controller.x_m;
        s.t_s += dt;
    }
}

/// A standard normal deviate from a xorshift64* generator (Box–Muller; deterministic, so runs
/// are repeatable bit for bit).
fn gaussian(state: &mut u64) -> f64 {
    let mut next = || {
        let mut x = *state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        *state = x;
        // 53 random bits in (0, 1].
        ((x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    };
    let u1 = next();
    let u2 = next();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_standard_normal() {
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| gaussian(&mut s)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard errors: mean 1/√n = 0.0022, variance √(2/n) = 0.0032.
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
    }

    #[test]
    fn substeps_resolve_the_flange_mode() {
        let v = MountedVehicle::reference().expect("valid");
        let hub = HubStand::new(&v, &HubStandParams::default()).expect("valid");
        // √(1e6·(1/0.15 + 1/1.0)) = 2769 rad/s; 1 ms → ceil(5.54) = 6 sub-steps.
        assert!((hub.flange_mode_radps() - 2768.9).abs() < 0.5);
        assert_eq!(hub.substeps(1e-3), 6);
        let p = HubStandParams {
            hub_inertia_kgm2: 0.9,
            ..HubStandParams::default()
        };
        assert!(HubStand::new(&v, &p).is_err(), "J_sim = 0.83 − 0.9 < 0");
    }
}
