//! The vehicle under test on any mounting: its powertrain, brakes and hubs are the same on the
//! road, the roller and the hub stand; [`MountedVehicle::ground`] says what the hubs are coupled
//! to ([`crate::mounting::road`], [`crate::mounting::roller`], [`crate::mounting::hub`]).
//!
//! Bodies: engine crankshaft; gearbox input shaft (its own speed in neutral, tied to the carrier
//! in gear); the differential carrier; per corner the wheel (road, roller) or the hub (hub
//! stand); and what the ground side adds (the vehicle body, the drums, the dyno rotors).
//! Couplings: the clutch and the brakes as friction elements ([`crate::friction`]), the gearbox
//! as an ideal ratio with efficiency, one open differential with half-shafts per driven axle
//! ([`crate::powertrain::driveline`]).
//!
//! Step: forces from the state at the start of the step (explicit), then all speeds
//! (semi-implicit Euler: the friction elements solved for sticking within the step), then
//! angles and deflections from the new speeds. [`MountedVehicle::max_stable_dt_s`] gives the
//! largest stable step from the parameters (3.06 ms for the reference vehicle on the road, whose
//! stiffest mode is the carrier on its shafts in neutral at 327 rad/s; the default step is
//! 1 ms), and a test shows the run diverging, and the fault being flagged, beyond the bound.
//!
//! How the road load is split on the road (nothing counted twice; the stands: their modules):
//! the vehicle's road-load coefficients are the total a coast-down measures. The tire rolling-resistance model acts at each wheel as a
//! torque, and the body receives the rest, `F_road(v) − Σ F_rr,i`. The driveline in neutral has
//! no drag of its own here (its drag is in the coefficients). The vehicle's `rotational_mass`
//! parameter is not used: the wheels, the driveline and the engine are simulated with their own
//! inertias.

use crate::brakes::BrakeParams;
use crate::friction::stick_or_slip;
use crate::mounting::energy::EnergyAccount;
use crate::mounting::Ground;
use crate::powertrain::clutch::ClutchParams;
use crate::powertrain::driveline::AxleShafts;
use crate::powertrain::engine::{EngineOutput, EngineState};
use crate::powertrain::gearbox::GearboxParams;
use crate::powertrain::prime::PrimeMover;
use crate::powertrain::Drive;
use crate::rolling_resistance::RollingResistance;
use crate::surface::CornerSurfaces;
use crate::tire::{LongitudinalTire, Tire, TireInput};
use crate::vehicle::body::{BodyParams, BodyState, Bump};
use crate::vehicle::{static_and_transfer_loads_n, Vehicle};
use crate::wheel::TransientSlipParams;

/// Everything the road mounting is built from (validated parts).
#[derive(Debug, Clone)]
pub struct MountedVehicle {
    /// The vehicle.
    pub vehicle: Vehicle,
    /// Driven axles.
    pub drive: Drive,
    /// Engine or electric motor.
    pub engine: PrimeMover,
    /// Clutch.
    pub clutch: ClutchParams,
    /// Gearbox and final drive.
    pub gearbox: GearboxParams,
    /// Shafts of the front (0) and rear (1) axle.
    pub axles: [AxleShafts; 2],
    /// Brakes.
    pub brakes: BrakeParams,
    /// Tire of each wheel (FL, FR, RL, RR).
    pub tires: [Tire; 4],
    /// Rolling resistance of each wheel, if modelled (else all road load acts on the body).
    pub rolling: [Option<RollingResistance>; 4],
    /// Transient slip.
    pub transient: TransientSlipParams,
    /// Body on its suspension.
    pub body: BodyParams,
    /// Bumps on the road.
    pub bumps: Vec<Bump>,
    /// What the hubs are coupled to (default: the road).
    pub ground: Ground,
}

/// Driver (or operator) commands for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleCommand {
    /// Throttle 0–1.
    pub throttle: f64,
    /// Brake demand 0–1.
    pub brake: f64,
    /// Clutch engagement 0 (open) – 1 (closed).
    pub clutch: f64,
    /// Gear (0 = neutral).
    pub gear: u8,
    /// Road grade \[rad\], uphill positive.
    pub grade_rad: f64,
    /// Headwind [m/s].
    pub headwind_mps: f64,
    /// Operator's load offsets added to the normal loads \[N\] (FL, FR, RL, RR).
    pub load_offsets_n: [f64; 4],
}

/// The state of the road mounting (plain numbers; `Copy`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MountedState {
    /// Time \[s\].
    pub t_s: f64,
    /// Distance travelled \[m\].
    pub x_m: f64,
    /// Vehicle speed [m/s].
    pub v_mps: f64,
    /// Acceleration over the last step [m/s²].
    pub a_mps2: f64,
    /// Engine.
    pub engine: EngineState,
    /// Gearbox input shaft speed [rad/s].
    pub omega_in_radps: f64,
    /// Differential carrier speed [rad/s].
    pub omega_carrier_radps: f64,
    /// Half-shaft wind-up per axle \[rad\].
    pub windup_rad: [f64; 2],
    /// Wheel speeds [rad/s].
    pub omega_wheel_radps: [f64; 4],
    /// Tire contact deflections \[m\].
    pub deflection_m: [f64; 4],
    /// Engaged gear (0 = neutral).
    pub gear: u8,
    /// True when the clutch sticks.
    pub clutch_locked: bool,
    /// True when each wheel's brake holds it at rest.
    pub brake_holding: [bool; 4],
    /// Body pitch and heave.
    pub body: BodyState,
    /// Set when a non-finite value appeared: the state is frozen from then on.
    pub fault: bool,
    /// Energy bookkeeping.
    pub energy: EnergyAccount,
    /// The stand's own state (drums, dynos, controller; unused on the road).
    pub stand: StandState,
}

/// The state of a stand's ground side (plain numbers; the part of the mounting not in use stays
/// at its default).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StandState {
    /// Hub stand: controller, dynos, flanges.
    pub hub: crate::mounting::hub::HubState,
    /// Roller stand: the drum's motor.
    pub roller: crate::mounting::roller::RollerState,
}

/// Per-dynamometer signals of one step (hub stand; on the roller the drum's).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DynoSignals {
    /// Speed the controller model wants (the virtual wheel) [rad/s].
    pub target_radps: [f64; 4],
    /// Speed set-point sent to the drive, within its limits [rad/s].
    pub setpoint_radps: [f64; 4],
    /// Rotor speed [rad/s].
    pub speed_radps: [f64; 4],
    /// Drive torque [N·m] (or, on the roller, the motor force at the drum surface \[N\]).
    pub torque_nm: [f64; 4],
    /// Measured torque-flange torque (after noise and filter) [N·m].
    pub flange_torque_nm: [f64; 4],
    /// The limits the drive met this step.
    pub limits: [crate::dyno::DynoLimits; 4],
    /// The controller limited this corner's set-point or feed-forward.
    pub controller_limited: [bool; 4],
    /// Measurements the controller rejected this step.
    pub rejected: [bool; 4],
    /// The controller is ramping down after a measurement fault.
    pub ramping_down: bool,
}

/// Signals of one step, for output and for the driver.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepSignals {
    /// Engine output.
    pub engine: EngineOutput,
    /// Clutch torque [N·m].
    pub clutch_torque_nm: f64,
    /// Shaft torque per wheel (the hub torque; 0 on undriven wheels) [N·m].
    pub hub_torque_nm: [f64; 4],
    /// Longitudinal tire force per wheel \[N\].
    pub fx_n: [f64; 4],
    /// Normal load per wheel \[N\].
    pub fz_n: [f64; 4],
    /// Transient slip per wheel [-].
    pub slip: [f64; 4],
    /// Brake torque per wheel [N·m].
    pub brake_torque_nm: [f64; 4],
    /// Road load on the body \[N\].
    pub road_force_n: f64,
    /// The dynamometers (stands only).
    pub dyno: DynoSignals,
}

/// One semi-implicit step of a body of inertia `j_kgm2` at speed `w0_radps` under the torque
/// `others_nm` and a brake (or other dry friction to ground) of capacity `capacity_nm`: the brake
/// torque that stops the body within the step if it can ([`stick_or_slip`]).
/// Returns the new speed, the brake torque (opposing rotation) and whether it holds.
#[inline]
pub(crate) fn braked_body(
    j_kgm2: f64,
    w0_radps: f64,
    others_nm: f64,
    capacity_nm: f64,
    dt_s: f64,
) -> (f64, f64, bool) {
    let (t_b, holding) = stick_or_slip(j_kgm2 * w0_radps / dt_s + others_nm, capacity_nm);
    (w0_radps + dt_s * (others_nm - t_b) / j_kgm2, t_b, holding)
}

impl MountedVehicle {
    /// Radius of each wheel \[m\].
    pub(crate) fn radius(&self, i: usize) -> f64 {
        self.vehicle.dynamic_radius_m[i]
    }

    /// Inertia of the input side seen at the carrier in `gear` [kg·m²].
    fn carrier_inertia(&self, gear: u8) -> f64 {
        let jc = self.gearbox.output_inertia_kgm2;
        match self.gearbox.total_ratio(gear) {
            Some(i) => jc + i * i * self.gearbox.input_inertia_kgm2,
            None => jc,
        }
    }

    /// Kinetic energy of all bodies of the mounting \[J\] (on a hub stand the hubs and the dyno
    /// rotors instead of the wheels and the vehicle; on a roller the drum instead of the vehicle).
    pub fn kinetic_energy_j(&self, s: &MountedState) -> f64 {
        let half = 0.5;
        let driveline =
            half * self.engine.inertia_kgm2() * s.engine.omega_radps * s.engine.omega_radps
                + half
                    * self.gearbox.output_inertia_kgm2
                    * s.omega_carrier_radps
                    * s.omega_carrier_radps
                + half * self.gearbox.input_inertia_kgm2 * s.omega_in_radps * s.omega_in_radps;
        let ground = match &self.ground {
            Ground::Road => {
                let mut e = half * self.vehicle.test_mass_kg * s.v_mps * s.v_mps;
                for i in 0..4 {
                    e += half
                        * self.vehicle.wheel_inertia_kgm2[i]
                        * s.omega_wheel_radps[i]
                        * s.omega_wheel_radps[i];
                }
                e
            }
            Ground::Roller(roller) => roller.kinetic_energy_j(self, s),
            Ground::Hub(hub) => hub.kinetic_energy_j(s),
        };
        driveline + ground
    }

    /// The equivalent translational mass of everything that rotates with the wheels in neutral
    /// \[kg\]: `Σ I_wheel/r² + J_carrier/r_driven²` (the input shaft and engine are decoupled).
    pub fn rotating_mass_in_neutral_kg(&self) -> f64 {
        let wheels = self.vehicle.wheel_rotational_mass_kg();
        let axle = if self.drive.drives_axle(0) { 0 } else { 2 };
        let r = self.radius(axle);
        wheels + self.gearbox.output_inertia_kgm2 / (r * r)
    }

    /// The largest step the semi-implicit Euler integration of this vehicle takes stably \[s\].
    ///
    /// The stiffest modes are a wheel on its tire and shaft,
    /// `ω_w = √((C_κ/σ·r² + 2·k_ψ)/J_w)` (tire stiffness at 1.5 × the static load), and the
    /// differential carrier on its shafts in neutral, `ω_c = √(4·k_ψ/J_carrier)`. Symplectic
    /// Euler is stable for `ω·dt < 2`; this returns `1/ω_max`, half that bound, as a margin for
    /// the damping terms and the load changes. On a hub stand the virtual wheel (`J_sim` on
    /// the tire) and the hub on its shafts count too; the flange is sub-stepped.
    pub fn max_stable_dt_s(&self) -> f64 {
        let static_loads = static_and_transfer_loads_n(
            &self.vehicle.geometry,
            self.vehicle.test_mass_kg,
            0.0,
            0.0,
        );
        let mut omega_max: f64 = 0.0;
        for i in 0..4 {
            let fz = 1.5 * static_loads[i];
            let c_kappa = self.tires[i].slip_stiffness_n(&TireInput::new(0.0, fz));
            let r = self.radius(i);
            let axle = i / 2;
            let k_shaft = if self.drive.drives_axle(axle) {
                2.0 * self.axles[axle].stiffness_nm_per_rad
            } else {
                0.0
            };
            let k = c_kappa / self.transient.relaxation_length_m * r * r + k_shaft;
            omega_max = omega_max.max((k / self.vehicle.wheel_inertia_kgm2[i]).sqrt());
            if self.drive.drives_axle(axle) {
                omega_max = omega_max.max(
                    (4.0 * self.axles[axle].stiffness_nm_per_rad
                        / self.gearbox.output_inertia_kgm2)
                        .sqrt(),
                );
            }
        }
        if let Ground::Hub(hub) = &self.ground {
            omega_max = omega_max.max(hub.stiffest_mode_radps(self));
        }
        1.0 / omega_max
    }

    /// Elastic energy of the half-shafts (and, on a hub stand, the torque flanges) \[J\].
    pub fn elastic_energy_j(&self, s: &MountedState) -> f64 {
        let shafts: f64 = (0..2)
            .filter(|&a| self.drive.drives_axle(a))
            .map(|a| 0.5 * self.axles[a].stiffness_nm_per_rad * s.windup_rad[a] * s.windup_rad[a])
            .sum();
        match &self.ground {
            Ground::Hub(hub) => shafts + hub.elastic_energy_j(s),
            _ => shafts,
        }
    }

    /// A state at rest with the engine idling in neutral, clutch closed.
    pub fn initial_state(&self, v_mps: f64) -> MountedState {
        let mut s = MountedState {
            v_mps,
            clutch_locked: true,
            ..MountedState::default()
        };
        s.engine.omega_radps = self.engine.rest_radps();
        s.omega_in_radps = s.engine.omega_radps;
        for i in 0..4 {
            s.omega_wheel_radps[i] = v_mps / self.radius(i);
        }
        s.omega_carrier_radps = self.carrier_speed_of_wheels(&s);
        match &self.ground {
            Ground::Road => {}
            Ground::Roller(roller) => roller.initialise(self, &mut s),
            Ground::Hub(hub) => hub.initialise(self, &mut s),
        }
        s.energy.kinetic_start_j = self.kinetic_energy_j(&s);
        s.energy.elastic_start_j = self.elastic_energy_j(&s);
        s
    }

    /// A state rolling at `v_mps` in `gear` with the clutch closed and the engine at the gear's
    /// speed (or idling in neutral).
    pub fn rolling_state(&self, v_mps: f64, gear: u8) -> MountedState {
        self.rolling_state_with_clutch(v_mps, gear, true)
    }

    /// A state rolling at `v_mps` in `gear`; with the clutch closed as
    /// [`MountedVehicle::rolling_state`], with it open the input shaft turns with the carrier
    /// and the engine idles on its own.
    pub fn rolling_state_with_clutch(
        &self,
        v_mps: f64,
        gear: u8,
        clutch_closed: bool,
    ) -> MountedState {
        let mut s = self.initial_state(v_mps);
        if !clutch_closed {
            s.clutch_locked = false;
            if let Some(i) = self.gearbox.total_ratio(gear) {
                s.gear = gear;
                s.omega_in_radps = i * s.omega_carrier_radps;
            }
            s.energy.kinetic_start_j = self.kinetic_energy_j(&s);
            return s;
        }
        if let Some(i) = self.gearbox.total_ratio(gear) {
            s.gear = gear;
            s.omega_in_radps = i * s.omega_carrier_radps;
            s.engine.omega_radps = s.omega_in_radps.max(self.engine.rest_radps());
            s.omega_in_radps = s.engine.omega_radps;
            s.omega_carrier_radps = s.omega_in_radps / i;
        }
        s.energy.kinetic_start_j = self.kinetic_energy_j(&s);
        s
    }

    /// Carrier speed that matches the driven wheels' mean speed [rad/s].
    fn carrier_speed_of_wheels(&self, s: &MountedState) -> f64 {
        let axle = if self.drive.drives_axle(0) { 0 } else { 1 };
        0.5 * (s.omega_wheel_radps[2 * axle] + s.omega_wheel_radps[2 * axle + 1])
    }

    /// One step of `dt_s`. Infallible and allocation-free; a non-finite result freezes the state
    /// and sets `fault`.
    pub fn step(
        &self,
        s: &mut MountedState,
        cmd: &VehicleCommand,
        surfaces: &CornerSurfaces,
        dt_s: f64,
    ) -> StepSignals {
        if s.fault {
            return StepSignals::default();
        }
        let before = *s;
        let signals = self.advance(s, cmd, surfaces, dt_s);
        let finite = s.v_mps.is_finite()
            && s.engine.omega_radps.is_finite()
            && s.omega_carrier_radps.is_finite()
            && s.omega_wheel_radps.iter().all(|w| w.is_finite())
            && s.deflection_m.iter().all(|u| u.is_finite());
        if !finite {
            *s = before;
            s.fault = true;
        }
        signals
    }

    fn advance(
        &self,
        s: &mut MountedState,
        cmd: &VehicleCommand,
        surfaces: &CornerSurfaces,
        dt: f64,
    ) -> StepSignals {
        let mut sig = StepSignals::default();

        // Gear engagement: the synchroniser brings the input shaft to the speed the gear and the
        // carrier dictate. The output side is tied through the shafts and tires to the wheels
        // and the vehicle, whose inertia dwarfs the input shaft's, so the carrier keeps its speed
        // and the synchroniser dissipates the input shaft's kinetic-energy difference.
        if cmd.gear != s.gear && cmd.gear as usize <= self.gearbox.ratios.len() {
            if let Some(i) = self.gearbox.total_ratio(cmd.gear) {
                let jg = self.gearbox.input_inertia_kgm2;
                let synced = i * s.omega_carrier_radps;
                s.energy.synchro_loss_j += 0.5 * jg * (s.omega_in_radps.powi(2) - synced.powi(2));
                s.omega_in_radps = synced;
            }
            s.gear = cmd.gear;
        }

        // Engine.
        sig.engine = self.engine.step(&mut s.engine, cmd.throttle, dt);
        let t_e = sig.engine.torque_nm;
        let j_e = self.engine.inertia_kgm2();

        // Half-shafts through the open differentials.
        let mut carrier_load = 0.0;
        let mut windup_rate = [0.0; 2];
        for a in 0..2 {
            if !self.drive.drives_axle(a) {
                continue;
            }
            windup_rate[a] = 2.0 * s.omega_carrier_radps
                - s.omega_wheel_radps[2 * a]
                - s.omega_wheel_radps[2 * a + 1];
            let t = self.axles[a].torque_nm(s.windup_rad[a], windup_rate[a]);
            sig.hub_torque_nm[2 * a] = t;
            sig.hub_torque_nm[2 * a + 1] = t;
            carrier_load += 2.0 * t;
        }

        // Engine, clutch, gearbox, carrier.
        let capacity = self.clutch.capacity_nm(cmd.clutch);
        let (omega_e0, omega_in0, omega_c0) = (
            s.engine.omega_radps,
            s.omega_in_radps,
            s.omega_carrier_radps,
        );
        match self.gearbox.total_ratio(s.gear) {
            Some(i) => {
                let j_c = self.carrier_inertia(s.gear);
                let eta = self.gearbox.total_efficiency();
                // Sticking torque for an efficiency factor: the clutch torque that makes
                // ω_e = i·ω_c at the end of the step.
                let sticking = |eta_f: f64| {
                    (omega_e0 - i * omega_c0 + dt * (t_e / j_e + i * carrier_load / j_c))
                        / (dt * (1.0 / j_e + i * i * eta_f / j_c))
                };
                // Power flows into the gearbox when T·ω_in > 0: output torque η·i·T; else i·T/η.
                let mut eta_f = eta;
                let mut t_stick = sticking(eta_f);
                if t_stick * omega_in0 < 0.0 {
                    eta_f = 1.0 / eta;
                    t_stick = sticking(eta_f);
                }
                let (t_cl, locked) = stick_or_slip(t_stick, capacity);
                let eta_used = if t_cl * omega_in0 >= 0.0 {
                    eta
                } else {
                    1.0 / eta
                };
                s.engine.omega_radps = omega_e0 + dt * (t_e - t_cl) / j_e;
                s.omega_carrier_radps = omega_c0 + dt * (i * eta_used * t_cl - carrier_load) / j_c;
                s.omega_in_radps = i * s.omega_carrier_radps;
                s.clutch_locked = locked;
                sig.clutch_torque_nm = t_cl;
                let e_avg = 0.5 * (omega_e0 + s.engine.omega_radps);
                let in_avg = 0.5 * (omega_in0 + s.omega_in_radps);
                s.energy.clutch_loss_j += t_cl * (e_avg - in_avg) * dt;
                s.energy.gearbox_loss_j += t_cl * in_avg * (1.0 - eta_used) * dt;
            }
            None => {
                let j_g = self.gearbox.input_inertia_kgm2;
                let t_stick =
                    (omega_e0 - omega_in0 + dt * t_e / j_e) / (dt * (1.0 / j_e + 1.0 / j_g));
                let (t_cl, locked) = stick_or_slip(t_stick, capacity);
                s.engine.omega_radps = omega_e0 + dt * (t_e - t_cl) / j_e;
                s.omega_in_radps = omega_in0 + dt * t_cl / j_g;
                s.omega_carrier_radps =
                    omega_c0 - dt * carrier_load / self.gearbox.output_inertia_kgm2;
                s.clutch_locked = locked;
                sig.clutch_torque_nm = t_cl;
                let e_avg = 0.5 * (omega_e0 + s.engine.omega_radps);
                let in_avg = 0.5 * (omega_in0 + s.omega_in_radps);
                s.energy.clutch_loss_j += t_cl * (e_avg - in_avg) * dt;
            }
        }
        s.energy.engine_work_j += t_e * 0.5 * (omega_e0 + s.engine.omega_radps) * dt;

        // The ground side: wheels on the road or on drums, or hubs on dynamometers.
        match &self.ground {
            Ground::Road => {
                crate::mounting::road::step_corners(self, s, cmd, surfaces, dt, &mut sig)
            }
            Ground::Roller(roller) => roller.step_corners(self, s, cmd, surfaces, dt, &mut sig),
            Ground::Hub(hub) => hub.step_corners(self, s, cmd, surfaces, dt, &mut sig),
        }

        // Half-shaft wind-up from the new speeds.
        for a in 0..2 {
            if self.drive.drives_axle(a) {
                let rate1 = 2.0 * s.omega_carrier_radps
                    - s.omega_wheel_radps[2 * a]
                    - s.omega_wheel_radps[2 * a + 1];
                let rate_avg = 0.5 * (windup_rate[a] + rate1);
                s.energy.shaft_damping_loss_j +=
                    self.axles[a].damping_nms_per_rad * windup_rate[a] * rate_avg * dt;
                s.windup_rad[a] += dt * rate1;
            }
        }
        sig
    }
}

impl MountedVehicle {
    /// The reference vehicle of DOMAIN.md §6 on the road: linear tires with slip slope 34,
    /// rolling-resistance coefficient 0.008 (assumed typical; 113.8 N of the 120 N f0), the
    /// reference powertrain, brakes and transient slip.
    pub fn reference() -> crate::error::Result<Self> {
        let vehicle = Vehicle::reference_params().build()?;
        let pt = crate::powertrain::PowertrainParams::reference();
        Self::new(
            vehicle,
            &pt,
            BrakeParams::reference(),
            [0, 1, 2, 3].map(|_| Tire::Linear(crate::tire::LinearTire::reference())),
            [0, 1, 2, 3].map(|_| Some(RollingResistance::Constant { coefficient: 0.008 })),
            TransientSlipParams::reference(),
            BodyParams::reference(),
            Vec::new(),
        )
    }

    /// Validates and assembles the parts.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        vehicle: Vehicle,
        powertrain: &crate::powertrain::PowertrainParams,
        brakes: BrakeParams,
        tires: [Tire; 4],
        rolling: [Option<RollingResistance>; 4],
        transient: TransientSlipParams,
        body: BodyParams,
        bumps: Vec<Bump>,
    ) -> crate::error::Result<Self> {
        body.validate()?;
        for (i, b) in bumps.iter().enumerate() {
            crate::error::check_range(&format!("bump[{i}].length_m"), b.length_m, 0.01, 100.0)?;
            crate::error::check_range(&format!("bump[{i}].height_m"), b.height_m, -0.5, 0.5)?;
            crate::error::check_range(&format!("bump[{i}].at_m"), b.at_m, -1e7, 1e7)?;
        }
        // An electric drive is the same driveline with the motor as the prime mover, a clutch that
        // never slips and one gear: the reduction.
        let (engine, clutch, gearbox) = match powertrain.kind {
            crate::powertrain::PowertrainKind::Combustion => {
                powertrain.clutch.validate()?;
                powertrain.gearbox.validate()?;
                (
                    PrimeMover::Engine(powertrain.engine.build()?),
                    powertrain.clutch,
                    powertrain.gearbox.clone(),
                )
            }
            crate::powertrain::PowertrainKind::Electric => {
                let m = powertrain.motor;
                m.validate()?;
                let gearbox = GearboxParams {
                    ratios: vec![m.reduction_ratio],
                    efficiency: m.reduction_efficiency,
                    final_drive_ratio: 1.0,
                    final_drive_efficiency: 1.0,
                    input_inertia_kgm2: 1e-4,
                    output_inertia_kgm2: powertrain.gearbox.output_inertia_kgm2,
                    shift_time_s: powertrain.gearbox.shift_time_s,
                };
                (
                    PrimeMover::Motor(m),
                    ClutchParams { max_torque_nm: 1e7 },
                    gearbox,
                )
            }
        };
        powertrain.shafts.validate()?;
        brakes.validate()?;
        transient.validate()?;
        Ok(Self {
            vehicle,
            drive: powertrain.drive,
            engine,
            clutch,
            gearbox,
            axles: [powertrain.shafts.axle(0), powertrain.shafts.axle(1)],
            brakes,
            tires,
            rolling,
            transient,
            body,
            bumps,
            ground: Ground::Road,
        })
    }

    /// The same vehicle coupled to `ground` (a roller or a hub stand built for it).
    pub fn mounted_on(mut self, ground: Ground) -> Self {
        self.ground = ground;
        self
    }

    /// A robot driver with `params`, calibrated to this vehicle.
    pub fn robot(&self, params: crate::driver::DriverParams) -> crate::driver::Driver {
        crate::driver::Driver::new(params, self.driver_model(), self.gearbox.shift_time_s)
    }

    /// The robot driver's model of this vehicle.
    pub fn driver_model(&self) -> crate::driver::VehicleModel {
        let axle = if self.drive.drives_axle(0) { 0 } else { 2 };
        let r = self.vehicle.dynamic_radius_m[axle];
        let wheels = self.vehicle.wheel_rotational_mass_kg();
        crate::driver::VehicleModel {
            mass_kg: self.vehicle.test_mass_kg + wheels,
            engine_inertia_kgm2: self.engine.inertia_kgm2(),
            wheel_radius_m: r,
            ratios: (1..=self.gearbox.gears())
                .filter_map(|g| self.gearbox.total_ratio(g))
                .collect(),
            efficiency: self.gearbox.total_efficiency(),
            road_load_abc: (
                self.vehicle.road_load.a_n,
                self.vehicle.road_load.b_n_per_mps,
                self.vehicle.road_load.c_n_per_mps2,
            ),
            max_brake_force_n: self.brakes.max_force_n(r),
            clutch_max_torque_nm: self.clutch.max_torque_nm,
            electric: self.engine.is_electric(),
        }
    }
}
