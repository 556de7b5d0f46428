//! A tire file can never give a NaN, infinite, reversed or absurd force (issue 12): a `.tir`
//! file whose key parameters leave their physical ranges, whose `[UNITS]` are not SI, or whose
//! built tire gives a bad force anywhere on the check grid is refused with one error line that
//! names the file, the line, the section and key, the value and the allowed range.

use hubsim_core::tire::tir::TirFile;
use hubsim_core::tire::{
    check_forces, BurckhardtParams, BurckhardtSet, FaultKind, LinearTire, LongitudinalTire,
    MagicParams, MagicSet, MfTire, Pacejka89Params, TireInput, FX_PER_FZ_MAX,
};
use proptest::prelude::*;
use std::path::Path;

const FILES: [&str; 4] = [
    "hubsim_example_mf61_205_60R15.tir",
    "sedan_pac2002.tir",
    "truck_335_65R22_5_60psi.tir",
    "vw_microbus_185_80R14_pac2002.tir",
];

fn read(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/tir")
        .join(name);
    std::fs::read_to_string(path).expect("bundled tir")
}

/// The text with the value of `key` (first line that starts with it) replaced, and that
/// line's 1-based number; `None` if the file has no such key.
fn with_value(text: &str, key: &str, value: &str) -> Option<(String, usize)> {
    let mut found = None;
    let lines: Vec<String> = text
        .split('\n')
        .enumerate()
        .map(|(i, line)| {
            let is_key = line
                .trim_start()
                .strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='));
            if is_key && found.is_none() {
                found = Some(i + 1);
                format!("{key} = {value} $ mutated")
            } else {
                line.to_string()
            }
        })
        .collect();
    found.map(|line| (lines.join("\n"), line))
}

fn build(text: &str, name: &str) -> Result<MfTire, String> {
    TirFile::parse(text, name)
        .and_then(|t| MfTire::from_tir(&t))
        .map_err(|e| e.to_string())
}

/// The reproducers of issue 12: each was accepted and gave `fx_n: null` (or a reversed force).
/// Each is now refused at the key's own line, naming the key, the value and the range.
#[test]
fn issue_12_reproducers_are_refused_naming_key_value_and_range() {
    let cases: [(&str, &str, &str, &str); 14] = [
        ("[VERTICAL] FNOMIN", "1e-320", "1e-320", "[100, 1e6] N"),
        (
            "[LONGITUDINAL_COEFFICIENTS] PDX1",
            "1e308",
            "1e308",
            "(0, 3]",
        ),
        (
            "[LONGITUDINAL_COEFFICIENTS] PVX1",
            "1e308",
            "1e308",
            "[-1, 1]",
        ),
        (
            "[LONGITUDINAL_COEFFICIENTS] PVX1",
            "-1e308",
            "-1e308",
            "[-1, 1]",
        ),
        ("[SCALING_COEFFICIENTS] LMUX", "1e308", "1e308", "at most 3"),
        (
            "[SCALING_COEFFICIENTS] LMUX",
            "-1e308",
            "-1e308",
            "must be > 0",
        ),
        (
            "[SCALING_COEFFICIENTS] LFZO",
            "1e-320",
            "1e-320",
            "[100, 1e6] N",
        ),
        (
            "[INCLINATION_ANGLE_RANGE] CAMMIN",
            "1e308",
            "1e308",
            "[-1.571, 0] rad",
        ),
        (
            "[LONGITUDINAL_COEFFICIENTS] PKX1",
            "-20",
            "-20",
            "(0, 1000]",
        ),
        ("[SCALING_COEFFICIENTS] LKX", "-1", "-1", "must be > 0"),
        ("[VERTICAL] FNOMIN", "0", "0", "[100, 1e6] N"),
        ("[DIMENSION] UNLOADED_RADIUS", "310", "310", "[0.05, 3] m"),
        // A rolling-resistance moment of 1e308·Fz·R0 stopped a run at t = 0 as a divergence.
        ("[ROLLING_COEFFICIENTS] QSY1", "1e308", "1e308", "[0, 0.1]"),
        ("[ROLLING_COEFFICIENTS] QSY1", "-0.01", "-0.01", "[0, 0.1]"),
    ];
    let mut checked = 0;
    for name in FILES {
        let text = read(name);
        for (location, value, shown, range) in cases {
            let key = location.rsplit(' ').next().expect("key");
            let Some((damaged, line)) = with_value(&text, key, value) else {
                continue;
            };
            let msg = build(&damaged, name)
                .err()
                .unwrap_or_else(|| panic!("{name}: {key} = {value} was accepted"));
            assert!(
                msg.starts_with(&format!("{name}:{line}: {location}: {shown}")),
                "{key} = {value}: {msg}"
            );
            assert!(msg.contains(range), "{key} = {value}: {msg}");
            assert!(
                !msg.contains('\n') && msg.len() < 400,
                "one short line: {msg}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 40, "{checked} cases");
}

/// A negative slip stiffness reverses the force: with PKX1 < 0 (or LKX < 0) the old code gave
/// Fx < 0 at κ = 0.05 (traction that brakes). Refused, saying why.
#[test]
fn a_negative_slip_stiffness_is_refused_saying_it_reverses_the_force() {
    let text = read("hubsim_example_mf61_205_60R15.tir");
    for (key, value) in [("PKX1", "-22.303"), ("LKX", "-1"), ("PKX1", "0")] {
        let (damaged, _) = with_value(&text, key, value).expect("has the key");
        let msg = build(&damaged, "f.tir").expect_err(key);
        assert!(msg.contains(&format!("{key}: {value}")), "{msg}");
        assert!(msg.contains("reverses the force"), "{msg}");
    }
}

#[test]
fn non_si_units_are_refused_naming_the_accepted_unit() {
    let text = read("hubsim_example_mf61_205_60R15.tir");
    for (key, value, accepted) in [
        ("LENGTH", "'mm'", "'meter'"),
        ("FORCE", "'pound-force'", "'newton'"),
        ("FORCE", "'lbf'", "'newton'"),
        ("ANGLE", "'degrees'", "'radians'"),
        ("MASS", "'lb'", "'kg'"),
        ("TIME", "'ms'", "'second'"),
    ] {
        let (damaged, line) = with_value(&text, key, value).expect("has the key");
        let msg = build(&damaged, "u.tir").expect_err(key);
        let unit = value.trim_matches('\'');
        assert!(
            msg.starts_with(&format!(
                "u.tir:{line}: [UNITS] {key}: unit `{unit}` is not supported"
            )),
            "{msg}"
        );
        assert!(msg.contains(&format!("accepted: {accepted}")), "{msg}");
    }
    // The SI spellings the bundled files use ('radian' and 'radians') and others are read.
    for (key, value) in [("LENGTH", "'m'"), ("ANGLE", "'RAD'"), ("FORCE", "'N'")] {
        let (damaged, _) = with_value(&text, key, value).expect("has the key");
        build(&damaged, "u.tir").unwrap_or_else(|e| panic!("{key} = {value}: {e}"));
    }
}

/// Coefficients that are each in range but make a bad tire at some load are found by the grid.
#[test]
fn the_grid_refuses_coefficients_that_fail_at_some_load() {
    let text = read("hubsim_example_mf61_205_60R15.tir");
    let header = text
        .split('\n')
        .position(|l| l.trim() == "[LONGITUDINAL_COEFFICIENTS]")
        .expect("section")
        + 1;
    // PKX2 = −30: Kx/Fz = PKX1 + PKX2·dfz = 22.3 − 30 = −7.7 at twice the nominal load.
    // PDX2 = −3: μx = PDX1 − PDX2·(1 − Fz/Fz0) = 1.17 + 3 ≈ 4.1 at a light load.
    // PKX3 = 1000: exp(PKX3·dfz) overflows.
    for (key, value, what) in [
        ("PKX2", "-30", "the slip stiffness is -"),
        ("PDX2", "-3", "more than 3·max(1, μ_n)·Fz + 1 N"),
        ("PKX3", "1000", "the slip stiffness is undefined"),
    ] {
        let (damaged, _) = with_value(&text, key, value).expect("has the key");
        let msg = build(&damaged, "g.tir").expect_err(key);
        assert!(
            msg.starts_with(&format!("g.tir:{header}: [LONGITUDINAL_COEFFICIENTS]: ")),
            "{msg}"
        );
        assert!(msg.contains(what) && msg.contains(" at κ = "), "{msg}");
    }
}

/// The bundled files and the built-in models pass the check (it refuses only bad tires), and
/// a model whose friction coefficient is above 3 fails it at the first load.
#[test]
fn good_tires_pass_the_grid_and_a_friction_of_4_does_not() {
    for name in FILES {
        let tire = build(&read(name), name).expect("bundled file builds");
        check_forces(&tire, tire.fnomin_n()).expect("passes");
        // μ at the nominal load: published car and truck tires, 0.8 to 1.4 (the truck's file
        // is fitted in braking only: KPUMAX = 0).
        let fz = tire.fnomin_n();
        let peak = (-100..=100)
            .map(|i| tire.fx_n(&TireInput::new(f64::from(i) / 100.0, fz)).abs())
            .fold(0.0, f64::max)
            / fz;
        assert!((0.8..1.4).contains(&peak), "{name}: μ = {peak}");
    }
    let good: Vec<Box<dyn LongitudinalTire>> = vec![
        Box::new(LinearTire::reference()),
        Box::new(Pacejka89Params::mxv8().build().expect("ok")),
        Box::new(
            MagicParams::from_set(MagicSet::DryTarmac)
                .build()
                .expect("ok"),
        ),
        Box::new(MagicParams::from_set(MagicSet::Ice).build().expect("ok")),
        Box::new(
            BurckhardtParams::from_set(BurckhardtSet::DryAsphalt)
                .build()
                .expect("ok"),
        ),
    ];
    for tire in &good {
        check_forces(tire.as_ref(), 4000.0).expect("passes");
    }
    let grippy = MagicParams {
        set: None,
        b: Some(10.0),
        c: Some(1.9),
        d: Some(4.0),
        e: Some(0.97),
        sh: 0.0,
        sv: 0.0,
    }
    .build()
    .expect("in the model's own range");
    let fault = check_forces(&grippy, 4000.0).expect_err("μ = 4 > 3");
    assert_eq!(fault.kind, FaultKind::TooLarge);
    // The first point beyond 3·Fz + 1 N, at the smallest positive load of the grid (40 N).
    assert_eq!(fault.input.fz_n, 40.0);
    assert!(fault.value.abs() > FX_PER_FZ_MAX * 40.0 + 1.0, "{fault}");
}

#[test]
fn toml_model_reproducers_are_refused_by_name() {
    let sv = MagicParams {
        sv: 1e308,
        ..MagicParams::from_set(MagicSet::DryTarmac)
    }
    .build()
    .expect_err("Sv = 1e308");
    assert!(
        sv.to_string().contains("`Sv`") && sv.to_string().contains("[-0.5, 0.5]"),
        "{sv}"
    );
    let b2 = Pacejka89Params {
        b2: 1e308,
        ..Pacejka89Params::mxv8()
    }
    .build()
    .expect_err("b2 = 1e308");
    assert!(
        b2.to_string().contains("`b2`") && b2.to_string().contains("(0, 3000]"),
        "{b2}"
    );
}

/// One mutation of a numeric value: the kinds of damage issue 12 names.
fn mutation() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("1e-320".to_string()),
        Just("-1e-320".to_string()),
        Just("1e30".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("x1.2".to_string()),
        Just("'text'".to_string()),
        (-1e6..1e6f64).prop_map(|v| format!("{v}")),
        (-400i32..400).prop_map(|e| format!("1e{e}")),
        (-400i32..400).prop_map(|e| format!("-3.7e{e}")),
    ]
}

/// The lines of `text` that hold a numeric `KEY = value`.
fn numeric_lines(text: &str) -> Vec<usize> {
    text.split('\n')
        .enumerate()
        .filter(|(_, l)| {
            l.split_once('=').is_some_and(|(k, v)| {
                !k.trim_start().starts_with(['$', '!'])
                    && v.split('$')
                        .next()
                        .unwrap_or("")
                        .trim()
                        .parse::<f64>()
                        .is_ok()
            })
        })
        .map(|(i, _)| i)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Any numeric key of a bundled file set to 0, a negative, a huge or tiny number, NaN or
    /// garbage (one to three keys at once): an error of one line naming the file, or a tire
    /// whose force is finite and of a sane size everywhere, never a panic.
    #[test]
    fn any_mutation_gives_an_error_or_a_finite_tire(
        file in 0..FILES.len(),
        picks in prop::collection::vec((any::<prop::sample::Index>(), mutation()), 1..4),
        probes in prop::collection::vec((-1.5..1.5f64, 0.0..1.0f64, 0.05..1.2f64, -0.3..0.3f64, -0.3..0.3f64), 20),
    ) {
        let name = FILES[file];
        let text = read(name);
        let numeric = numeric_lines(&text);
        let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
        for (pick, value) in &picks {
            let i = numeric[pick.index(numeric.len())];
            let key = lines[i].split_once('=').map(|(k, _)| k.trim().to_string()).unwrap_or_default();
            lines[i] = format!("{key} = {value}");
        }
        match build(&lines.join("\n"), name) {
            Err(msg) => {
                prop_assert!(msg.starts_with(&format!("{name}:")), "{msg}");
                prop_assert!(!msg.contains('\n'), "{msg}");
                // The file's own text is echoed in backquotes; nothing else may be NaN or inf.
                let own: String = msg.split('`').step_by(2).collect();
                prop_assert!(!own.contains("NaN") && !own.contains("inf "), "no NaN printed: {msg}");
            }
            Ok(tire) => {
                let fz_top = 3.0 * tire.fnomin_n();
                for (slip, load, mu, alpha, camber) in &probes {
                    let fz = load * fz_top;
                    let input = TireInput::new(*slip, fz).with_mu(*mu).with_camber(*camber);
                    let input = if tire.has_combined_slip() { input.with_alpha(*alpha) } else { input };
                    let fx = tire.fx_n(&input);
                    prop_assert!(fx.is_finite(), "{name} {picks:?}: Fx = {fx} at {input:?}");
                    prop_assert!(fx.abs() <= 10.0 * fz + 1.0, "{name} {picks:?}: Fx = {fx} at {input:?}");
                    let k = tire.slip_stiffness_n(&input);
                    prop_assert!(k.is_finite(), "{name} {picks:?}: Kx = {k} at {input:?}");
                }
            }
        }
    }
}

/// Every numeric key of every bundled file, one at a time, set to each fixed kind of damage:
/// counted, so that both outcomes are seen (keys the longitudinal model does not read build).
#[test]
fn every_numeric_key_with_every_kind_of_damage() {
    let values = ["0", "-1", "1e308", "-1e308", "1e-320", "1e30", "NaN", "x"];
    let (mut refused, mut built) = (0, 0);
    for name in FILES {
        let text = read(name);
        let lines: Vec<&str> = text.split('\n').collect();
        for i in numeric_lines(&text) {
            let key = lines[i].split_once('=').map_or("", |(k, _)| k.trim());
            for value in values {
                let mut damaged: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
                damaged[i] = format!("{key} = {value}");
                match build(&damaged.join("\n"), name) {
                    Err(msg) => {
                        assert!(msg.starts_with(&format!("{name}:")), "{msg}");
                        refused += 1;
                    }
                    Ok(tire) => {
                        // Built means it passed the grid; one more point off the grid.
                        let fx = tire.fx_n(&TireInput::new(0.123, 0.77 * tire.fnomin_n()));
                        assert!(fx.is_finite(), "{name}: {key} = {value}: Fx = {fx}");
                        built += 1;
                    }
                }
            }
        }
    }
    println!("{refused} refused, {built} built");
    assert!(
        refused > 800 && built > 2000,
        "{refused} refused, {built} built"
    );
}
