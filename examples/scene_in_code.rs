//! A scene built in code, without TOML: a 1.9 mm lumen, an eccentric lipid deposit on a 200 µm
//! media layer, the Table 1 lancet beside it and one cutting stroke, simulated and summarised.
//!
//! `cargo run --release --example scene_in_code`

use microlancet::cutting::{self, NoObserver};
use microlancet::scene::{MaterialPreset, SceneBuilder, WallSide, Waveform};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = SceneBuilder::new("in-code")
        .description("the default scene's lumen and lipid deposit, one stroke")
        .straight_lumen([0.0, -1000.0], 3000.0, 1900.0)
        .eccentric_deposit(WallSide::Right, &[[1500.0, 0.0], [1600.0, 200.0], [1950.0, 200.0], [2050.0, 0.0]], MaterialPreset::Lipid)
        .wall_layer(200.0, MaterialPreset::Media)
        .device(462.3, 0.0, 20.0, 2.0)
        .stroke(Waveform::Sine, 15.0, 200.0, 1)
        .force_limit_mn(5.4)
        .apposition(0.1, 20.0, 1.0)
        .steps(2000, 8)
        .medium_damping_per_s(20000.0)
        .build()?;
    let mut samples = Vec::new();
    let summary = cutting::simulate(&scene, &mut NoObserver, &mut samples)?;
    print!("{}", summary.table());
    Ok(())
}
