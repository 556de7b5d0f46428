//! Invariant: the coast-down procedure on raw speed logs recovers the road load it was simulated
//! with — three pairs of runs of the road mounting with a ±1.5 m/s wind, logged at 10 Hz with
//! 0.1 km/h noise and spikes — to 1 % between 20 and 130 km/h (issue 5), and the correction to
//! reference conditions undoes the conditions it was simulated under.

use hubsim_core::mounting::vehicle::MountedVehicle;
use hubsim_core::procedures::coastdown::{coastdown_trace, reference_speeds_kmh, DELTA_V_KMH};
use hubsim_core::procedures::coastdown_fit::fit_interval_times;
use hubsim_core::procedures::coastdown_log::{
    correct_to_reference, interval_times, CoastdownRun, TestConditions, K0_DEFAULT_PER_K,
};
use hubsim_core::surface::{CornerSurfaces, Surface};
use hubsim_core::vehicle::RoadLoad;

mod common;
use common::Noise;

/// Six logged runs (three pairs) of `vehicle`, with wind ±1.5 m/s by direction.
fn logged_runs(vehicle: &MountedVehicle, noise: &mut Noise) -> Vec<CoastdownRun> {
    let surfaces = CornerSurfaces::uniform(Surface::constant(0.85));
    let mut runs = Vec::new();
    for pair in 0..3 {
        for b in [false, true] {
            let wind = if b { -1.5 } else { 1.5 };
            let trace = coastdown_trace(vehicle, &surfaces, 130.0, wind, 1e-3);
            let (mut t, mut v) = (Vec::new(), Vec::new());
            for (k, &(ts, vs)) in trace.iter().enumerate().step_by(100) {
                // σ ≈ 0.1 km/h (uniform ±0.17 km/h), and a spike of +3 km/h every 400 samples.
                let spike = if k % 40_000 == 20_000 { 3.0 / 3.6 } else { 0.0 };
                t.push(ts);
                v.push(vs + 0.17 / 3.6 * noise.symmetric() + spike);
            }
            runs.push(CoastdownRun {
                label: format!("{}{}", pair + 1, if b { 'b' } else { 'a' }),
                direction_b: b,
                time_s: t,
                speed_mps: v,
            });
        }
    }
    runs
}

fn max_relative_error(f: (f64, f64, f64), truth: &RoadLoad) -> f64 {
    let (f0, f1, f2) = truth.wltp();
    (20..=130)
        .step_by(5)
        .map(|v| {
            let v = f64::from(v);
            let want = f0 + f1 * v + f2 * v * v;
            let got = f.0 + f.1 * v + f.2 * v * v;
            (got - want).abs() / want
        })
        .fold(0.0, f64::max)
}

#[test]
fn raw_logs_give_the_road_load_back() {
    let vehicle = MountedVehicle::reference().expect("valid");
    let m_eff = vehicle.chassis().vehicle.test_mass_kg + vehicle.rotating_mass_in_neutral_kg();
    let runs = logged_runs(&vehicle, &mut Noise(0x1234_5678_9ABC_DEF1));
    let times = interval_times(&runs, &reference_speeds_kmh(130.0), DELTA_V_KMH).expect("times");
    assert_eq!(times.len(), 12 * 6);
    let fit = fit_interval_times(&times, m_eff, DELTA_V_KMH).expect("fit");
    let err = max_relative_error(
        (fit.f0_n, fit.f1_n_per_kmh, fit.f2_n_per_kmh2),
        &vehicle.chassis().vehicle.road_load,
    );
    eprintln!(
        "fit f0 {:.2} ± {:.2}, f1 {:.4} ± {:.4}, f2 {:.5} ± {:.5}; worst error 20–130 km/h {:.3} %; precision pass {}",
        fit.f0_n,
        fit.std_error[0],
        fit.f1_n_per_kmh,
        fit.std_error[1],
        fit.f2_n_per_kmh2,
        fit.std_error[2],
        100.0 * err,
        fit.precision_pass
    );
    assert!(err < 0.01, "{err}");
    assert!(fit.precision_pass);
    // The wind adds C·w² to the harmonic-mean force (the directions do not cancel it): the
    // wind correction w1 = 3.6²·f2·v_w² removes it, and then the standard errors cover the
    // truth (2 σ).
    let c = correct_to_reference(
        fit.f0_n,
        fit.f1_n_per_kmh,
        fit.f2_n_per_kmh2,
        &TestConditions {
            temperature_c: 20.0,
            pressure_kpa: 100.0,
            wind_mps: 1.5,
            average_mass_kg: 1450.0,
            test_mass_kg: 1450.0,
            k0_per_k: K0_DEFAULT_PER_K,
        },
    )
    .expect("correct");
    eprintln!("wind-corrected f0 {:.2} (w1 {:.2} N)", c.f0_n, c.w1_n);
    assert!((c.f0_n - 120.0).abs() < 2.0 * fit.std_error[0], "{c:?}");
    assert!(
        (c.f1_n_per_kmh - 0.30).abs() < 2.0 * fit.std_error[1],
        "{c:?}"
    );
    assert!(
        (c.f2_n_per_kmh2 - 0.035).abs() < 2.0 * fit.std_error[2],
        "{c:?}"
    );
}

#[test]
fn correction_to_reference_conditions_undoes_the_test_conditions() {
    // The car tested at 5 °C and 96 kPa with 10 kg of extra mass on average: its rolling
    // resistance is higher by 1/(1 + K0·(5 − 20)) and its drag by the air density; the
    // simulated vehicle has exactly that road load, and the corrected fit must give the
    // reference coefficients back.
    let conditions = TestConditions {
        temperature_c: 5.0,
        pressure_kpa: 96.0,
        wind_mps: 0.0,
        average_mass_kg: 1460.0,
        test_mass_kg: 1450.0,
        k0_per_k: K0_DEFAULT_PER_K,
    };
    let reference = MountedVehicle::reference().expect("valid");
    let truth = reference.chassis().vehicle.road_load;
    let rolling = 1.0 + K0_DEFAULT_PER_K * (5.0 - 20.0);
    let k2 = (5.0 + 273.15) / 293.15 * 100.0 / 96.0;
    // f0 under test: the mass correction K1 = f0·(1 − TM/m_av) adds back.
    let f0_test = truth.a_n / rolling / (1.0 - (1.0 - 1450.0 / 1460.0));
    let tested = reference
        .with_chassis_change(|c| {
            c.vehicle.road_load = RoadLoad {
                a_n: f0_test,
                b_n_per_mps: truth.b_n_per_mps / rolling,
                c_n_per_mps2: truth.c_n_per_mps2 / k2,
            };
            Ok(())
        })
        .expect("valid");
    let m_eff = tested.chassis().vehicle.test_mass_kg + tested.rotating_mass_in_neutral_kg();
    let runs = logged_runs(&tested, &mut Noise(0x0F0F_1234_5555_AAAA));
    let times = interval_times(&runs, &reference_speeds_kmh(130.0), DELTA_V_KMH).expect("times");
    let fit = fit_interval_times(&times, m_eff, DELTA_V_KMH).expect("fit");
    let c = correct_to_reference(fit.f0_n, fit.f1_n_per_kmh, fit.f2_n_per_kmh2, &conditions)
        .expect("correct");
    let err = max_relative_error((c.f0_n, c.f1_n_per_kmh, c.f2_n_per_kmh2), &truth);
    eprintln!("corrected {c:?}: worst error {:.3} %", 100.0 * err);
    assert!(err < 0.01, "{err}");
}

#[test]
fn a_gap_inside_a_run_is_not_bridged() {
    // Six runs decelerating at a constant 0.5 m/s² from 140 km/h, 10 Hz: every interval of
    // 10 km/h (2.778 m/s) takes 5.556 s. In run 2a the clock jumps by 10⁶ s at 100 km/h (in
    // the middle of the 100 km/h interval); a line through samples on both sides of it made
    // that interval 10⁶ s long.
    let decel = 0.5;
    let run = |label: &str, b: bool, gap_at_kmh: Option<f64>| {
        let (mut t, mut v) = (Vec::new(), Vec::new());
        for k in 0..2500 {
            let ts = f64::from(k) * 0.1;
            let vs = 140.0 / 3.6 - decel * ts;
            if vs < 5.0 / 3.6 {
                break;
            }
            let shift = gap_at_kmh.map_or(0.0, |g| if vs * 3.6 < g { 1e6 } else { 0.0 });
            t.push(ts + shift);
            v.push(vs);
        }
        CoastdownRun {
            label: label.into(),
            direction_b: b,
            time_s: t,
            speed_mps: v,
        }
    };
    let mut runs = Vec::new();
    for (label, b) in [
        ("1a", false),
        ("1b", true),
        ("2a", false),
        ("2b", true),
        ("3a", false),
        ("3b", true),
    ] {
        runs.push(run(label, b, (label == "2a").then_some(100.0)));
    }
    assert_eq!(
        hubsim_core::procedures::coastdown_log::run_gaps(&runs[2].time_s).len(),
        1
    );
    let times = interval_times(&runs, &reference_speeds_kmh(130.0), DELTA_V_KMH).expect("times");
    let expected = 10.0 / 3.6 / decel;
    for t in &times {
        // (to 10 µs: the times after the gap carry 10⁶ s, which costs digits in the line fit)
        assert!((t.dt_s - expected).abs() < 1e-5, "{t:?}");
    }
    // 100 km/h is measured by five runs only: left out; the other eleven speeds remain.
    assert!(times.iter().all(|t| t.reference_kmh != 100.0));
    assert_eq!(times.len(), 11 * 6);
}
