//! Invariant: every built-in cycle's trapezoidal distance and top speed are those its data file
//! states (the regulations' values), and its phases add up to the cycle.

use hubsim_core::cycle::{builtin, BUILTIN};

#[test]
fn distances_and_top_speeds_match_the_stated_values() {
    for (name, _) in BUILTIN {
        let c = builtin(name).expect("built-in parses");
        let stated = c.stated_distance_m().expect("header states the distance");
        // The header rounds to 0.1 m (4 decimals in km).
        assert!(
            (c.distance_m() - stated).abs() <= 0.05 + 1e-9,
            "{name}: {} m vs stated {stated} m",
            c.distance_m()
        );
        let max = c.stated_max_kmh().expect("header states the top speed");
        assert!(
            (c.max_speed_mps() * 3.6 - max).abs() < 1e-3,
            "{name}: {} vs {max}",
            c.max_speed_mps() * 3.6
        );
        let phase_sum: f64 = c
            .phases()
            .iter()
            .map(|p| c.distance_between_m(p.start_s, p.end_s))
            .sum();
        if !c.phases().is_empty() {
            assert!(
                (phase_sum - c.distance_m()).abs() < 1e-6,
                "{name}: phases {phase_sum} vs {}",
                c.distance_m()
            );
            assert_eq!(c.phases()[0].start_s, c.start_s());
        }
    }
}

#[test]
fn wltc_class3b_facts() {
    // UN GTR No. 15, Annex 1: 1800 s; Low 0–589, Medium 589–1022, High 1022–1477,
    // Extra High 1477–1800.
    let c = builtin("WLTC-class3b").expect("name forms are forgiving");
    assert_eq!(c.duration_s(), 1800.0);
    let names: Vec<&str> = c.phases().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["Low", "Medium", "High", "Extra High"]);
    assert!(builtin("wltc_class9")
        .unwrap_err()
        .to_string()
        .contains("wltc_class3b"));
}

#[test]
fn user_traces_are_checked_line_by_line() {
    use hubsim_core::cycle::DriveCycle;
    // A BOM before the header (Excel's "CSV UTF-8") is not part of `time_s`.
    let c = DriveCycle::parse_csv("\u{feff}time_s,speed_kmh\n0,0\n10,36\n20,0\n", "bom.csv")
        .expect("parses");
    // 0.5 · 10 m/s · 20 s.
    assert!((c.distance_m() - 100.0).abs() < 1e-9);
    for (text, expected) in [
        // 10⁹ s is 31.7 years: refused with the duration (the limit is 10⁶ s, 11.6 days).
        (
            "time_s,speed_kmh\n0,0\n1e9,36\n",
            "t.csv:3: the cycle lasts 1000000000 s",
        ),
        (
            "time_s,speed_kmh\n0,0\n1,501\n",
            "t.csv:3: speed 501 (501.0 km/h) is above 500 km/h",
        ),
        (
            "time_s,speed_kmh\n0,0\n1,-1\n",
            "t.csv:3: negative speed -1",
        ),
        (
            "time_s,speed_kmh\n0,0\n1,nan\n",
            "t.csv:3: column `speed_kmh`: `nan` is not a finite number",
        ),
        (
            "time_s,speed_kmh\n0,0\n2,1\n1,1\n",
            "t.csv:4: time 1 s does not increase (previous 2 s)",
        ),
        ("#\n#\ntime,speed\n0,0\n", "t.csv:3: the header row needs"),
    ] {
        let e = DriveCycle::parse_csv(text, "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(expected), "{text:?}: {e}");
    }
}
