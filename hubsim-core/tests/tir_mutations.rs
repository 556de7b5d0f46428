//! Invariant: a damaged `.tir` file never panics the parser or the MF builder; it gives one
//! error line that names the file and line (and, for a missing or garbled coefficient, the
//! section and key), or — if the damage hit only comments or unused keys — a model whose force
//! is finite everywhere.

use hubsim_core::tire::tir::TirFile;
use hubsim_core::tire::{LongitudinalTire, MfTire, TireInput};
use std::path::Path;

const FILES: [&str; 4] = [
    "sedan_pac2002.tir",
    "truck_335_65R22_5_60psi.tir",
    "vw_microbus_185_80R14_pac2002.tir",
    "hubsim_example_mf61_205_60R15.tir",
];

fn read(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/tir")
        .join(name);
    std::fs::read_to_string(path).expect("bundled tir")
}

/// Parses and builds; checks the error's form or the model's finiteness. Returns the error.
fn try_build(text: &str, name: &str) -> Option<String> {
    match TirFile::parse(text, name).and_then(|t| MfTire::from_tir(&t)) {
        Ok(tire) => {
            for &k in &[-0.5, 0.0, 0.1] {
                for &fz in &[0.0, 3000.0, 1e7] {
                    let fx = tire.fx_n(&TireInput::new(k, fz).with_alpha(0.05));
                    assert!(fx.is_finite(), "{name}: built from a mutation, fx = {fx}");
                }
            }
            None
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "one line: {msg}");
            assert!(
                msg.starts_with(&format!("{name}:")),
                "names the file: {msg}"
            );
            let line: usize = msg[name.len() + 1..]
                .split(':')
                .next()
                .and_then(|s| s.parse().ok())
                .unwrap_or_else(|| panic!("names a line: {msg}"));
            assert!(
                line >= 1 && line <= text.split('\n').count().max(1),
                "{msg}"
            );
            Some(msg)
        }
    }
}

/// A small deterministic generator (xorshift64*), so that failures reproduce.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

#[test]
fn truncated_files() {
    let mut count = 0;
    for name in FILES {
        let text = read(name);
        let mut cut = 0;
        while cut < text.len() {
            if text.is_char_boundary(cut) {
                try_build(&text[..cut], name);
                count += 1;
            }
            cut += 37;
        }
        // Cut just before the longitudinal coefficients: a required key is missing.
        let at = text.find("PCX1").expect("has PCX1");
        let msg = try_build(&text[..at], name).expect("must fail");
        assert!(
            msg.contains("PCX1") || msg.contains("FNOMIN") || msg.contains("RADIUS"),
            "{msg}"
        );
    }
    assert!(count > 1000, "{count} truncations");
}

#[test]
fn each_required_key_removed() {
    for name in FILES {
        let text = read(name);
        for key in ["FNOMIN", "UNLOADED_RADIUS", "PCX1", "PDX1", "PKX1"] {
            let damaged: String = text
                .split_inclusive('\n')
                .filter(|l| !l.trim_start().to_ascii_uppercase().starts_with(key))
                .collect();
            let msg =
                try_build(&damaged, name).unwrap_or_else(|| panic!("{name} without {key} built"));
            assert!(msg.contains(key), "{msg}");
            assert!(msg.contains('['), "names the section: {msg}");
        }
    }
}

#[test]
fn every_coefficient_garbled() {
    let mut count = 0;
    for name in FILES {
        let text = read(name);
        let lines: Vec<&str> = text.split('\n').collect();
        for (i, line) in lines.iter().enumerate() {
            let trimmed = line.trim_start();
            let Some((key, _)) = trimmed.split_once('=') else {
                continue;
            };
            let key = key.trim().to_string();
            // The keys the MF longitudinal model reads (the others may be anything).
            let read_by_mf = [
                "PCX", "PDX", "PEX", "PKX", "PHX", "PVX", "PPX", "RBX", "RCX", "REX", "RHX",
            ]
            .iter()
            .any(|p| key.starts_with(p))
                || [
                    "LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LXAL", "LMY", "FNOMIN",
                    "FZMAX", "KPUMIN", "KPUMAX",
                ]
                .contains(&key.as_str());
            if !read_by_mf {
                continue;
            }
            let garbled = format!("{key} = 1.2.3x $ garbled");
            let mut damaged = lines.clone();
            damaged[i] = &garbled;
            let msg = try_build(&damaged.join("\n"), name)
                .unwrap_or_else(|| panic!("{name}: garbled {key} built"));
            assert!(
                msg.starts_with(&format!("{name}:{}:", i + 1)),
                "line {}: {msg}",
                i + 1
            );
            assert!(msg.contains(&key) && msg.contains("not a number"), "{msg}");
            count += 1;
        }
    }
    assert!(count > 100, "{count} garbled coefficients");
}

#[test]
fn binary_junk_inserted() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut count = 0;
    for name in FILES {
        let text = read(name).into_bytes();
        for _ in 0..400 {
            let mut bytes = text.clone();
            let n = 1 + rng.below(16);
            let at = rng.below(bytes.len());
            for j in 0..n {
                let b = (rng.next() & 0xFF) as u8;
                if rng.below(2) == 0 {
                    bytes.insert(at + j, b);
                } else if at + j < bytes.len() {
                    bytes[at + j] = b;
                }
            }
            // The CLI reads files lossily (invalid UTF-8 becomes U+FFFD), as here.
            let damaged = String::from_utf8_lossy(&bytes);
            try_build(&damaged, name);
            count += 1;
        }
        // Pure junk.
        let junk: Vec<u8> = (0..2000).map(|_| (rng.next() & 0xFF) as u8).collect();
        assert!(try_build(&String::from_utf8_lossy(&junk), name).is_some());
    }
    assert!(count >= 1600);
}

#[test]
fn shape_factor_outside_its_range_names_pcx1() {
    // Cx = PCX1·LCX must lie in (0, 10] (the same bound as C and b0 of the other Magic Formula
    // models; the inline sine relies on |Cx·atan φ| ≤ 5π).
    for (value, ok) in [("12.0", false), ("-1.6", false), ("9.5", true)] {
        let text = read("hubsim_example_mf61_205_60R15.tir");
        let damaged: String = text
            .split_inclusive('\n')
            .map(|l| {
                if l.trim_start().starts_with("PCX1") {
                    format!("PCX1 = {value}\n")
                } else {
                    l.to_string()
                }
            })
            .collect();
        let result = try_build(&damaged, "hubsim_example_mf61_205_60R15.tir");
        match (ok, result) {
            (true, None) => {}
            (false, Some(msg)) => {
                assert!(msg.contains("[LONGITUDINAL_COEFFICIENTS] PCX1"), "{msg}");
                assert!(msg.contains("(0, 10]"), "{msg}");
            }
            (ok, result) => panic!("PCX1 = {value}: expected ok = {ok}, got {result:?}"),
        }
    }
}
