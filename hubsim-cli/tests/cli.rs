//! The `hubsim` command as a user meets it: JSON keys and values, files written, and one-line
//! errors with exit code 2 for bad input (never a panic).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

fn hubsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hubsim"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("runs")
}

fn json_of(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON on stdout")
}

/// Asserts exit code 2 and a single `error:` line on stderr; returns it.
fn bad_input(args: &[&str]) -> String {
    let out = hubsim(args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("internal error"),
        "{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(lines[0].starts_with("error:"), "{stderr}");
    stderr
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hubsim-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir.join(name)
}

#[test]
fn eval_json_matches_d5_by_hand() {
    // Linear example: Cx = 34, μ_peak = 1. At Fz = 4000 N, κ = 0.001: Fx = 34·4000·0.001 = 136 N
    // (the smooth saturation changes it by 3e-7 relative); on dry asphalt μ_n = 0.85 the slope is
    // unchanged.
    let out = hubsim(&[
        "tire",
        "eval",
        "examples/tires/linear-compact-car.toml",
        "--fz",
        "4000",
        "--slip",
        "0.001,-0.001",
        "--surface",
        "dry_asphalt",
        "--json",
    ]);
    let v = json_of(&out);
    let pts = v["points"].as_array().expect("points");
    assert_eq!(pts.len(), 2);
    assert_eq!(pts[0]["slip"], 0.001);
    assert_eq!(pts[0]["fz_n"], 4000.0);
    let fx = pts[0]["fx_n"].as_f64().expect("fx_n");
    assert!((fx - 136.0).abs() < 1e-3, "{fx}");
    assert!((pts[1]["fx_n"].as_f64().expect("fx") + fx).abs() < 1e-12);
    assert_eq!(v["mu"], 0.85);
}

#[test]
fn info_json_has_stiffness_and_peak() {
    // Magic Formula dry set (D8): slip stiffness B·C·D·Fz = 19·3000 = 57 000 N; peak D·Fz.
    let v = json_of(&hubsim(&[
        "tire",
        "info",
        "examples/tires/magic-dry-tarmac.toml",
        "--fz",
        "3000",
        "--json",
    ]));
    assert!((v["slip_stiffness_n"].as_f64().expect("k") - 57_000.0).abs() < 1e-6);
    assert!((v["peak_fx_n"].as_f64().expect("peak") - 3000.0).abs() < 1e-6);
    let ks = v["peak_slip"].as_f64().expect("slip");
    assert!(ks > 0.05 && ks < 0.3, "{ks}");
    // MF file: version and defaulted keys are reported.
    let v = json_of(&hubsim(&[
        "tire",
        "info",
        "data/tir/sedan_pac2002.tir",
        "--fz",
        "4850",
        "--json",
    ]));
    assert_eq!(v["mf"]["version"], "5.2");
    assert_eq!(v["mf"]["combined_slip"], false);
    assert!(v["slip_stiffness_n"].as_f64().expect("k") > 50_000.0);
}

#[test]
fn curve_writes_a_readable_svg_and_csv() {
    let svg = tmp("fx.svg");
    let out = hubsim(&[
        "tire",
        "curve",
        "data/tir/vw_microbus_185_80R14_pac2002.tir",
        "--fz",
        "2000,4000",
        "--out",
        svg.to_str().expect("utf8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).expect("svg written");
    assert!(text.starts_with("<svg"));
    assert!(
        text.contains("Fz = 2000 N") && text.contains("Fz = 4000 N"),
        "legend"
    );
    assert!(
        text.contains("longitudinal force Fx [N]") && text.contains("longitudinal slip"),
        "axis labels"
    );

    let csv = tmp("fx.csv");
    let out = hubsim(&[
        "tire",
        "curve",
        "examples/tires/burckhardt-dry-asphalt.toml",
        "--fz",
        "1000",
        "--points",
        "11",
        "--slip-min",
        "0",
        "--slip-max",
        "1",
        "--out",
        csv.to_str().expect("utf8"),
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("fz_n,slip,fx_n"));
    // κ = 0.1: 1000·(1.2801·(1 − e^(−2.399)) − 0.052) = 1111.86 N (D10, hand calculation).
    let row: Vec<f64> = lines
        .nth(1)
        .expect("row")
        .split(',')
        .map(|c| c.parse().expect("num"))
        .collect();
    assert!(
        (row[1] - 0.1).abs() < 1e-12 && (row[2] - 1111.86).abs() < 0.01,
        "{row:?}"
    );
}

#[test]
fn surface_list_json() {
    let v = json_of(&hubsim(&["surface", "list", "--json"]));
    let list = v["surfaces"].as_array().expect("surfaces");
    let ice = list.iter().find(|s| s["name"] == "ice").expect("ice");
    assert_eq!(ice["mu_n"], 0.1);
    assert!(list.len() >= 10);
}

#[test]
fn user_surfaces_file() {
    let f = tmp("surfaces.toml");
    std::fs::write(
        &f,
        "[[surface]]\nname = \"wet_basalt\"\nmu_n = 0.35\nspeed_fall = { high_speed_ratio = 0.7, decay_speed_kmh = 60 }\n",
    )
    .expect("write");
    let path = f.to_str().expect("utf8");
    let v = json_of(&hubsim(&["surface", "list", "--surfaces", path, "--json"]));
    assert!(v["surfaces"]
        .as_array()
        .expect("list")
        .iter()
        .any(|s| s["name"] == "wet_basalt"));
    let v = json_of(&hubsim(&[
        "tire",
        "eval",
        "examples/tires/linear-compact-car.toml",
        "--fz",
        "4000",
        "--slip",
        "1",
        "--surfaces",
        path,
        "--surface",
        "wet_basalt",
        "--json",
    ]));
    let fx = v["points"][0]["fx_n"].as_f64().expect("fx");
    assert!(fx < 0.35 * 4000.0 && fx > 0.34 * 4000.0, "{fx}");
}

#[test]
fn help_on_everything() {
    for args in [
        vec!["--help"],
        vec!["tire", "--help"],
        vec!["tire", "eval", "--help"],
        vec!["tire", "info", "--help"],
        vec!["tire", "curve", "--help"],
        vec!["surface", "list", "--help"],
        vec!["run", "--help"],
        vec!["compare", "--help"],
        vec!["analyze", "slip-loss", "--help"],
        vec!["coastdown", "fit", "--help"],
    ] {
        let out = hubsim(&args);
        assert!(out.status.success(), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("Usage"),
            "{args:?}"
        );
    }
}

#[test]
fn bad_input_gives_one_line_and_exit_2() {
    let linear = "examples/tires/linear-compact-car.toml";
    let e = bad_input(&["tire", "eval", linear, "--fz", "4000", "--slip", "nan"]);
    assert!(e.contains("not a finite number"), "{e}");
    let e = bad_input(&["tire", "eval", linear, "--fz", "-5", "--slip", "0.1"]);
    assert!(e.contains("negative"), "{e}");
    let e = bad_input(&[
        "tire",
        "eval",
        "no/such/tire.toml",
        "--fz",
        "4000",
        "--slip",
        "0.1",
    ]);
    assert!(e.contains("no/such/tire.toml"), "{e}");
    let e = bad_input(&[
        "tire", "eval", linear, "--fz", "4000", "--slip", "0.1", "--alpha", "0.1",
    ]);
    assert!(e.contains("slip-angle"), "{e}");
    let e = bad_input(&[
        "tire",
        "eval",
        "data/tir/sedan_pac2002.tir",
        "--fz",
        "4000",
        "--slip",
        "0.1",
        "--alpha",
        "0.1",
    ]);
    assert!(e.contains("combined-slip"), "{e}");
    let e = bad_input(&[
        "tire",
        "eval",
        linear,
        "--fz",
        "4000",
        "--slip",
        "0.1",
        "--surface",
        "lava",
    ]);
    assert!(e.contains("unknown surface `lava`"), "{e}");
    let e = bad_input(&["tire", "curve", linear, "--fz", "4000", "--out", "x.png"]);
    assert!(e.contains(".svg"), "{e}");

    // A TOML tire with a typo in a key: the file, the line and the key.
    let f = tmp("typo.toml");
    std::fs::write(&f, "model = \"linear\"\n\ncxx = 30\n").expect("write");
    let e = bad_input(&["tire", "info", f.to_str().expect("utf8"), "--fz", "1000"]);
    assert!(e.contains("typo.toml:3") && e.contains("cxx"), "{e}");
    // An out-of-range value names the key and its line.
    std::fs::write(&f, "model = \"linear\"\ncx = -30\n").expect("write");
    let e = bad_input(&["tire", "info", f.to_str().expect("utf8"), "--fz", "1000"]);
    assert!(e.contains("typo.toml:2") && e.contains("`cx`"), "{e}");
    // Broken TOML syntax.
    std::fs::write(&f, "model = \"linear\"\ncx = = 3\n").expect("write");
    let e = bad_input(&["tire", "info", f.to_str().expect("utf8"), "--fz", "1000"]);
    assert!(e.contains("typo.toml:2"), "{e}");
    // A damaged .tir file.
    let t = tmp("broken.tir");
    let text = std::fs::read_to_string(root().join("data/tir/sedan_pac2002.tir")).expect("tir");
    std::fs::write(
        &t,
        text.replace("PDX1                     = 1.1739", "PDX1 = 1.17x39"),
    )
    .expect("write");
    let e = bad_input(&["tire", "info", t.to_str().expect("utf8"), "--fz", "1000"]);
    assert!(
        e.contains("[LONGITUDINAL_COEFFICIENTS] PDX1") && e.contains("not a number"),
        "{e}"
    );
    // Binary junk as a .tir file.
    std::fs::write(&t, [0u8, 159, 146, 150, 1, 2, 3, 255, 10, 91, 65]).expect("write");
    bad_input(&["tire", "info", t.to_str().expect("utf8"), "--fz", "1000"]);
}

#[test]
fn clamped_inputs_are_reported() {
    let out = hubsim(&[
        "tire",
        "eval",
        "data/tir/truck_335_65R22_5_60psi.tir",
        "--fz",
        "20000",
        "--slip",
        "0.1",
        "--json",
    ]);
    let v = json_of(&out);
    assert_eq!(v["points"][0]["clamped"][0], "slip");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning: slip 0.1 is outside the tire's valid range [-0.8, 0]"),
        "{stderr}"
    );
}

#[test]
fn cycle_info_json() {
    // WLTC class 3b: 1800 s, 23 266.3 m (the data file's stated trapezoidal distance), 131.3 km/h.
    let v = json_of(&hubsim(&["cycle", "info", "wltc_class3b", "--json"]));
    assert_eq!(v["duration_s"], 1800.0);
    assert!((v["distance_m"].as_f64().expect("d") - 23_266.3).abs() < 0.05);
    assert!((v["max_speed_kmh"].as_f64().expect("v") - 131.3).abs() < 1e-9);
    let phases = v["phases"].as_array().expect("phases");
    assert_eq!(phases.len(), 4);
    assert_eq!(phases[3]["name"], "Extra High");
    let total: f64 = phases
        .iter()
        .map(|p| p["distance_m"].as_f64().expect("d"))
        .sum();
    assert!((total - v["distance_m"].as_f64().expect("d")).abs() < 1e-6);
    let list = json_of(&hubsim(&["cycle", "list", "--json"]));
    assert_eq!(list["cycles"].as_array().expect("cycles").len(), 9);
    // A user trace from a file.
    let f = tmp("trace.csv");
    std::fs::write(&f, "time_s,speed_kmh\n0,0\n10,36\n20,0\n").expect("write");
    let v = json_of(&hubsim(&[
        "cycle",
        "info",
        f.to_str().expect("utf8"),
        "--json",
    ]));
    assert!((v["distance_m"].as_f64().expect("d") - 100.0).abs() < 1e-9);
    std::fs::write(&f, "time_s,speed_kmh\n0,0\n10,abc\n").expect("write");
    let e = bad_input(&["cycle", "info", f.to_str().expect("utf8")]);
    assert!(e.contains("trace.csv:3") && e.contains("speed_kmh"), "{e}");
    let e = bad_input(&["cycle", "info", "wltc_class7"]);
    assert!(e.contains("unknown cycle"), "{e}");
}

#[test]
fn coastdown_simulate_json() {
    let v = json_of(&hubsim(&[
        "coastdown",
        "simulate",
        "--from-kmh",
        "130",
        "--json",
    ]));
    assert_eq!(v["test_mass_kg"], 1450.0);
    assert!((v["rotational_mass_kg"].as_f64().expect("mr") - 35.147).abs() < 1e-3);
    assert_eq!(v["f0_n"], 120.0);
    assert!((v["f1_n_per_kmh"].as_f64().expect("f1") - 0.30).abs() < 1e-12);
    assert!((v["f2_n_per_kmh2"].as_f64().expect("f2") - 0.035).abs() < 1e-12);
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 12);
    for r in rows {
        let (dt, exact) = (
            r["dt_s"].as_f64().expect("dt"),
            r["dt_analytic_s"].as_f64().expect("exact"),
        );
        assert!((dt - exact).abs() / exact < 0.005, "{r}");
        assert!(r["force_n"].as_f64().expect("f") > 100.0);
    }
    // --set changes the scenario; a mistyped key is named.
    let v = json_of(&hubsim(&[
        "coastdown",
        "simulate",
        "--set",
        "vehicle.test_mass_kg=1600",
        "--json",
    ]));
    assert_eq!(v["test_mass_kg"], 1600.0);
    let e = bad_input(&["coastdown", "simulate", "--set", "vehicle.test_mas_kg=1600"]);
    assert!(e.contains("test_mas_kg"), "{e}");
    let e = bad_input(&["coastdown", "simulate", "--set", "vehicle.test_mass_kg=-3"]);
    assert!(e.contains("test_mass_kg"), "{e}");
}

#[test]
fn run_default_scenario_writes_series_summary_and_plots() {
    let dir = tmp("run");
    let out = hubsim(&["run", "--out", dir.to_str().expect("utf8"), "--json"]);
    let v = json_of(&out);
    for key in [
        "distance_m",
        "duration_s",
        "steps",
        "speed_error_rms_kmh",
        "trace_violations",
        "wheel_work_positive_j",
        "slip_loss_j",
        "max_abs_slip",
        "energy_balance_residual_j",
    ] {
        assert!(!v[key].is_null(), "summary key {key}");
    }
    assert_eq!(v["steps"], 1_800_000);
    assert!((v["distance_m"].as_f64().expect("d") - 23_266.3).abs() / 23_266.3 < 2e-3);
    let header = std::fs::read_to_string(dir.join("timeseries.csv")).expect("series");
    let first = header.lines().next().expect("header");
    assert!(
        first.starts_with("t_s,v_target_kmh,v_kmh,a_mps2,distance_m,gear"),
        "{first}"
    );
    assert_eq!(
        header.lines().count(),
        18_001,
        "10 Hz over 1800 s plus the header"
    );
    for plot in [
        "speed.svg",
        "engine_speed.svg",
        "engine_torque.svg",
        "slip.svg",
    ] {
        assert!(
            std::fs::read_to_string(dir.join(plot))
                .expect("plot")
                .starts_with("<svg"),
            "{plot}"
        );
    }
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["steps"], v["steps"]);
    // A shorter cycle through --set, and a scenario error named.
    let v = json_of(&hubsim(&[
        "run",
        "--set",
        "cycle=us06",
        "--out",
        dir.to_str().expect("utf8"),
        "--json",
    ]));
    assert_eq!(v["cycle"], "us06");
    let e = bad_input(&[
        "run",
        "--set",
        "stand=moon",
        "--out",
        dir.to_str().expect("utf8"),
    ]);
    assert!(e.contains("moon") && e.contains("roller"), "{e}");
    let e = bad_input(&[
        "run",
        "--set",
        "surface=lava",
        "--out",
        dir.to_str().expect("utf8"),
    ]);
    assert!(e.contains("unknown surface"), "{e}");
}

#[test]
fn run_on_the_hub_stand_writes_dyno_signals_and_limits() {
    let dir = tmp("run-hub");
    let v = json_of(&hubsim(&[
        "run",
        "--set",
        "stand=hub",
        "--set",
        "cycle=us06",
        "--out",
        dir.to_str().expect("utf8"),
        "--json",
    ]));
    assert_eq!(v["stand"], "hub");
    let track = v["dyno_tracking_error_max_rpm"].as_f64().expect("tracking");
    assert!(track > 0.0 && track < 100.0, "{track}");
    assert!(v["dyno_limit_events"].is_array());
    assert_eq!(v["controller_ramped_down"], false);
    let series = std::fs::read_to_string(dir.join("timeseries.csv")).expect("series");
    let header: Vec<&str> = series.lines().next().expect("header").split(',').collect();
    assert_eq!(header.len(), 48);
    for col in [
        "dyno_setpoint_fl_rpm",
        "dyno_fl_rpm",
        "dyno_tracking_error_fl_rpm",
        "dyno_torque_fl_nm",
    ] {
        assert!(header.contains(&col), "{col}");
    }
    for plot in ["dyno_speed.svg", "dyno_tracking_error.svg"] {
        assert!(std::fs::read_to_string(dir.join(plot))
            .expect("plot")
            .starts_with("<svg"));
    }
    // The road writes the 32 columns without dynos.
    let road = tmp("run-road-cols");
    json_of(&hubsim(&[
        "run",
        "--set",
        "cycle=us06",
        "--out",
        road.to_str().expect("utf8"),
        "--json",
    ]));
    let series = std::fs::read_to_string(road.join("timeseries.csv")).expect("series");
    assert_eq!(
        series.lines().next().expect("header").split(',').count(),
        32
    );
    // Bad stand parameters are named.
    let e = bad_input(&["run", "--set", "stand=hub", "--set", "hub.dyno=medium"]);
    assert!(e.contains("hub.dyno") && e.contains("light_330kw"), "{e}");
    let e = bad_input(&[
        "run",
        "--set",
        "stand=hub",
        "--set",
        "hub.hub_inertia_kgm2=0.9",
    ]);
    assert!(e.contains("simulated_inertia"), "{e}");
    let e = bad_input(&[
        "run",
        "--set",
        "stand=roller",
        "--set",
        "roller.set_f0_n=50",
    ]);
    assert!(e.contains("set coefficients"), "{e}");
}

#[test]
fn an_aggressive_launch_on_the_heavy_dyno_reports_its_limits() {
    let dir = tmp("launch-heavy");
    let out = hubsim(&[
        "run",
        "examples/scenarios/aggressive-launch-hub-heavy.toml",
        "--out",
        dir.to_str().expect("utf8"),
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let v = json_of(&out);
    let events = v["dyno_limit_events"].as_array().expect("events");
    assert!(!events.is_empty(), "the heavy dyno is limited");
    for e in events {
        for key in ["corner", "limit", "start_s", "end_s", "max_excess", "unit"] {
            assert!(!e[key].is_null(), "{key} in {e}");
        }
    }
    assert!(
        stderr.contains("warning:") && stderr.contains("limit"),
        "said on stderr too: {stderr}"
    );
    // The light dyno does the same launch without a limit.
    let v = json_of(&hubsim(&[
        "run",
        "examples/scenarios/aggressive-launch-hub-heavy.toml",
        "--set",
        "hub.dyno=light_330kw",
        "--out",
        dir.to_str().expect("utf8"),
        "--json",
    ]));
    assert_eq!(v["dyno_limit_events"].as_array().expect("events").len(), 0);
}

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
fn analyze_slip_loss_rows() {
    let v = json_of(&hubsim(&[
        "analyze",
        "slip-loss",
        "--set",
        "cycle=wltc_class1",
        "--slip-slope",
        "34,17",
        "--json",
    ]));
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 2);
    let lost: Vec<f64> = rows
        .iter()
        .map(|r| r["lost_energy_pct"].as_f64().expect("pct"))
        .collect();
    assert_eq!(rows[0]["slip_slope"], 34.0);
    // D18: the share is about the mean slip under traction, and D5: slip = F/(Cx·Fz), so halving
    // the slip slope about doubles it (measured over the whole cycle, not exactly: ±20 %).
    let ratio = lost[1] / lost[0];
    assert!(lost[0] > 0.0 && lost[0] < 2.0, "{lost:?}");
    assert!((1.6..=2.4).contains(&ratio), "{ratio}");
    let e = bad_input(&["analyze", "slip-loss", "--slip-slope", "0"]);
    assert!(e.contains("cx"), "{e}");
}

#[test]
fn every_example_scenario_runs() {
    let dir = root().join("examples/scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("examples") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let out = tmp(&format!("ex-{n}"));
        let v = json_of(&hubsim(&[
            "run",
            path.to_str().expect("utf8"),
            "--out",
            out.to_str().expect("utf8"),
            "--json",
        ]));
        assert_eq!(v["fault"], false, "{}", path.display());
        assert!(
            v["energy_balance_residual_share"]
                .as_f64()
                .expect("share")
                .abs()
                < 1e-3,
            "{}",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 15, "{n} example scenarios");
    // The tip-in reports the driveline mode in the 5–10 Hz of DOMAIN.md §1.
    let out = tmp("tip");
    let v = json_of(&hubsim(&[
        "run",
        "examples/scenarios/tip-in-road.toml",
        "--out",
        out.to_str().expect("utf8"),
        "--json",
    ]));
    let f = v["natural_frequency_hz"].as_f64().expect("frequency");
    assert!((5.0..=10.0).contains(&f), "{f}");
}

#[test]
fn coastdown_fit_of_an_interval_table() {
    // examples/coastdown-intervals.csv: 3 pairs per reference speed synthesised from the
    // reference car's simulated coast-down (f0 = 120 N, f1 = 0.30, f2 = 0.035) with 0.3 % scatter
    // and a ±1.5 % wind effect per direction.
    let v = json_of(&hubsim(&[
        "coastdown",
        "fit",
        "examples/coastdown-intervals.csv",
        "--test-mass-kg",
        "1450",
        "--rotational-mass-kg",
        "35.1",
        "--json",
    ]));
    let (f0, f1, f2) = (
        v["f0_n"].as_f64().expect("f0"),
        v["f1_n_per_kmh"].as_f64().expect("f1"),
        v["f2_n_per_kmh2"].as_f64().expect("f2"),
    );
    for speed in [20.0, 60.0, 100.0, 130.0] {
        let truth = 120.0 + 0.30 * speed + 0.035 * speed * speed;
        let fit = f0 + f1 * speed + f2 * speed * speed;
        assert!(
            (fit - truth).abs() / truth < 0.01,
            "{speed} km/h: {fit} vs {truth}"
        );
    }
    assert_eq!(v["rows"].as_array().expect("rows").len(), 12);
    assert_eq!(v["precision_pass"], true);
    let f = tmp("bad-intervals.csv");
    std::fs::write(&f, "reference_speed_kmh,direction,dt_s\n50,a,10\n50,c,10\n").expect("write");
    let e = bad_input(&[
        "coastdown",
        "fit",
        f.to_str().expect("utf8"),
        "--test-mass-kg",
        "1450",
    ]);
    assert!(
        e.contains("bad-intervals.csv:3") && e.contains("direction"),
        "{e}"
    );
    let e = bad_input(&[
        "coastdown",
        "fit",
        "examples/coastdown-intervals.csv",
        "--test-mass-kg",
        "-1",
    ]);
    assert!(e.contains("test-mass-kg"), "{e}");
}

/// A `hubsim run` time series at 10 ms of the WLTC class 1 (short), written once per test.
fn wltc1_log(name: &str) -> PathBuf {
    let dir = tmp(name);
    json_of(&hubsim(&[
        "run",
        "--set",
        "cycle=wltc_class1",
        "--set",
        "run.output_interval_ms=10",
        "--out",
        dir.to_str().expect("utf8"),
        "--json",
    ]));
    dir.join("timeseries.csv")
}

#[test]
fn identify_radius_and_gps_from_a_run_log() {
    let log = wltc1_log("id-run");
    let f = log.to_str().expect("utf8");
    let plots = tmp("id-plots");
    let v = json_of(&hubsim(&[
        "identify",
        "radius",
        f,
        "--time",
        "t_s",
        "--speed",
        "v_kmh:km/h",
        "--wheel-speed",
        "wheel_fl_rpm:rpm",
        "--wheel-speed",
        "wheel_rr_rpm:rpm",
        "--torque",
        "hub_torque_fl_nm",
        "--torque",
        "hub_torque_fr_nm",
        "--plots",
        plots.to_str().expect("utf8"),
        "--json",
    ]));
    let wheels = v["wheels"].as_array().expect("wheels");
    assert_eq!(wheels.len(), 2);
    assert_eq!(wheels[0]["wheel"], "wheel_fl_rpm");
    for (w, truth) in wheels.iter().zip([0.3062, 0.3085]) {
        let r = w["radius_m"].as_f64().expect("radius");
        assert!((r - truth).abs() / truth < 1e-3, "{r} vs {truth}");
        assert!(w["std_error"].as_f64().expect("se") > 0.0);
    }
    for p in ["radius_fit.svg", "radius_residuals.svg"] {
        assert!(std::fs::read_to_string(plots.join(p))
            .expect("plot")
            .starts_with("<svg"));
    }
    // The GPS regression on the same log: front axle, m = TM + rear wheels' Σ I/r², road load
    // less the front tires' rolling resistance (0.008·8677 N = 69.4 N), weight transfer
    // m·h/L = 306.7 N per m/s² off the 8677 N static front load.
    let v = json_of(&hubsim(&[
        "identify",
        "gps",
        f,
        "--time",
        "t_s",
        "--speed",
        "v_kmh:km/h",
        "--wheel-speed",
        "wheel_fl_rpm:rpm",
        "--wheel-speed",
        "wheel_fr_rpm:rpm",
        "--mass-kg",
        "1467.4",
        "--road-load",
        "50.6,0.3,0.035",
        "--driven-load-n",
        "8677",
        "--load-transfer-n-per-mps2",
        "306.7",
        "--plots",
        plots.to_str().expect("utf8"),
        "--json",
    ]));
    let slope = v["slip_slope"]["slip_slope"].as_f64().expect("slope");
    let r = v["radius_m"].as_f64().expect("r");
    assert!((slope - 34.0).abs() / 34.0 < 0.05, "{slope}");
    assert!((r - 0.3062).abs() / 0.3062 < 2e-3, "{r}");
    // The front wheel speeds 0.2 s late (as from a CAN bus): the regression finds no traction
    // signal; with `--delay` moving them back it gives the same as the aligned log.
    let text = std::fs::read_to_string(&log).expect("log");
    let rows: Vec<Vec<String>> = text
        .lines()
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let header = &rows[0];
    let cols: Vec<usize> = ["wheel_fl_rpm", "wheel_fr_rpm"]
        .iter()
        .map(|c| header.iter().position(|h| h == c).expect("column"))
        .collect();
    let mut late = vec![header.join(",")];
    for k in 1..rows.len() {
        let mut r = rows[k].clone();
        for &c in &cols {
            r[c] = rows[k.saturating_sub(20).max(1)][c].clone();
        }
        late.push(r.join(","));
    }
    let late_file = tmp("id-late.csv");
    std::fs::write(&late_file, late.join("\n")).expect("write");
    let gps_args = |file: &str, extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = [
            "identify",
            "gps",
            file,
            "--time",
            "t_s",
            "--speed",
            "v_kmh:km/h",
            "--wheel-speed",
            "wheel_fl_rpm:rpm",
            "--wheel-speed",
            "wheel_fr_rpm:rpm",
            "--mass-kg",
            "1467.4",
            "--road-load",
            "50.6,0.3,0.035",
            "--driven-load-n",
            "8677",
            "--load-transfer-n-per-mps2",
            "306.7",
            "--json",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let late_path = late_file.to_str().expect("utf8");
    let with: Vec<String> = gps_args(
        late_path,
        &["--delay", "wheel_fl_rpm=0.2", "--delay", "wheel_fr_rpm=0.2"],
    );
    let refs: Vec<&str> = with.iter().map(String::as_str).collect();
    let v2 = json_of(&hubsim(&refs));
    let slope2 = v2["slip_slope"]["slip_slope"].as_f64().expect("slope");
    assert!((slope2 - slope).abs() / slope < 0.01, "{slope2} vs {slope}");
    let without: Vec<String> = gps_args(late_path, &[]);
    let refs: Vec<&str> = without.iter().map(String::as_str).collect();
    let out = hubsim(&refs);
    let worse = !out.status.success()
        || (json_of(&out)["slip_slope"]["slip_slope"]
            .as_f64()
            .unwrap_or(0.0)
            - 34.0)
            .abs()
            > 3.4;
    assert!(worse, "a 0.2 s delay must spoil the regression");
    // A missing column is named with the columns the file has.
    let e = bad_input(&[
        "identify",
        "radius",
        f,
        "--time",
        "t_s",
        "--speed",
        "speed",
        "--wheel-speed",
        "wheel_fl_rpm:rpm",
    ]);
    assert!(
        e.contains("missing column `speed`") && e.contains("v_kmh"),
        "{e}"
    );
    let e = bad_input(&[
        "identify",
        "radius",
        f,
        "--time",
        "t_s",
        "--speed",
        "v_kmh:furlongs",
    ]);
    assert!(e.contains("unknown unit"), "{e}");
}

#[test]
fn coastdown_fit_from_a_raw_log_and_loadset() {
    let log = tmp("cd-raw.csv");
    let out = hubsim(&[
        "coastdown",
        "simulate",
        "--log",
        log.to_str().expect("utf8"),
        "--pairs",
        "3",
        "--wind-mps",
        "1.5",
        "--noise-kmh",
        "0.1",
        "--json",
    ]);
    assert!(out.status.success());
    let v = json_of(&hubsim(&[
        "coastdown",
        "fit",
        log.to_str().expect("utf8"),
        "--time",
        "time_s",
        "--speed",
        "speed_kmh:km/h",
        "--run",
        "run",
        "--direction",
        "direction",
        "--test-mass-kg",
        "1450",
        "--rotational-mass-kg",
        "35.7",
        "--temperature-c",
        "20",
        "--wind-mps",
        "1.5",
        "--json",
    ]));
    assert_eq!(v["input"], "speed_log");
    assert_eq!(v["runs"], 6);
    let c = &v["corrected"];
    for speed in [20.0, 60.0, 100.0, 130.0] {
        let truth = 120.0 + 0.30 * speed + 0.035 * speed * speed;
        let fit = c["f0_n"].as_f64().expect("f0")
            + c["f1_n_per_kmh"].as_f64().expect("f1") * speed
            + c["f2_n_per_kmh2"].as_f64().expect("f2") * speed * speed;
        assert!(
            (fit - truth).abs() / truth < 0.01,
            "{speed}: {fit} vs {truth}"
        );
    }
    // Load setting: the roller from a naive set (the target, which counts the drum's rolling
    // resistance twice) and the hub stand.
    let v = json_of(&hubsim(&[
        "loadset",
        "--stand",
        "roller",
        "--set",
        "roller.set_f0_n=120",
        "--set",
        "roller.set_f1_n_per_kmh=0.3",
        "--set",
        "roller.set_f2_n_per_kmh2=0.035",
        "--json",
    ]));
    assert_eq!(v["converged"], true);
    let its = v["iterations"].as_array().expect("iterations");
    assert!(its.len() >= 2 && its.len() <= 5, "{its:?}");
    assert!(its[its.len() - 1]["max_abs_error_n"].as_f64().expect("e") <= 10.0);
    let v = json_of(&hubsim(&["loadset", "--stand", "hub", "--json"]));
    assert_eq!(v["converged"], true);
    let e = bad_input(&["loadset", "--stand", "road"]);
    assert!(e.contains("road"), "{e}");
    // A log without the run column named.
    let e = bad_input(&[
        "coastdown",
        "fit",
        log.to_str().expect("utf8"),
        "--time",
        "time_s",
        "--speed",
        "speed_kmh:km/h",
        "--run",
        "lap",
        "--direction",
        "direction",
        "--test-mass-kg",
        "1450",
    ]);
    assert!(e.contains("missing column `lap`"), "{e}");
}

#[test]
fn align_finds_a_known_delay() {
    // dyno speed at 100 Hz, the CAN copy 40 ms late at 50 Hz, junk lines before the header,
    // `;` separators, some empty cells and a repeated time stamp.
    let f = tmp("align.csv");
    let mut text = String::from("logger v2.1\nexported 2026-12-14\n");
    text += "t;dyno;can\n";
    for k in 0..3000 {
        let t = f64::from(k) * 0.01;
        let sig = |t: f64| 300.0 + 40.0 * (0.9 * t).sin() + 15.0 * (3.1 * t).sin();
        let can = if k % 2 == 0 {
            format!("{:.4}", sig(t - 0.04))
        } else {
            String::new()
        };
        text += &format!("{t:.3};{:.4};{can}\n", sig(t));
        if k == 1500 {
            text += &format!("{t:.3};{:.4};\n", sig(t));
        }
    }
    std::fs::write(&f, text).expect("write");
    let out = hubsim(&[
        "align",
        f.to_str().expect("utf8"),
        "--time",
        "t",
        "--reference",
        "dyno",
        "--delayed",
        "can",
        "--max-lag-s",
        "0.3",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let v = json_of(&out);
    let d = v["delay_s"].as_f64().expect("delay");
    assert!((d - 0.04).abs() < 0.002, "{d}");
    assert!(stderr.contains("repeated time stamp"), "{stderr}");
}

#[test]
fn sensitivity_table_json() {
    let v = json_of(&hubsim(&[
        "analyze",
        "sensitivity",
        "--set",
        "cycle=wltc_class1",
        "--json",
    ]));
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0]["parameter"], "radius");
    let rev = rows[0]["axle_revolutions_pct"].as_f64().expect("rev");
    assert!((rev + 0.99).abs() < 0.05, "{rev}");
}

#[test]
fn mutated_logs_give_one_error_line_and_never_panic() {
    // A good log (the coast-down raw log), mutated: truncated, cells garbled, the header
    // removed or renamed, NaN and infinities, binary junk, repeated lines, an empty file.
    let good = tmp("fuzz-good.csv");
    assert!(hubsim(&[
        "coastdown",
        "simulate",
        "--log",
        good.to_str().expect("utf8"),
        "--pairs",
        "1",
        "--from-kmh",
        "60",
    ])
    .status
    .success());
    let text = std::fs::read_to_string(&good).expect("read");
    let lines: Vec<&str> = text.lines().collect();
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move |n: usize| {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 33) as usize % n.max(1)
    };
    let junk = [
        "", "NaN", "inf", "-", "1e999", "x", "\u{0}", "12,5", "\"", "a;b",
    ];
    let mut cases = 0;
    for m in 0..120 {
        let mut ls: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        match m % 8 {
            0 => ls.truncate(next(ls.len())),
            1 => {
                for _ in 0..20 {
                    let i = next(ls.len());
                    let mut cells: Vec<String> = ls[i].split(',').map(String::from).collect();
                    let c = next(cells.len());
                    cells[c] = junk[next(junk.len())].to_string();
                    ls[i] = cells.join(",");
                }
            }
            2 => {
                ls.retain(|l| !l.starts_with("time_s"));
            }
            3 => {
                if let Some(h) = ls.iter_mut().find(|l| l.starts_with("time_s")) {
                    *h = h.replace("speed_kmh", "spd");
                }
            }
            4 => {
                let i = next(ls.len());
                ls.insert(i, "\u{1}\u{2}\u{ff}binary\u{7f}".into());
            }
            5 => {
                let i = next(ls.len());
                let l = ls[i].clone();
                for _ in 0..5 {
                    ls.insert(i, l.clone());
                }
            }
            6 => ls.clear(),
            _ => {
                let n = ls.len();
                ls.swap(next(n), next(n));
            }
        }
        let f = tmp(&format!("fuzz-{m}.csv"));
        std::fs::write(&f, ls.join("\n")).expect("write");
        for args in [
            vec![
                "coastdown",
                "fit",
                f.to_str().expect("utf8"),
                "--time",
                "time_s",
                "--speed",
                "speed_kmh:km/h",
                "--run",
                "run",
                "--direction",
                "direction",
                "--test-mass-kg",
                "1450",
                "--top-kmh",
                "50",
            ],
            vec![
                "identify",
                "radius",
                f.to_str().expect("utf8"),
                "--time",
                "time_s",
                "--speed",
                "speed_kmh:km/h",
                "--wheel-speed",
                "speed_kmh",
            ],
        ] {
            let out = hubsim(&args);
            let stderr = String::from_utf8_lossy(&out.stderr).to_string();
            assert!(
                !stderr.contains("panicked") && !stderr.contains("internal error"),
                "mutation {m}: {stderr}"
            );
            match out.status.code() {
                Some(0) => {}
                Some(2) => {
                    let errors: Vec<&str> =
                        stderr.lines().filter(|l| l.starts_with("error:")).collect();
                    assert_eq!(errors.len(), 1, "mutation {m}: {stderr}");
                }
                other => panic!("mutation {m}: exit {other:?}: {stderr}"),
            }
            cases += 1;
        }
    }
    assert_eq!(cases, 240);
}

#[test]
fn identify_inertia_slip_slope_and_tire_temperature_commands() {
    // Inertia: a free wheel I = 0.83 kg·m² with drag 3 N·m + 0.02·ω under a torque square
    // wave, logged at 200 Hz (speed in rpm).
    let f = tmp("inertia.csv");
    let mut text = String::from("time,n,torque\n");
    let (mut w, dt) = (10.0f64, 1e-4);
    for k in 0..200_000 {
        let t = f64::from(k) * dt;
        let tq = if (t * 0.7).fract() < 0.5 { 60.0 } else { -40.0 };
        w += dt * (tq - 3.0 - 0.02 * w) / 0.83;
        if k % 50 == 0 {
            text += &format!("{t:.4},{:.5},{tq:.3}\n", w * 30.0 / std::f64::consts::PI);
        }
    }
    std::fs::write(&f, text).expect("write");
    let v = json_of(&hubsim(&[
        "identify",
        "inertia",
        f.to_str().expect("utf8"),
        "--time",
        "time",
        "--wheel-speed",
        "n:rpm",
        "--torque",
        "torque",
        "--radius-m",
        "0.3062",
        "--mass-in-running-order-kg",
        "1340",
        "--plots",
        tmp("inertia-plots").to_str().expect("utf8"),
        "--json",
    ]));
    let i = v["wheels"][0]["inertia_kgm2"].as_f64().expect("I");
    assert!((i - 0.83).abs() / 0.83 < 0.03, "{i}");
    let mr = v["wheels"][0]["rotational_mass_kg"].as_f64().expect("m_r");
    assert!((mr - 0.83 / (0.3062 * 0.3062)).abs() < 0.3, "{mr}");
    assert!((v["three_percent_rule_kg"].as_f64().expect("3 %") - 0.03 * 1365.0).abs() < 1e-9);
    // Slip slope: Cx = 30 at 22 m/s, κ = Fx/(30·Fz), a columns file for the mapping.
    let f = tmp("slip.csv");
    let mut text = String::from("t,v,w,fx,fz\n");
    for k in 0..2000 {
        let t = f64::from(k) * 0.01;
        let fx = 1500.0 * (0.5 * t).sin();
        let fz = 4300.0;
        let kappa = fx / (30.0 * fz);
        let w = 22.0 * (1.0 + kappa) / 0.3;
        text += &format!("{t},{},{w},{fx},{fz}\n", 22.0);
    }
    std::fs::write(&f, text).expect("write");
    let cols = tmp("slip-columns.toml");
    std::fs::write(
        &cols,
        "time = \"t\"\nspeed = \"v\"\nwheel_speed = [\"w\"]\nforce = \"fx\"\nnormal_load = \"fz\"\n",
    )
    .expect("write");
    let v = json_of(&hubsim(&[
        "identify",
        "slip-slope",
        f.to_str().expect("utf8"),
        "--columns",
        cols.to_str().expect("utf8"),
        "--radius-m",
        "0.3",
        "--plots",
        tmp("slip-plots").to_str().expect("utf8"),
        "--json",
    ]));
    let cx = v["wheels"][0]["slip_slope"].as_f64().expect("cx");
    assert!((cx - 30.0).abs() < 0.01, "{cx}");
    // Tire temperature: radius 0.3062 m + 2e-5 m/K over a first-order rise (τ 300 s, 0.8 K per
    // m/s), the temperature logged in °C from 15 °C ambient.
    let f = tmp("tire-temp.csv");
    let mut text = String::from("t,v,w,temp\n");
    let mut rise = 0.0;
    for k in 0..3600 {
        let t = f64::from(k);
        let v = if k < 100 {
            0.1
        } else if k < 2000 {
            25.0
        } else {
            10.0
        };
        rise = (rise + 1.0 / 300.0 * 0.8 * v) / (1.0 + 1.0 / 300.0);
        let r = 0.3062 + 2e-5 * rise;
        text += &format!("{t},{v},{},{}\n", v / r, 15.0 + rise);
    }
    std::fs::write(&f, text).expect("write");
    let v = json_of(&hubsim(&[
        "identify",
        "tire-temperature",
        f.to_str().expect("utf8"),
        "--time",
        "t",
        "--speed",
        "v",
        "--wheel-speed",
        "w",
        "--temperature",
        "temp:°C",
        "--ambient-c",
        "15",
        "--plots",
        tmp("tt-plots").to_str().expect("utf8"),
        "--json",
    ]));
    let tau = v["time_constant_s"].as_f64().expect("tau");
    assert!((tau - 300.0).abs() / 300.0 < 0.13, "{tau}");
    let gain = v["radius_gain"].as_f64().expect("gain");
    assert!((gain - 2e-5).abs() < 1e-7, "{gain}");
}
