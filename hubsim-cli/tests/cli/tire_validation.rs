//! Issue 12 as a user meets it: tire files that would give a NaN, reversed or absurd force are
//! refused in one `error:` line naming file, line, section and key, the value and the range;
//! a directory or a device is named as such; negative values after `--slip`, `--alpha`, …;
//! the warning above the largest load says what is done.

use crate::{bad_input, hubsim, json_of, root, tmp};

const MF61: &str = "data/tir/hubsim_example_mf61_205_60R15.tir";

/// `MF61` with `key`'s value replaced, written to a temp file; its path and the key's line.
fn mutated(key: &str, value: &str, file: &str) -> (String, usize) {
    let text = std::fs::read_to_string(root().join(MF61)).expect("bundled");
    let mut line_no = 0;
    let lines: Vec<String> = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| {
            let is_key = l
                .trim_start()
                .strip_prefix(key)
                .is_some_and(|r| r.trim_start().starts_with('='));
            if is_key && line_no == 0 {
                line_no = i + 1;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(line_no > 0, "{key} in {MF61}");
    let path = tmp(file);
    std::fs::write(&path, lines.join("\n")).expect("write");
    (path.display().to_string(), line_no)
}

fn eval_error(path: &str) -> String {
    let stderr = bad_input(&[
        "tire", "eval", path, "--fz", "4000", "--slip", "0.05", "--json",
    ]);
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    stderr
}

#[test]
fn tir_reproducers_are_refused_naming_the_key_the_value_and_the_range() {
    for (i, (location, value, range)) in [
        ("[VERTICAL] FNOMIN", "1e-320", "[100, 1e6] N"),
        ("[LONGITUDINAL_COEFFICIENTS] PDX1", "1e308", "(0, 3]"),
        ("[LONGITUDINAL_COEFFICIENTS] PVX1", "1e308", "[-1, 1]"),
        ("[LONGITUDINAL_COEFFICIENTS] PVX1", "-1e308", "[-1, 1]"),
        ("[SCALING_COEFFICIENTS] LMUX", "1e308", "at most 3"),
        (
            "[SCALING_COEFFICIENTS] LMUX",
            "-1e308",
            "reverses the force",
        ),
        ("[SCALING_COEFFICIENTS] LFZO", "1e-320", "[100, 1e6] N"),
        (
            "[INCLINATION_ANGLE_RANGE] CAMMIN",
            "1e308",
            "[-1.571, 0] rad",
        ),
        (
            "[LONGITUDINAL_COEFFICIENTS] PKX1",
            "-22.303",
            "reverses the force",
        ),
        ("[SCALING_COEFFICIENTS] LKX", "-1", "reverses the force"),
    ]
    .into_iter()
    .enumerate()
    {
        let key = location.rsplit(' ').next().expect("key");
        let (path, line) = mutated(key, value, &format!("repro{i}.tir"));
        let stderr = eval_error(&path);
        assert!(
            stderr.starts_with(&format!("error: {path}:{line}: {location}: {value}")),
            "{stderr}"
        );
        assert!(stderr.contains(range), "{stderr}");
    }
}

#[test]
fn non_si_units_are_refused() {
    for (key, value, accepted) in [
        ("LENGTH", "'mm'", "'meter'"),
        ("FORCE", "'pound-force'", "'newton'"),
        ("FORCE", "'lbf'", "'newton'"),
        ("ANGLE", "'degrees'", "'radians'"),
    ] {
        let (path, line) = mutated(key, value, &format!("units-{key}.tir"));
        let stderr = eval_error(&path);
        let unit = value.trim_matches('\'');
        assert!(
            stderr.starts_with(&format!(
                "error: {path}:{line}: [UNITS] {key}: unit `{unit}` is not supported"
            )),
            "{stderr}"
        );
        assert!(
            stderr.contains(&format!("accepted: {accepted}")),
            "{stderr}"
        );
    }
}

#[test]
fn a_bad_force_somewhere_on_the_grid_is_refused_with_the_point() {
    // PKX2 = −30: Kx/Fz = PKX1 + PKX2·dfz = 22.3 − 30 < 0 at twice the nominal load
    // (dfz = 1, Fz = 8000 N): traction would brake there.
    let (path, _) = mutated("PKX2", "-30", "grid.tir");
    let stderr = eval_error(&path);
    assert!(
        stderr.contains("[LONGITUDINAL_COEFFICIENTS]: the slip stiffness is -")
            && stderr.contains("at κ = 0, Fz = 8000 N"),
        "{stderr}"
    );
}

#[test]
fn toml_reproducers_are_refused_by_name_and_line() {
    let sv = tmp("sv.toml");
    std::fs::write(
        &sv,
        "model = \"magic\"\nB = 10.0\nC = 1.9\nD = 1.0\nE = 0.97\nSv = 1e308\n",
    )
    .expect("write");
    let sv = sv.display().to_string();
    let stderr = eval_error(&sv);
    assert!(
        stderr.starts_with(&format!(
            "error: {sv}:6: parameter `Sv` = 1e308: must lie in [-0.5, 0.5]"
        )),
        "{stderr}"
    );
    let text = std::fs::read_to_string(root().join("examples/tires/pacejka89-mxv8.toml"))
        .expect("example");
    let b2 = tmp("b2.toml");
    std::fs::write(&b2, text.replace("b2 = 1144.0", "b2 = 1e308")).expect("write");
    let b2 = b2.display().to_string();
    let stderr = eval_error(&b2);
    assert!(
        stderr.starts_with(&format!("error: {b2}:8: parameter `b2` = 1e308: ")),
        "{stderr}"
    );
    assert!(stderr.contains("(0, 3000]"), "{stderr}");
    // A friction coefficient of 4 is inside the Magic Formula's D range but no tire: the grid
    // finds Fx ≈ 4·Fz > 3·Fz + 1 N.
    let d4 = tmp("d4.toml");
    std::fs::write(
        &d4,
        "model = \"magic\"\nB = 10.0\nC = 1.9\nD = 4.0\nE = 0.97\n",
    )
    .expect("write");
    let d4 = d4.display().to_string();
    let stderr = eval_error(&d4);
    assert!(
        stderr.starts_with(&format!("error: {d4}: the force is Fx = "))
            && stderr.contains("no tire grips that much"),
        "{stderr}"
    );
}

#[test]
fn a_directory_or_a_device_is_named_as_such() {
    for (path, what) in [
        ("/tmp", "it is a directory, not a file"),
        ("data/tir", "it is a directory, not a file"),
        ("/dev/null", "not a regular file"),
    ] {
        let stderr = eval_error(path);
        assert!(
            stderr.starts_with(&format!("error: cannot read {path}: {what}")),
            "{stderr}"
        );
        assert!(!stderr.contains("no such file"), "{stderr}");
    }
}

#[test]
fn negative_values_are_accepted_after_every_numeric_option() {
    // Linear tire (Cx = 34, μ = 1): odd in slip, so Fx(−0.2) = −Fx(0.2).
    let lin = "examples/tires/linear-compact-car.toml";
    for slip in ["-0.2,0.2", "-0.2,-1e-3"] {
        let v = json_of(&hubsim(&[
            "tire", "eval", lin, "--fz", "4000", "--slip", slip, "--json",
        ]));
        let fx0 = v["points"][0]["fx_n"].as_f64().expect("fx");
        assert!(fx0 < -3000.0, "{slip}: {fx0}");
    }
    let v = json_of(&hubsim(&[
        "tire", "eval", lin, "--fz", "4000", "--slip", "-0.2,0.2", "--json",
    ]));
    let pts = v["points"].as_array().expect("points");
    assert_eq!(
        pts[0]["fx_n"].as_f64().expect("fx"),
        -pts[1]["fx_n"].as_f64().expect("fx")
    );
    // Slip angle and camber negative on an MF tire with combined slip.
    let v = json_of(&hubsim(&[
        "tire", "eval", MF61, "--fz", "4000", "--slip", "-0.1", "--alpha", "-0.05", "--camber",
        "-0.01", "--json",
    ]));
    assert_eq!(v["alpha_rad"], -0.05);
    assert!(v["points"][0]["fx_n"].as_f64().expect("fx") < 0.0);
    // A curve from a negative slip; a negative load is refused by its own rule, not as an
    // unknown argument.
    let out = tmp("neg.csv").display().to_string();
    hubsim(&[
        "tire",
        "curve",
        lin,
        "--fz",
        "4000",
        "--slip-min",
        "-0.3",
        "--out",
        &out,
    ]);
    let csv = std::fs::read_to_string(&out).expect("written");
    assert!(csv.lines().nth(1).expect("row").contains(",-0.3,"), "{csv}");
    let stderr = bad_input(&["tire", "curve", lin, "--fz", "-1,2000", "--out", &out]);
    assert!(stderr.contains("`-1` must not be negative"), "{stderr}");
}

#[test]
fn above_the_largest_load_the_warning_says_the_load_is_capped() {
    let fx_at = |fz: &str| -> (f64, String) {
        let out = hubsim(&[
            "tire",
            "eval",
            "data/tir/sedan_pac2002.tir",
            "--fz",
            fz,
            "--slip",
            "0.1",
            "--json",
        ]);
        let v = json_of(&out);
        (
            v["points"][0]["fx_n"].as_f64().expect("fx"),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    // Above 1e7 N the load is evaluated at 1e7 N: the same force as at 1e7 N.
    let (fx_2e7, warning) = fx_at("2e7");
    let (fx_1e7, _) = fx_at("1e7");
    assert_eq!(fx_2e7, fx_1e7);
    assert!(
        warning.contains("fz 2e7 N is above the largest load evaluated, 1e7 N: evaluated at 1e7 N")
            && !warning.contains("extrapolated in proportion to load"),
        "{warning}"
    );
    // Between FZMAX (10125 N) and 1e7 N the force grows in proportion to load.
    let (fx_9e6, warning) = fx_at("9000000");
    let (fx_45e5, _) = fx_at("4500000");
    assert!((fx_9e6 / fx_45e5 - 2.0).abs() < 1e-12, "{fx_9e6} {fx_45e5}");
    assert!(
        warning.contains("force extrapolated in proportion to load from 10125 N"),
        "{warning}"
    );
}

#[test]
fn tire_curve_says_what_it_clamps_as_tire_eval_does() {
    // A slip angle of 10 rad, a slip range wider than the table's ±0.3: evaluated at the bounds,
    // and said (the curve was written without a word before).
    let out = crate::tmp("clamped-curve.csv");
    let done = crate::hubsim(&[
        "tire",
        "curve",
        "data/tir/hubsim_example_mf61_205_60R15.tir",
        "--fz",
        "4000",
        "--alpha",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(done.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: slip angle 10 rad outside [-1.5708, 1.5708]: clamped"),
        "{stderr}"
    );
    let done = crate::hubsim(&[
        "tire",
        "curve",
        "examples/tires/table-sedan.toml",
        "--fz",
        "4000",
        "--slip-min",
        "-1",
        "--slip-max",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(
        stderr.contains("warning: slip -1 is outside the tire's valid range [-0.3, 0.3]"),
        "{stderr}"
    );
}
