//! Invariant: the sensitivity table has the signs and sizes the physics gives (D3, D4, D5):
//! a 1 % larger radius turns the axle 1 % less (the wheel speed for a speed is v/r) and
//! shortens the coast-down by its smaller rotating mass; 10 % more slip changes the engine speed by about a tenth of the mean slip;
//! 10 % more rotational mass lengthens the coast-down (lower forces with the procedure's mass).

use hubsim_core::analysis::sensitivity::sensitivity;
use hubsim_core::cycle::builtin;
use hubsim_core::driver::DriverParams;
use hubsim_core::mounting::vehicle::MountedVehicle;
use hubsim_core::run::RunSettings;
use hubsim_core::surface::{CornerSurfaces, Surface};

#[test]
fn sensitivity_signs_and_sizes() {
    let v = MountedVehicle::reference().expect("valid");
    let cycle = builtin("wltc_class3b").expect("cycle");
    let rows = sensitivity(
        &v,
        DriverParams::reference(),
        &cycle,
        &CornerSurfaces::uniform(Surface::constant(0.85)),
        &RunSettings::default(),
    )
    .expect("table");
    for r in &rows {
        eprintln!("{r:?}");
    }
    let radius = &rows[0];
    // v = ω·r: 1/1.01 − 1 = −0.990 % of the revolutions for the same distance.
    assert!(
        (radius.axle_revolutions_pct + 0.990).abs() < 0.05,
        "{radius:?}"
    );
    // The rotating mass Σ J/r² falls by 1 − 1/1.01² = 1.97 %: 35.7 kg of 1485.7 kg, so the
    // coast-down is shorter and F_j at the procedure's mass higher by 0.047 %.
    let m_rot = v.rotating_mass_in_neutral_kg();
    let expect = 100.0 * (1.0 - 1.0 / 1.0201) * m_rot / (1450.0 + m_rot / 1.0201);
    for &(s, f) in &radius.coastdown_force_pct {
        assert!((f - expect).abs() < 0.01, "{s} km/h: {f} vs {expect}");
    }
    // The robot shifts by engine speed, so the gears change at other vehicle speeds and the
    // mean engine speed moves much less than the 1 % a fixed gear would give.
    assert!(radius.mean_engine_speed_pct.abs() < 1.2, "{radius:?}");
    let slip = &rows[1];
    // Mean slip ≈ 0.4 % (D18 share over the WLTC): +10 % of it is ~ +0.04 % of wheel speed.
    assert!(slip.axle_revolutions_pct.abs() < 0.1, "{slip:?}");
    let mass = &rows[2];
    // Rotating mass 35 kg of 1485 kg: +10 % of it is +0.24 % of the effective mass, the
    // coast-down times grow by that and the forces at the procedure's mass fall by it.
    for &(v, f) in &mass.coastdown_force_pct {
        assert!(f < 0.0 && f > -0.5, "{v} km/h: {f}");
    }
}
