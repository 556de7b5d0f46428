//! ns per evaluation of every tire model (`cargo bench -p hubsim-core --bench tire_models`).
//!
//! Each benchmark evaluates `Fx` at a slip that changes from call to call (so that nothing is
//! constant-folded), at 4000 N on dry asphalt (μ_n = 0.85). Samples are 10 000 evaluations
//! each: divan's own choice of sample size sometimes fell to one evaluation per sample, and then
//! reported the clock's ~70 ns overhead as the model's time.

use hubsim_core::tire::tir::TirFile;
use hubsim_core::tire::{
    BurckhardtParams, BurckhardtSet, LinearTire, LongitudinalTire, MagicParams, MagicSet, MfTire,
    Pacejka89Params, StandParams, TableTire, Tire, TireInput,
};
use std::path::Path;

fn main() {
    divan::main();
}

fn mf(name: &str) -> Tire {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/tir")
        .join(name);
    let text = std::fs::read_to_string(path).expect("bundled tir");
    Tire::Mf(MfTire::from_tir(&TirFile::parse(&text, name).expect("parses")).expect("builds"))
}

fn run(bencher: divan::Bencher, tire: Tire, alpha_rad: f64) {
    let mut slip = -0.2;
    bencher.bench_local(|| {
        slip += 1e-4;
        if slip > 0.2 {
            slip = -0.2;
        }
        let input = TireInput::new(divan::black_box(slip), 4000.0)
            .with_mu(0.85)
            .with_alpha(alpha_rad);
        divan::black_box(&tire).fx_n(&input)
    });
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn linear(b: divan::Bencher) {
    run(b, Tire::Linear(LinearTire::reference()), 0.0);
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn stand(b: divan::Bencher) {
    let p = StandParams {
        gradient_n_per_slip: 136_000.0,
        max_force_n: 4000.0,
        reference_fz_n: 4000.0,
    };
    run(b, Tire::Stand(p.build().expect("ok")), 0.0);
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn pacejka89(b: divan::Bencher) {
    let p = Pacejka89Params::mxv8();
    run(b, Tire::Pacejka89(p.build().expect("ok")), 0.0);
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn magic_formula_constants(b: divan::Bencher) {
    run(
        b,
        Tire::Magic(
            MagicParams::from_set(MagicSet::DryTarmac)
                .build()
                .expect("ok"),
        ),
        0.0,
    );
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn mf52_pure_sedan(b: divan::Bencher) {
    run(b, mf("sedan_pac2002.tir"), 0.0);
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn mf61_pure(b: divan::Bencher) {
    run(b, mf("hubsim_example_mf61_205_60R15.tir"), 0.0);
}

/// The model called directly, not through `Tire`: the portable form of the inline kernels
/// (no fused multiply–add), as on a processor without FMA.
#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn mf61_pure_portable(bencher: divan::Bencher) {
    let Tire::Mf(tire) = mf("hubsim_example_mf61_205_60R15.tir") else {
        unreachable!("mf() builds an MF tire")
    };
    let mut slip = -0.2;
    bencher.bench_local(|| {
        slip += 1e-4;
        if slip > 0.2 {
            slip = -0.2;
        }
        let input = TireInput::new(divan::black_box(slip), 4000.0).with_mu(0.85);
        divan::black_box(&tire).fx_n(&input)
    });
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn mf61_combined(b: divan::Bencher) {
    run(b, mf("hubsim_example_mf61_205_60R15.tir"), 0.05);
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn burckhardt(b: divan::Bencher) {
    run(
        b,
        Tire::Burckhardt(
            BurckhardtParams::from_set(BurckhardtSet::DryAsphalt)
                .build()
                .expect("ok"),
        ),
        0.0,
    );
}

#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn table_41x5(b: divan::Bencher) {
    let src = BurckhardtParams::from_set(BurckhardtSet::DryAsphalt)
        .build()
        .expect("ok");
    let mut pts = Vec::new();
    for j in 1..=5 {
        let fz = 1500.0 * f64::from(j);
        for i in -20..=20 {
            let k = f64::from(i) * 0.05;
            pts.push((k, fz, src.fx_n(&TireInput::new(k, fz))));
        }
    }
    run(
        b,
        Tire::Table(TableTire::from_points(&pts).expect("grid")),
        0.0,
    );
}

/// Four corners per step, as the stand evaluates them: four independent MF 6.1 evaluations per
/// iteration (divide the reported time by 4 for ns per evaluation).
#[divan::bench(sample_count = 100, sample_size = 10_000)]
fn mf61_pure_four_corners(bencher: divan::Bencher) {
    let tire = mf("hubsim_example_mf61_205_60R15.tir");
    let mut slip = -0.2;
    bencher.bench_local(|| {
        slip += 1e-4;
        if slip > 0.2 {
            slip = -0.2;
        }
        let t = divan::black_box(&tire);
        let s = divan::black_box(slip);
        [
            t.fx_n(&TireInput::new(s, 4100.0).with_mu(0.85)),
            t.fx_n(&TireInput::new(s * 0.9, 4000.0).with_mu(0.85)),
            t.fx_n(&TireInput::new(s * 1.1, 3100.0).with_mu(0.85)),
            t.fx_n(&TireInput::new(s * 1.2, 3000.0).with_mu(0.85)),
        ]
    });
}
