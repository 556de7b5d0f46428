//! Invariant: hubsim's MF 5.2 / 6.1 Fx equals an independent evaluation of Pacejka (2012)
//! equations 4.E1–4.E18 and 4.E50–4.E57 to 1e-6 relative, point by point, on every bundled
//! `.tir` file.
//!
//! The reference values come from `tools/mf_reference.py`, written from the book and not from
//! the Rust code (regenerate: `python3 tools/mf_reference.py
//! hubsim-core/tests/data/mf_reference.csv data/tir/*.tir`; CI checks that the committed file is
//! what the script writes).

use hubsim_core::tire::tir::TirFile;
use hubsim_core::tire::{LongitudinalTire, MfTire, Tire, TireInput};
use std::collections::HashMap;
use std::path::Path;

fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
}

fn load(name: &str) -> MfTire {
    let path = repo_root().join("data/tir").join(name);
    let text = std::fs::read_to_string(&path).expect("bundled tir");
    MfTire::from_tir(&TirFile::parse(&text, name).expect("parses")).expect("builds")
}

#[test]
fn mf_matches_independent_book_evaluation() {
    let csv = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mf_reference.csv"),
    )
    .expect("reference file");
    // Each point through the model itself (the portable form of the inline kernels) and
    // through `Tire` (the fused form where the processor has FMA).
    let mut tires: HashMap<String, (MfTire, Tire)> = HashMap::new();
    let mut checked = 0;
    let mut worst_rel = [0.0f64; 2];
    for (i, line) in csv.lines().enumerate().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        assert_eq!(cols.len(), 8, "line {}", i + 1);
        let num = |k: usize| cols[k].parse::<f64>().expect("number");
        let (tire, dispatched) = tires.entry(cols[0].to_string()).or_insert_with(|| {
            let t = load(cols[0]);
            (t.clone(), Tire::Mf(t))
        });
        let mut input = TireInput::new(num(2), num(1))
            .with_alpha(num(3))
            .with_camber(num(4))
            .with_mu(num(6));
        if !cols[5].is_empty() {
            input = input.with_pressure(num(5));
        }
        assert!(
            !tire.limits().check(&input).any(),
            "reference point outside the range: line {}",
            i + 1
        );
        let expected = num(7);
        // 1e-6 relative; the absolute floor of 1e-9·FNOMIN (a few µN) only matters where Fx
        // crosses zero.
        let tol = 1e-6 * expected.abs() + 1e-9 * tire.fnomin_n();
        for (form, got) in [tire.fx_n(&input), dispatched.fx_n(&input)]
            .into_iter()
            .enumerate()
        {
            assert!(
                (got - expected).abs() <= tol,
                "{} line {} (form {form}): fx {got} vs reference {expected}",
                cols[0],
                i + 1
            );
            if expected.abs() > 1.0 {
                worst_rel[form] = worst_rel[form].max(((got - expected) / expected).abs());
            }
        }
        checked += 1;
    }
    assert_eq!(tires.len(), 4, "all bundled files are covered");
    assert!(checked > 3000, "{checked} points");
    eprintln!(
        "{checked} points, worst relative difference {:e} (model), {:e} (through Tire)",
        worst_rel[0], worst_rel[1]
    );
}

#[test]
fn versions_and_capabilities_of_the_bundled_files() {
    use hubsim_core::tire::MfVersion;
    let sedan = load("sedan_pac2002.tir");
    assert_eq!(sedan.version(), MfVersion::Mf52);
    assert!(
        !sedan.has_combined_slip(),
        "the sedan file has no RBX coefficients"
    );
    assert!(sedan.defaulted_keys().contains(&"RHX1"));
    let truck = load("truck_335_65R22_5_60psi.tir");
    assert_eq!(truck.version(), MfVersion::Mf52); // FITTYP 5
    assert!(truck.has_combined_slip());
    // The truck file's valid slip range is [-0.8, 0] (braking only): traction slip is clamped.
    let inp = TireInput::new(0.1, 20_000.0);
    assert!(truck.limits().check(&inp).slip);
    assert_eq!(truck.fx_n(&inp), truck.fx_n(&TireInput::new(0.0, 20_000.0)));
    let mf61 = load("hubsim_example_mf61_205_60R15.tir");
    assert_eq!(mf61.version(), MfVersion::Mf61);
    assert!(mf61.capabilities().pressure && mf61.capabilities().alpha);
}

#[test]
fn mf61_pressure_terms_act_as_the_book_says() {
    // 4.E15: Kxκ ∝ (1 + PPX1·dpi + PPX2·dpi²). At FNOMIN (dfz = 0), zero shifts aside, the slip
    // stiffness at +20 % pressure over that at nominal is 1 − 0.3485·0.2 + 0.37824·0.04 = 0.9454
    // (the horizontal shift and Ex enter the slope at κ = 0 only through Gx ≈ 1; tolerance 0.2 %).
    let t = load("hubsim_example_mf61_205_60R15.tir");
    let nominal = t.slip_stiffness_n(&TireInput::new(0.0, 4000.0));
    let high = t.slip_stiffness_n(&TireInput::new(0.0, 4000.0).with_pressure(264_000.0));
    let ratio = high / nominal;
    assert!((ratio - 0.945_43).abs() < 0.002, "ratio {ratio}");
}

#[test]
fn finite_for_zero_and_huge_inputs() {
    for name in [
        "sedan_pac2002.tir",
        "truck_335_65R22_5_60psi.tir",
        "vw_microbus_185_80R14_pac2002.tir",
        "hubsim_example_mf61_205_60R15.tir",
    ] {
        let t = load(name);
        for &fz in &[0.0, -10.0, 1e-9, 1.0, 1e5, 1e9, 1e300] {
            for &k in &[-1e300, -1.0, -1e-12, 0.0, 1e-12, 1.0, 1e300] {
                for &a in &[0.0, 0.3, -1e10] {
                    let input = TireInput::new(k, fz)
                        .with_alpha(a)
                        .with_camber(1e6)
                        .with_pressure(1e12);
                    let fx = t.fx_n(&input);
                    assert!(fx.is_finite(), "{name}: fz {fz} k {k} a {a} → {fx}");
                }
            }
        }
        assert_eq!(t.fx_n(&TireInput::new(0.2, 0.0)), 0.0);
    }
}
