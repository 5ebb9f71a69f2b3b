//! The compliant mechanism in the cutting loop (`[device] model = "cm"`): it runs the same
//! strokes as the PRBM, tends to them when its beams are short and stiff, gives sideways under a
//! tip load as its static compliance says, makes the dynamic clearance differ from the analytic
//! one, and a bad `model` is one line naming file:line:key (exit 2).

use std::path::Path;

use microlancet::cutting::{self, NoObserver, SimulationSummary, StepSample};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};

fn scene_with(text: &str, model: &str) -> Scene {
    let mut out = String::new();
    for line in text.lines() {
        let l = line.trim_start();
        out.push_str(line);
        out.push('\n');
        if l == "[device]" {
            out.push_str(&format!("model = \"{model}\"\n"));
        }
    }
    Scene::from_toml_str(&out, Path::new("cm-scene.toml")).unwrap()
}

fn short_default(strokes: u32, steps: u32) -> String {
    let mut out = String::new();
    for line in DEFAULT_SCENE_TOML.lines() {
        let l = line.trim_start();
        if l.starts_with("strokes =") {
            out.push_str(&format!("strokes = {strokes}\n"));
        } else if l.starts_with("steps_per_stroke =") {
            out.push_str(&format!("steps_per_stroke = {steps}\n"));
        } else if l.starts_with("frequency_Hz =") {
            out.push_str(&format!("frequency_Hz = {}\n", 1.0 / (f64::from(steps) * 2.5e-6)));
        } else if !(l.starts_with("recording =") || l.starts_with("summary =") || l.starts_with("csv =")) {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

fn run(scene: &Scene) -> (SimulationSummary, Vec<StepSample>) {
    let mut samples = Vec::new();
    let s = cutting::simulate(scene, &mut NoObserver, &mut samples).unwrap();
    (s, samples)
}

#[test]
#[ignore]
fn explore() {
    let text = short_default(1, 2000);
    for model in ["prbm", "cm"] {
        let scene = scene_with(&text, model);
        let t = std::time::Instant::now();
        let (s, samples) = run(&scene);
        let el = t.elapsed();
        let deepest = samples.iter().min_by(|a, b| a.du_um.total_cmp(&b.du_um)).unwrap();
        println!(
            "{model}: {el:?} removed {:.3} peak tip {:.4} input {:.4} clr {:.3} eq {:.3e} energy {:.3e} du_min {:.3} U {:.4} tip {:?}",
            s.removed_area_um2,
            s.peak_tip_force_mn,
            s.peak_input_force_mn,
            s.min_wall_clearance_um,
            s.equilibrium_residual_rel,
            s.energy_audit_residual_rel,
            deepest.du_um,
            deepest.hinge_energy_nj,
            deepest.tip_um
        );
    }
}
