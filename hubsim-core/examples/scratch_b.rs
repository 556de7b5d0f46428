use hubsim_core::tire::{BurckhardtParams, BurckhardtSet, LongitudinalTire, Tire, TireInput};
use std::hint::black_box;
use std::time::Instant;
fn main() {
    let tire = Tire::Burckhardt(
        BurckhardtParams::from_set(BurckhardtSet::DryAsphalt)
            .build()
            .unwrap(),
    );
    for _ in 0..5 {
        let t = Instant::now();
        let mut slip = -0.2;
        let mut acc = 0.0;
        for _ in 0..10_000_000 {
            slip += 1e-4;
            if slip > 0.2 {
                slip = -0.2;
            }
            acc += black_box(&tire).fx_n(&TireInput::new(black_box(slip), 4000.0).with_mu(0.85));
        }
        black_box(acc);
        println!("{:.1} ns", t.elapsed().as_nanos() as f64 / 1e7);
    }
}
