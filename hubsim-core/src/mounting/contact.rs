//! A wheel with its tire on a moving surface — the road, or a roller's drum: the part of the
//! road and roller mountings that is the same.
//!
//! Tire force `Fx = f(κ', Fz, μ) + d(v_slip)` (the sum within friction) from the transient slip
//! ([`crate::wheel`]), the
//! rolling-resistance torque at the wheel, and the wheel `J_w·dω/dt = T_hub − Fx·r + M_rr −
//! T_brake` with the brake solved for sticking within the step ([`braked_body`]).

use crate::mounting::vehicle::{braked_body, MountedState, MountedVehicle, StepSignals};
use crate::rolling_resistance::RollingInput;
use crate::tire::{LongitudinalTire, TireInput};

/// The contact of one tire in this step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Contact {
    /// Transient slip [-].
    pub slip: f64,
    /// Longitudinal force \[N\].
    pub fx_n: f64,
    /// Rolling-resistance torque on the wheel [N·m] (opposing rotation).
    pub rr_torque_nm: f64,
}

/// The contact of wheel `i` under the normal load `fz_n` on a surface with friction `mu` that
/// moves at `v_surface_mps` under the wheel (the vehicle's speed on the road, the drum's surface
/// speed on a roller); the rolling resistance times `rr_factor` (1 on the road).
#[inline]
pub(crate) fn contact(
    m: &MountedVehicle,
    s: &MountedState,
    i: usize,
    v_surface_mps: f64,
    fz_n: f64,
    mu: f64,
    rr_factor: f64,
) -> Contact {
    let r = m.radius(i);
    let slip_speed = s.omega_wheel_radps[i] * r - v_surface_mps;
    let slip = m.transient.slip(s.deflection_m[i]);
    let tire = m.tires[i].fx_n(&TireInput::new(slip, fz_n).with_mu(mu));
    let fx_n = m
        .transient
        .damped_force_n(tire, slip_speed, v_surface_mps, mu, fz_n);
    let rr_torque_nm = m.rolling[i].as_ref().map_or(0.0, |rr| {
        rr.torque_nm(&RollingInput {
            v_mps: s.omega_wheel_radps[i] * r,
            fz_n,
            fx_n,
            r_m: r,
            pressure_pa: None,
            camber_rad: 0.0,
        }) * rr_factor
    });
    Contact {
        slip,
        fx_n,
        rr_torque_nm,
    }
}

/// Advances wheel `i` by `dt_s` under its hub torque (in `sig`), the contact and a brake of
/// capacity `brake_capacity_nm`; books the brake and rolling losses. Returns the wheel's mean
/// speed over the step [rad/s].
#[inline]
pub(crate) fn advance_wheel(
    m: &MountedVehicle,
    s: &mut MountedState,
    i: usize,
    c: &Contact,
    brake_capacity_nm: f64,
    dt_s: f64,
    sig: &mut StepSignals,
) -> f64 {
    let r = m.radius(i);
    let w0 = s.omega_wheel_radps[i];
    let others = sig.hub_torque_nm[i] - c.fx_n * r + c.rr_torque_nm;
    let (w1, t_b, holding) = braked_body(
        m.vehicle.wheel_inertia_kgm2[i],
        w0,
        others,
        brake_capacity_nm,
        dt_s,
    );
    s.omega_wheel_radps[i] = w1;
    s.brake_holding[i] = holding;
    sig.brake_torque_nm[i] = t_b;
    let w_avg = 0.5 * (w0 + w1);
    s.energy.brake_loss_j += t_b * w_avg * dt_s;
    s.energy.rolling_loss_j += -c.rr_torque_nm * w_avg * dt_s;
    w_avg
}

/// The tire deflection of wheel `i` from the new wheel and surface speeds.
#[inline]
pub(crate) fn advance_deflection(
    m: &MountedVehicle,
    s: &mut MountedState,
    i: usize,
    v_surface_mps: f64,
    dt_s: f64,
) {
    let slip_speed = s.omega_wheel_radps[i] * m.radius(i) - v_surface_mps;
    s.deflection_m[i] =
        m.transient
            .advance_deflection(s.deflection_m[i], slip_speed, v_surface_mps, dt_s);
}
