//! `hubsim compare`: the same scenario on several mountings, the reference named, overlay plots.

use crate::{bad_input, hubsim, json_of, tmp};

#[test]
fn compare_tip_in_on_road_and_hub() {
    let dir = tmp("compare");
    let v = json_of(&hubsim(&[
        "compare",
        "examples/scenarios/tip-in-road.toml",
        "--stands",
        "road,hub",
        "--out",
        dir.to_str().expect("utf8"),
        "--json",
    ]));
    assert_eq!(v["reference"], "road");
    let rows = v["stands"].as_array().expect("rows");
    assert_eq!(rows.len(), 2);
    let f_road = rows[0]["natural_frequency_hz"].as_f64().expect("road f");
    let f_hub = rows[1]["natural_frequency_hz"].as_f64().expect("hub f");
    assert!(
        (f_hub - f_road).abs() / f_road < 0.03,
        "{f_hub} vs {f_road}"
    );
    let dz = rows[1]["vs_reference"]["damping_ratio_pct"]
        .as_f64()
        .expect("Δζ");
    assert!(dz.abs() < 20.0, "{dz} %");
    for plot in [
        "speed.svg",
        "engine_speed.svg",
        "engine_torque.svg",
        "hub_torque_fl.svg",
    ] {
        assert!(std::fs::read_to_string(dir.join(plot))
            .expect("plot")
            .starts_with("<svg"));
    }
    assert!(dir.join("compare.json").is_file());
    let e = bad_input(&["compare", "--stands", "road,moon"]);
    assert!(e.contains("moon"), "{e}");
    let e = bad_input(&["compare", "--stands", "road"]);
    assert!(e.contains("at least two"), "{e}");
}

#[test]
fn the_scenarios_own_warnings_are_given_once_not_once_per_stand() {
    let cycle = crate::tmp("compare-short.csv");
    std::fs::write(&cycle, "time_s,speed_kmh\n0,0\n3,20\n6,0\n").unwrap();
    let out = crate::hubsim(&[
        "compare",
        "--stands",
        "road,roller,hub",
        "--set",
        &format!("cycle={}", cycle.display()),
        "--set",
        "initial_gear=3",
        "--out",
        crate::tmp("compare-once").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(
        stderr
            .matches("initial_gear set, but the run follows the cycle")
            .count(),
        1,
        "{stderr}"
    );
}
