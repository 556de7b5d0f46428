use hubsim_core::tire::tir::TirFile;
use hubsim_core::tire::{LongitudinalTire, MagicParams, MagicSet, MfTire, Tire, TireInput};
use std::hint::black_box;
fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    let name = "hubsim_example_mf61_205_60R15.tir";
    let text = std::fs::read_to_string(format!("data/tir/{name}")).unwrap();
    let tire = if which == "magic" {
        Tire::Magic(MagicParams::from_set(MagicSet::DryTarmac).build().unwrap())
    } else {
        Tire::Mf(MfTire::from_tir(&TirFile::parse(&text, name).unwrap()).unwrap())
    };
    let mut slip = -0.2;
    let mut acc = 0.0;
    for _ in 0..100_000 {
        slip += 1e-4;
        if slip > 0.2 {
            slip = -0.2;
        }
        acc += black_box(&tire).fx_n(&TireInput::new(black_box(slip), 4000.0).with_mu(0.85));
    }
    black_box(acc);
}
