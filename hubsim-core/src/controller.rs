//! The controller model: what runs on the stand's real-time controller and makes four hub
//! dynamometers behave like wheels, tires, road and vehicle (DESIGN.md §1, DOMAIN.md §§1, 4).
//!
//! Each step it takes the measured hub torque per corner (from the torque flange; positive when
//! the vehicle drives the dyno), optionally the measured hub speed, and the operator's
//! conditions (surface friction per corner, load offsets, grade), and returns per dyno a speed
//! set-point and a torque feed-forward — or, in the torque modes, a torque demand.
//!
//! Wheel-slip mode (default), per corner, with the same physics as the road mounting
//! ([`crate::mounting::vehicle`]):
//! * virtual wheel `J_sim·dω/dt = T_hub − Fx·r + M_rr − c·(ω − ω_hub)` — `J_sim` is the inertia
//!   to simulate (default: the wheel's), `c` an adjustable damping to the measured hub speed
//!   (0 when the hub speed is not measured);
//! * transient tire slip and `Fx = f(κ', Fz, μ)` ([`crate::wheel`]), any tire model per corner;
//! * the virtual vehicle `m·dv/dt = ΣFx − (F_road(v) − ΣF_rr)`: the stand supplies the wheel's
//!   rotational mass, the tire's rolling resistance (at the virtual wheel) and the rest of the
//!   road load from f0–f2 (on the virtual body) — nothing counted twice;
//! * normal loads from the same pitch–heave body model as on the road
//!   ([`crate::vehicle::body`], bumps included), or quasi-statically (static split, weight
//!   transfer, grade) if the body model says so, plus the operator's offsets.
//!
//! Outputs: set-point `ω_sim`; feed-forward `J_dyno·dω_sim/dt − T_hub`, the torque the dyno must
//! apply so that its rotor follows the virtual wheel. A "rigid" option removes the slip (the
//! wheels turn at `v/r`). Other modes: road-load torque with inertia compensation (no slip; the
//! dyno's torque demand is `(J_dyno − J_sim)·α − share·r·(F_road + m·a)` from the measured hub
//! speed), constant speed, constant torque.
//!
//! Near standstill (wheel-slip mode, hub speed measured, both the hub and the virtual wheel
//! slower than `low_speed_band_radps`, left above twice that) the corner changes to torque
//! control: the virtual wheel turns with the measured hub and the dyno applies the virtual tire's
//! reaction `−Fx·r + M_rr`. Speed following cannot work there: a hub held by its brake does not
//! move, so the flange measures the dyno's own torque, and the feed-forward `J_dyno·α − T_hub`
//! feeds it back with the gain `J_dyno/J_sim − 1` (11.9 for the heavy dyno: unstable at once;
//! 0.47 for the light one, a limit cycle with the speed loop). In the band the wheel has the
//! hub's and rotor's inertia instead of its own; the band is 0.5 rad/s (0.15 m/s) by default.
//!
//! Faults: a hub torque or speed that is not finite or outside the plausible range is rejected;
//! the last good value is held, the fault counter rises, and when a corner has had no good value
//! for `fault_hold_s` the controller latches a safe ramp-down: every set-point falls to zero at
//! `ramp_down_rpm_per_s` with no feed-forward. Every set-point respects the dyno's torque limit
//! (feed-forward) and acceleration limit (set-point rate), and says when it was limited.
//! The step is infallible and allocation-free.

use crate::dyno::DynoParams;
use crate::rolling_resistance::{RollingInput, RollingResistance};
use crate::tire::{LongitudinalTire, Tire, TireInput};
use crate::units::rpm_to_radps;
use crate::vehicle::body::{self, BodyModel, BodyParams, BodyState, Bump};
use crate::vehicle::{static_and_transfer_loads_n, Vehicle};
use crate::wheel::TransientSlipParams;

/// Time constant of the hub-speed filter used in the low-speed band \[s\]: it keeps the
/// torque flange's mode (hundreds of hertz) out of the virtual tire.
pub const LOW_SPEED_FILTER_S: f64 = 0.002;

/// The virtual wheel is kept within the speed the dyno gains in this time at its acceleration
/// limit of the measured hub speed \[s\] (anti-windup when the dyno cannot follow; normal
/// tracking errors are a tenth of it).
pub const TRACKING_WINDOW_S: f64 = 0.01;

/// What the controller makes the dynos do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerMode {
    /// Wheel-slip simulation with speed following (default).
    WheelSlip,
    /// Road-load torque with inertia compensation, no slip.
    RoadLoadTorque,
    /// Every dyno at this wheel speed \[rpm\].
    ConstantSpeed(f64),
    /// Every driven dyno at this torque [N·m] (absorbing positive).
    ConstantTorque(f64),
}

/// Per-corner settings a test engineer adjusts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerSettings {
    /// Inertia the virtual wheel has [kg·m²].
    pub simulated_inertia_kgm2: f64,
    /// Damping between the virtual wheel and the measured hub speed [N·m·s/rad].
    pub damping_nms_per_rad: f64,
}

/// The validated controller.
#[derive(Debug, Clone)]
pub struct Controller {
    /// Vehicle (mass, road load, geometry, radii).
    pub vehicle: Vehicle,
    /// Tire per corner.
    pub tires: [Tire; 4],
    /// Rolling resistance per corner.
    pub rolling: [Option<RollingResistance>; 4],
    /// Transient slip.
    pub transient: TransientSlipParams,
    /// Per-corner settings.
    pub corners: [CornerSettings; 4],
    /// The dynos (rotor inertia for the feed-forward; limits).
    pub dynos: [DynoParams; 4],
    /// Driven corners (their dynos take the road load in the torque mode).
    pub driven: [bool; 4],
    /// Mode.
    pub mode: ControllerMode,
    /// No slip (wheels at v/r) in the wheel-slip mode.
    pub rigid: bool,
    /// Largest plausible hub torque [N·m]; beyond it a measurement is rejected.
    pub max_hub_torque_nm: f64,
    /// Time without a good measurement after which the controller ramps down \[s\].
    pub fault_hold_s: f64,
    /// Ramp-down rate [rpm/s].
    pub ramp_down_rpm_per_s: f64,
    /// The virtual body on its suspension.
    pub body: BodyParams,
    /// Bumps on the virtual road.
    pub bumps: Vec<Bump>,
    /// Wheel-slip mode, with the hub speed measured: below this hub speed [rad/s] (and until
    /// it exceeds twice it) the dyno applies the virtual tire's reaction torque and the virtual
    /// wheel turns with the hub; 0 disables.
    pub low_speed_band_radps: f64,
}

/// The controller's state (plain numbers).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerState {
    /// Virtual vehicle speed [m/s].
    pub v_mps: f64,
    /// Virtual distance \[m\].
    pub x_m: f64,
    /// Virtual acceleration of the last step [m/s²].
    pub a_mps2: f64,
    /// Virtual wheel speeds [rad/s].
    pub omega_radps: [f64; 4],
    /// Tire deflections \[m\].
    pub deflection_m: [f64; 4],
    /// Last accepted hub torque per corner [N·m].
    pub last_torque_nm: [f64; 4],
    /// Last accepted hub speed per corner [rad/s].
    pub last_speed_radps: [f64; 4],
    /// Time since the last accepted measurement per corner \[s\].
    pub bad_for_s: [f64; 4],
    /// Number of rejected measurements.
    pub fault_count: u64,
    /// Latched safe ramp-down.
    pub ramping_down: bool,
    /// Set-points of the last step [rad/s].
    pub setpoint_radps: [f64; 4],
    /// The virtual body's pitch and heave.
    pub body: BodyState,
    /// Corners in the low-speed band (wheel-slip mode).
    pub low_speed: [bool; 4],
    /// The measured hub speed, filtered for the low-speed band [rad/s].
    pub hub_speed_filtered_radps: [f64; 4],
}

/// Measurements and operator conditions for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerInput {
    /// Hub torque per corner from the torque flange [N·m].
    pub hub_torque_nm: [f64; 4],
    /// Hub speed per corner [rad/s]; NaN where not measured (wheel-slip mode) — required in the
    /// road-load torque mode.
    pub hub_speed_radps: [f64; 4],
    /// Surface friction per corner [-].
    pub mu: [f64; 4],
    /// Operator load offsets \[N\].
    pub load_offsets_n: [f64; 4],
    /// Grade \[rad\].
    pub grade_rad: f64,
}

/// What the controller commands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerOutput {
    /// Speed set-point per dyno [rad/s].
    pub speed_setpoint_radps: [f64; 4],
    /// Torque feed-forward (speed modes) or torque demand (torque modes) per dyno [N·m].
    pub torque_nm: [f64; 4],
    /// Tire force per corner \[N\].
    pub fx_n: [f64; 4],
    /// Transient slip per corner [-].
    pub slip: [f64; 4],
    /// Normal load per corner \[N\].
    pub fz_n: [f64; 4],
    /// The road load on the virtual body (D1 less the rolling resistance at the wheels) \[N\].
    pub road_force_n: f64,
    /// The measurement of this corner was rejected this step.
    pub rejected: [bool; 4],
    /// The set-point or torque of this corner was limited to what the dyno can do.
    pub limited: [bool; 4],
    /// By how much the request exceeded each limit.
    pub excess: [crate::dyno::DynoLimits; 4],
    /// The controller is ramping down.
    pub ramping_down: bool,
    /// This corner's dyno is torque-controlled this step (`torque_nm` is its demand, the
    /// set-point only follows): the wheel-slip mode's low-speed band.
    pub torque_control: [bool; 4],
}

impl Controller {
    /// The reference vehicle of DOMAIN.md §6 (linear tires, rolling resistance 0.008) on four
    /// `dyno`s in wheel-slip mode, simulating the real wheel inertia, front corners driven.
    pub fn reference(dyno: DynoParams) -> crate::error::Result<Self> {
        let vehicle = Vehicle::reference_params().build()?;
        let corners = [0, 1, 2, 3].map(|i| CornerSettings {
            simulated_inertia_kgm2: vehicle.wheel_inertia_kgm2[i],
            damping_nms_per_rad: 0.0,
        });
        Ok(Self {
            vehicle,
            tires: [0, 1, 2, 3].map(|_| Tire::Linear(crate::tire::LinearTire::reference())),
            rolling: [0, 1, 2, 3].map(|_| Some(RollingResistance::Constant { coefficient: 0.008 })),
            transient: TransientSlipParams::reference(),
            corners,
            dynos: [dyno; 4],
            driven: [true, true, false, false],
            mode: ControllerMode::WheelSlip,
            rigid: false,
            max_hub_torque_nm: 3.0 * dyno.peak_torque_nm,
            fault_hold_s: 0.1,
            ramp_down_rpm_per_s: 600.0,
            body: BodyParams::reference(),
            bumps: Vec::new(),
            low_speed_band_radps: 0.5,
        })
    }

    /// State at rest (or rolling at `v_mps`).
    pub fn initial_state(&self, v_mps: f64) -> ControllerState {
        let mut s = ControllerState {
            v_mps,
            ..ControllerState::default()
        };
        for i in 0..4 {
            s.omega_radps[i] = v_mps / self.vehicle.dynamic_radius_m[i];
            s.setpoint_radps[i] = s.omega_radps[i];
            s.last_speed_radps[i] = s.omega_radps[i];
        }
        s
    }

    /// One controller step of `dt_s`.
    pub fn step(
        &self,
        s: &mut ControllerState,
        input: &ControllerInput,
        dt_s: f64,
    ) -> ControllerOutput {
        let mut out = ControllerOutput::default();
        // 1. Measurements: reject what is not finite or not plausible, hold the last good value.
        let mut torque = [0.0; 4];
        let mut speed = [f64::NAN; 4];
        let needs_speed = matches!(self.mode, ControllerMode::RoadLoadTorque);
        for i in 0..4 {
            let t = input.hub_torque_nm[i];
            let w = input.hub_speed_radps[i];
            let speed_ok = if needs_speed {
                w.is_finite() && w.abs() < 1e4
            } else {
                w.is_nan() || (w.is_finite() && w.abs() < 1e4)
            };
            if t.is_finite() && t.abs() <= self.max_hub_torque_nm && speed_ok {
                s.last_torque_nm[i] = t;
                if w.is_finite() {
                    s.last_speed_radps[i] = w;
                }
                s.bad_for_s[i] = 0.0;
                speed[i] = w;
            } else {
                out.rejected[i] = true;
                s.fault_count += 1;
                s.bad_for_s[i] += dt_s;
                if needs_speed || w.is_finite() {
                    speed[i] = s.last_speed_radps[i];
                }
                if s.bad_for_s[i] > self.fault_hold_s {
                    s.ramping_down = true;
                }
            }
            torque[i] = s.last_torque_nm[i];
        }
        out.ramping_down = s.ramping_down;
        if s.ramping_down {
            let step = rpm_to_radps(self.ramp_down_rpm_per_s) * dt_s;
            for i in 0..4 {
                let sp = s.setpoint_radps[i];
                s.setpoint_radps[i] = if sp.abs() <= step {
                    0.0
                } else {
                    sp - step.copysign(sp)
                };
                out.speed_setpoint_radps[i] = s.setpoint_radps[i];
            }
            return out;
        }

        // 2. The virtual vehicle and wheels.
        let r = self.vehicle.dynamic_radius_m;
        let mass = self.vehicle.test_mass_kg;
        let geometry = &self.vehicle.geometry;
        let mut fz = match self.body.model {
            BodyModel::QuasiStatic => {
                static_and_transfer_loads_n(geometry, mass, s.a_mps2, input.grade_rad)
            }
            BodyModel::PitchHeave => {
                let (f, r) = body::axle_loads_n(
                    &self.body,
                    geometry,
                    mass,
                    &s.body,
                    s.x_m,
                    s.v_mps,
                    &self.bumps,
                );
                [0.5 * f, 0.5 * f, 0.5 * r, 0.5 * r]
            }
        };
        for i in 0..4 {
            fz[i] = (fz[i] + input.load_offsets_n[i]).max(0.0);
        }
        let v = s.v_mps;
        let mut rr_torque = [0.0; 4];
        let mut rr_force = 0.0;
        for i in 0..4 {
            if let Some(rr) = &self.rolling[i] {
                rr_torque[i] = rr.torque_nm(&RollingInput {
                    v_mps: s.omega_radps[i] * r[i],
                    fz_n: fz[i],
                    fx_n: 0.0,
                    r_m: r[i],
                    pressure_pa: None,
                    camber_rad: 0.0,
                });
                rr_force += -rr_torque[i] / r[i];
            }
        }
        let road_rest = self
            .vehicle
            .road_load
            .force_n(v, 0.0, input.grade_rad, mass)
            - rr_force;
        out.fz_n = fz;
        out.road_force_n = road_rest;
        let omega_prev = s.omega_radps;
        match self.mode {
            ControllerMode::WheelSlip if !self.rigid => {
                let mut fx_total = 0.0;
                for i in 0..4 {
                    let slip_speed = s.omega_radps[i] * r[i] - v;
                    let slip = self.transient.slip(s.deflection_m[i]);
                    out.slip[i] = slip;
                    let tire =
                        self.tires[i].fx_n(&TireInput::new(slip, fz[i]).with_mu(input.mu[i]));
                    out.fx_n[i] =
                        self.transient
                            .damped_force_n(tire, slip_speed, v, input.mu[i], fz[i]);
                    let c = &self.corners[i];
                    let damping = if speed[i].is_finite() {
                        c.damping_nms_per_rad * (s.omega_radps[i] - speed[i])
                    } else {
                        0.0
                    };
                    let band = self.low_speed_band_radps;
                    if speed[i].is_finite() && band > 0.0 {
                        s.low_speed[i] = if s.low_speed[i] {
                            speed[i].abs() < 2.0 * band
                        } else {
                            speed[i].abs() < band && s.omega_radps[i].abs() < band
                        };
                    }
                    if speed[i].is_finite() {
                        let a = dt_s / (LOW_SPEED_FILTER_S + dt_s);
                        s.hub_speed_filtered_radps[i] +=
                            a * (speed[i] - s.hub_speed_filtered_radps[i]);
                    }
                    if s.low_speed[i] {
                        // Near standstill the dyno applies the tire's reaction and the virtual
                        // wheel is the measured hub (a hub held by its brake cannot follow a
                        // virtual wheel; speed following would feed the dyno's own torque back
                        // through the brake).
                        s.omega_radps[i] = s.hub_speed_filtered_radps[i];
                        out.torque_control[i] = true;
                        out.torque_nm[i] = -out.fx_n[i] * r[i] + rr_torque[i];
                    } else {
                        let t_net = torque[i] - out.fx_n[i] * r[i] + rr_torque[i] - damping;
                        s.omega_radps[i] += dt_s * t_net / c.simulated_inertia_kgm2;
                        // Anti-windup: the virtual wheel stays within what the dyno can catch
                        // up in TRACKING_WINDOW_S of the measured hub. Beyond its limits the
                        // stand cannot be the road (that is reported); a virtual wheel
                        // running away from the real hub would only make the rest of the test
                        // meaningless and wind the loop up.
                        if speed[i].is_finite() {
                            let band = rpm_to_radps(self.dynos[i].max_acceleration_rpm_per_s)
                                * TRACKING_WINDOW_S;
                            let clamped = s.omega_radps[i].clamp(speed[i] - band, speed[i] + band);
                            if clamped != s.omega_radps[i] {
                                out.limited[i] = true;
                                s.omega_radps[i] = clamped;
                            }
                        }
                    }
                    fx_total += out.fx_n[i];
                }
                let v1 = v + dt_s * (fx_total - road_rest) / mass;
                for i in 0..4 {
                    let slip_speed = s.omega_radps[i] * r[i] - v1;
                    s.deflection_m[i] =
                        self.transient
                            .advance_deflection(s.deflection_m[i], slip_speed, v1, dt_s);
                }
                s.a_mps2 = (v1 - v) / dt_s;
                s.v_mps = v1;
            }
            ControllerMode::WheelSlip => {
                // Rigid: (m + ΣJ/r²)·dv/dt = Σ(T + M_rr)/r − F_rest; the wheels turn at v/r.
                let mut m_eff = mass;
                let mut drive = 0.0;
                for i in 0..4 {
                    m_eff += self.corners[i].simulated_inertia_kgm2 / (r[i] * r[i]);
                    drive += (torque[i] + rr_torque[i]) / r[i];
                }
                let v1 = v + dt_s * (drive - road_rest) / m_eff;
                s.a_mps2 = (v1 - v) / dt_s;
                s.v_mps = v1;
                for i in 0..4 {
                    s.omega_radps[i] = v1 / r[i];
                    let j = self.corners[i].simulated_inertia_kgm2;
                    out.fx_n[i] = (torque[i] + rr_torque[i] - j * s.a_mps2 / r[i]) / r[i];
                }
            }
            ControllerMode::RoadLoadTorque => {
                // No slip: the vehicle moves with the measured driven hubs.
                let (mut sum, mut n) = (0.0, 0.0);
                for i in 0..4 {
                    if self.driven[i] {
                        sum += speed[i] * r[i];
                        n += 1.0;
                    }
                }
                let v1 = if n > 0.0 { sum / n } else { v };
                let a = (v1 - v) / dt_s;
                s.a_mps2 = a;
                s.v_mps = v1;
                let road = self
                    .vehicle
                    .road_load
                    .force_n(v1, 0.0, input.grade_rad, mass);
                for i in 0..4 {
                    let alpha = (speed[i] - s.omega_radps[i]) / dt_s;
                    s.omega_radps[i] = speed[i];
                    let share = if self.driven[i] && n > 0.0 {
                        1.0 / n
                    } else {
                        0.0
                    };
                    // The torque the hub would see on the road, minus what the rotor's own
                    // inertia already provides: the dyno supplies the difference (absorbing).
                    out.torque_nm[i] = (self.dynos[i].rotor_inertia_kgm2
                        - self.corners[i].simulated_inertia_kgm2)
                        * alpha
                        - share * r[i] * (road + mass * a);
                }
            }
            ControllerMode::ConstantSpeed(rpm) => {
                for i in 0..4 {
                    s.omega_radps[i] = rpm_to_radps(rpm);
                }
                s.v_mps = s.omega_radps[0] * r[0];
            }
            ControllerMode::ConstantTorque(t) => {
                for i in 0..4 {
                    out.torque_nm[i] = if self.driven[i] { -t } else { 0.0 };
                    if speed[i].is_finite() {
                        s.omega_radps[i] = speed[i];
                    }
                }
            }
        }
        s.x_m += s.v_mps * dt_s;
        if self.body.model == BodyModel::PitchHeave {
            let f = fz[0] + fz[1] - input.load_offsets_n[0] - input.load_offsets_n[1];
            let r = fz[2] + fz[3] - input.load_offsets_n[2] - input.load_offsets_n[3];
            let fx_total: f64 = out.fx_n.iter().sum();
            body::step(
                &self.body,
                geometry,
                mass,
                &mut s.body,
                (f, r),
                fx_total,
                input.grade_rad,
                dt_s,
            );
        }

        // 3. Set-points and feed-forward within the dynos' limits.
        for i in 0..4 {
            let d = &self.dynos[i];
            let target = s.omega_radps[i];
            let alpha_max = rpm_to_radps(d.max_acceleration_rpm_per_s);
            let rate = (target - s.setpoint_radps[i]) / dt_s;
            let sp = if rate.abs() > alpha_max {
                out.limited[i] = true;
                // The excess is the virtual wheel's own acceleration beyond the limit (what
                // the test asks of the dyno), not the gap between set-point and target over one
                // step, which grows without bound once the set-point has fallen behind.
                let asked = (target - omega_prev[i]) / dt_s;
                out.excess[i].acceleration_excess_rpm_per_s =
                    crate::units::radps_to_rpm((asked.abs() - alpha_max).max(0.0));
                s.setpoint_radps[i] + alpha_max.copysign(rate) * dt_s
            } else {
                target
            };
            s.setpoint_radps[i] = sp;
            out.speed_setpoint_radps[i] = sp;
            let t = match self.mode {
                _ if out.torque_control[i] => out.torque_nm[i],
                ControllerMode::WheelSlip | ControllerMode::ConstantSpeed(_) => {
                    let alpha = (s.omega_radps[i] - omega_prev[i]) / dt_s;
                    d.rotor_inertia_kgm2 * alpha - torque[i]
                }
                _ => out.torque_nm[i],
            };
            let t_max = d.torque_limit_nm(sp);
            out.torque_nm[i] = if t.abs() > t_max {
                out.limited[i] = true;
                if t_max < d.peak_torque_nm {
                    out.excess[i].power_excess_nm = t.abs() - t_max;
                } else {
                    out.excess[i].torque_excess_nm = t.abs() - t_max;
                }
                t_max.copysign(t)
            } else {
                t
            };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller(mode: ControllerMode, rigid: bool) -> Controller {
        let mut c = Controller::reference(DynoParams::light_330kw()).expect("valid");
        c.mode = mode;
        c.rigid = rigid;
        c.max_hub_torque_nm = 5000.0;
        c
    }

    fn input(t: f64) -> ControllerInput {
        ControllerInput {
            hub_torque_nm: [t, t, 0.0, 0.0],
            hub_speed_radps: [f64::NAN; 4],
            mu: [0.85; 4],
            load_offsets_n: [0.0; 4],
            grade_rad: 0.0,
        }
    }

    #[test]
    fn constant_hub_torque_accelerates_the_virtual_vehicle_as_d2_says() {
        // 300 N·m on each front hub from 10 m/s for 2 s. D2 with the wheels' rotational mass:
        // (m + Σ J/r²)·a = Σ T/r − F_road(v) (the tires' rolling resistance is part of F_road).
        for rigid in [false, true] {
            let c = controller(ControllerMode::WheelSlip, rigid);
            let mut s = c.initial_state(10.0);
            let dt = 1e-3;
            for _ in 0..2000 {
                c.step(&mut s, &input(300.0), dt);
            }
            // Integrate D2 alone for reference.
            let m_eff = c.vehicle.test_mass_kg + c.vehicle.rotational_mass_kg;
            let mut v = 10.0;
            for _ in 0..2000 {
                let f = 2.0 * 300.0 / 0.3062
                    - c.vehicle
                        .road_load
                        .force_n(v, 0.0, 0.0, c.vehicle.test_mass_kg);
                v += dt * f / m_eff;
            }
            assert!(
                (s.v_mps - v).abs() / (v - 10.0) < 0.01,
                "rigid {rigid}: {} vs D2 {v}",
                s.v_mps
            );
        }
    }

    #[test]
    fn bad_measurements_are_held_counted_and_lead_to_a_ramp_down() {
        let c = controller(ControllerMode::WheelSlip, false);
        let mut s = c.initial_state(20.0);
        for _ in 0..100 {
            c.step(&mut s, &input(200.0), 1e-3);
        }
        let v_before = s.v_mps;
        // NaN on FL and an absurd torque on FR: rejected, the last good 200 N·m held.
        let mut bad = input(200.0);
        bad.hub_torque_nm[0] = f64::NAN;
        bad.hub_torque_nm[1] = 1e9;
        let out = c.step(&mut s, &bad, 1e-3);
        assert!(out.rejected[0] && out.rejected[1] && !out.rejected[2]);
        assert_eq!(s.last_torque_nm[0], 200.0);
        assert_eq!(s.fault_count, 2);
        assert!(s.v_mps > v_before, "still driven by the held torque");
        // Keep it bad for longer than the hold time: the controller ramps down at 600 rpm/s.
        let mut outs = Vec::new();
        for _ in 0..200 {
            outs.push(c.step(&mut s, &bad, 1e-3));
        }
        assert!(s.ramping_down);
        let last = outs[outs.len() - 1];
        let prev = outs[outs.len() - 2];
        let drop_rpm_per_s = (prev.speed_setpoint_radps[0] - last.speed_setpoint_radps[0]) / 1e-3
            * 30.0
            / std::f64::consts::PI;
        assert!((drop_rpm_per_s - 600.0).abs() < 1e-6, "{drop_rpm_per_s}");
        assert!(outs.iter().all(|o| o
            .speed_setpoint_radps
            .iter()
            .chain(o.torque_nm.iter())
            .all(|x| x.is_finite())));
    }

    #[test]
    fn set_points_respect_the_dyno_limits() {
        let mut c = controller(ControllerMode::ConstantSpeed(3000.0), false);
        c.dynos = [DynoParams::heavy_223kw(); 4];
        let mut s = c.initial_state(0.0);
        let out = c.step(&mut s, &input(0.0), 1e-3);
        // 0 → 3000 rpm in one step asks 3e6 rpm/s: the set-point moves by 8800 rpm/s · 1 ms.
        assert!(out.limited[0]);
        let sp_rpm = out.speed_setpoint_radps[0] * 30.0 / std::f64::consts::PI;
        assert!((sp_rpm - 8.8).abs() < 1e-9, "{sp_rpm}");
        assert!(out.torque_nm.iter().all(|t| t.abs() <= 8109.0));
    }
}
