//! The road ground side: each wheel with its real inertia and tire on the road, the vehicle body
//! moving on it (DESIGN.md §1: the reference every stand is compared against).
//!
//! Per wheel `J_w·dω/dt = T_hub − Fx·r + M_rr − T_brake` with the transient tire force
//! `Fx = f(κ', Fz, μ)` ([`crate::wheel`]); the body `m·dv/dt = ΣFx − (F_road(v) − ΣF_rr)` (D2,
//! with the rolling resistance taken out of D1 because it acts at the wheels: nothing counted
//! twice); normal loads from the pitch–heave body model (or quasi-statically) plus the operator's
//! offsets.

use crate::mounting::contact::{advance_deflection, advance_wheel, contact, Contact};
use crate::mounting::vehicle::{MountedState, MountedVehicle, StepSignals, VehicleCommand};
use crate::surface::CornerSurfaces;
use crate::vehicle::body::{self, BodyModel};
use crate::vehicle::static_and_transfer_loads_n;

/// Advances the wheels, tires and body on the road by `dt` \[s\], with the hub torques of this
/// step in `sig`; fills the tire signals.
#[inline(always)] // one call site: the mounting's step
pub(crate) fn step_corners(
    m: &MountedVehicle,
    s: &mut MountedState,
    cmd: &VehicleCommand,
    surfaces: &CornerSurfaces,
    dt: f64,
    sig: &mut StepSignals,
) {
    let v = s.v_mps;
    // Normal loads, surfaces, tire forces, rolling resistance.
    let mass = m.vehicle.test_mass_kg;
    let geometry = &m.vehicle.geometry;
    sig.fz_n = match m.body.model {
        BodyModel::QuasiStatic => {
            static_and_transfer_loads_n(geometry, mass, s.a_mps2, cmd.grade_rad)
        }
        BodyModel::PitchHeave => {
            let (f, r) = body::axle_loads_n(&m.body, geometry, mass, &s.body, s.x_m, v, &m.bumps);
            [0.5 * f, 0.5 * f, 0.5 * r, 0.5 * r]
        }
    };
    for i in 0..4 {
        sig.fz_n[i] = (sig.fz_n[i] + cmd.load_offsets_n[i]).max(0.0);
    }
    let mu = surfaces.mu_at(v);
    let mut contacts = [Contact::default(); 4];
    let mut rr_force_total = 0.0;
    for i in 0..4 {
        contacts[i] = contact(m, s, i, v, sig.fz_n[i], mu[i], 1.0);
        sig.slip[i] = contacts[i].slip;
        sig.fx_n[i] = contacts[i].fx_n;
        rr_force_total += -contacts[i].rr_torque_nm / m.radius(i);
    }
    sig.road_force_n = m
        .vehicle
        .road_load
        .force_n(v, cmd.headwind_mps, cmd.grade_rad, mass)
        - rr_force_total;

    // Wheels with their brakes.
    let caps = m.brakes.capacities_nm(cmd.brake);
    let mut fx_total = 0.0;
    let mut hub_power = 0.0;
    let mut wheel_avg = [0.0; 4];
    for i in 0..4 {
        wheel_avg[i] = advance_wheel(m, s, i, &contacts[i], caps[i], dt, sig);
        hub_power += sig.hub_torque_nm[i] * wheel_avg[i];
        fx_total += sig.fx_n[i];
    }
    s.energy.wheel_work_positive_j += hub_power.max(0.0) * dt;

    // Body: pitch and heave under the axle loads of this step, then the longitudinal motion.
    if m.body.model == BodyModel::PitchHeave {
        let f = sig.fz_n[0] + sig.fz_n[1] - cmd.load_offsets_n[0] - cmd.load_offsets_n[1];
        let r = sig.fz_n[2] + sig.fz_n[3] - cmd.load_offsets_n[2] - cmd.load_offsets_n[3];
        body::step(
            &m.body,
            geometry,
            mass,
            &mut s.body,
            (f, r),
            fx_total,
            cmd.grade_rad,
            dt,
        );
    }
    let v1 = v + dt * (fx_total - sig.road_force_n) / mass;
    let v_avg = 0.5 * (v + v1);
    s.energy.road_work_j += sig.road_force_n * v_avg * dt;
    for i in 0..4 {
        s.energy.slip_loss_j += sig.fx_n[i] * (wheel_avg[i] * m.radius(i) - v_avg) * dt;
    }
    s.v_mps = v1;
    s.a_mps2 = (v1 - v) / dt;
    s.x_m += v1 * dt;
    s.t_s += dt;

    // Tire deflections from the new speeds.
    for i in 0..4 {
        advance_deflection(m, s, i, s.v_mps, dt);
    }
}
