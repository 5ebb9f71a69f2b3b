//! The compliant mechanism in the cutting loop (`[device] model = "cm"`): it runs the same
//! strokes as the PRBM, tends to them when its beams are short and stiff, gives sideways under a
//! tip load as its static compliance says, makes the dynamic clearance differ from the analytic
//! one, and a bad `model` is one line naming file:line:key (exit 2).

use crate::cm_support;

use std::path::Path;

use microlancet::clearance::{analytic_sweep, clearance_of_vessel_links};
use microlancet::cm::chain::{CmModel, LINK_BODIES};
use microlancet::cm::statics::{solve, tip_um, Loads};
use microlancet::cutting::{self, NoObserver, SimulationSummary, StepSample};
use microlancet::energy::prbm_energy_at;
use microlancet::kinematics::{JointPoints, Linkage};
use microlancet::scene::{LinkJoints, Scene};
use microlancet::sim::LancetConfig;
use microlancet::statics::{virtual_work_input_force, HingeSet};
use nalgebra::{Point2, Vector2};

fn run(scene: &Scene) -> (SimulationSummary, Vec<StepSample>) {
    let mut samples = Vec::new();
    let s = cutting::simulate(scene, &mut NoObserver, &mut samples).unwrap();
    (s, samples)
}

/// A plaque-free lumen (centreline x = 0, along +y) whose right wall lies `gap_um` beyond the
/// tip ball's farthest reach over the stroke near the tip (y > 600 µm), and 60 µm beyond the
/// device's widest point elsewhere; the device turned by `rotation_deg`; one sine stroke of
/// `amplitude_um` in `steps` steps of 2.5 µs; the head pressed toward +x with `preload_mn` on a
/// 100 N/m spring (0.1 mg head, damping ratio 10: it creeps onto the wall instead of bouncing) against a wall as strong as calcified plaque (5 MPa), so that
/// it may bear the tip's load. The bare wall is rigid (`[wall] bare = "rigid"`): these tests
/// measure the mechanism's own compliance, which a deformable wall would mix with the media's.
fn wall_scene(model: &str, rotation_deg: f64, gap_um: f64, amplitude_um: f64, steps: u32, preload_mn: f64) -> Scene {
    let linkage = Linkage::paper();
    let (s, c) = rotation_deg.to_radians().sin_cos();
    let (offset_x, tip_radius) = (400.0, 2.0);
    let x_of = |p: Point2<f64>| offset_x + c * p.x - s * p.y;
    let tip_x = [0.0, -amplitude_um].iter().map(|&du| x_of(linkage.tip(du).unwrap())).fold(f64::MIN, f64::max);
    let body_x = JointPoints::from(&linkage.pose(0.0).unwrap()).all()[..6].iter().map(|&p| x_of(p)).fold(f64::MIN, f64::max);
    let (narrow, wide) = (2.0 * (tip_x + tip_radius + gap_um), 2.0 * (tip_x.max(body_x) + 60.0));
    let text = format!(
        r#"name = "cm-wall"
[lumen]
shape = "polyline"
points_um = [[0.0, -400.0], [0.0, 450.0], [0.0, 600.0], [0.0, 1400.0]]
diameters_um = [{wide}, {wide}, {narrow}, {narrow}]
[device]
model = "{model}"
offset_x_um = {offset_x}
offset_y_um = 0.0
rotation_deg = {rotation_deg}
link_width_um = 20.0
tip_radius_um = {tip_radius}
[stroke]
waveform = "sine"
amplitude_um = {amplitude_um}
frequency_Hz = {f}
strokes = 1
[feed]
preload_mN = {preload_mn}
apposition_stiffness_N_per_m = 100.0
catheter_mass_mg = 0.1
damping_ratio = 10.0
[wall]
strength_kPa = 5000.0
bare = "rigid"
[sim]
steps_per_stroke = {steps}
medium_damping_per_s = 20000.0
"#,
        f = 1.0 / (f64::from(steps) * 2.5e-6),
    );
    Scene::from_toml_str(&text, Path::new("cm-wall.toml")).unwrap()
}

/// The joint points as each link of the CM's static solution carries them, seed frame.
fn static_links(model: &CmModel, loads: Loads) -> (LinkJoints, Point2<f64>) {
    let sol = solve(model, loads, None).unwrap();
    let pose = model.forward(&sol.q);
    let p0 = JointPoints::from(&model.pose0);
    let carried = |i: usize| p0.map(|p| pose.carried(model, LINK_BODIES[i], p));
    (LinkJoints { link2: carried(0), link3: carried(1), link4: carried(2), link6: carried(3) }, tip_um(model, &pose))
}

fn cm_model(scene: &Scene) -> CmModel {
    let config = LancetConfig { link_width_um: scene.device.link_width_um, tip_radius_um: scene.device.tip_radius_um, ..LancetConfig::default() };
    CmModel::new(&scene.device.linkage, &scene.device.linkage.design.flexures, &config).unwrap()
}

#[test]
fn cm_dynamic_clearance_is_that_of_its_own_static_pose_not_the_closed_form() {
    // Turned 10°, the tip approaches the right wall as the cable pulls: the nearest approach is
    // at full stroke, where the CM's beams have drifted off the closed-form pose.
    let scene = wall_scene("cm", 10.0, 8.0, 15.0, 400, 0.0);
    let (s, _) = run(&scene);
    assert_eq!(s.model.name(), "cm");
    assert_eq!(serde_json::to_value(&s).unwrap()["model"], "cm");
    let analytic = analytic_sweep(&scene, &scene.device.linkage, scene.clearance.samples).unwrap();
    let d = &s.clearance;
    // Independently: the clearance of the CM static solve's link poses at the dynamic minimum's Δu.
    let (links, _) = static_links(&cm_model(&scene), Loads::displacement(d.du_um));
    let placed = links.map(|p| scene.device.placement.point_to_vessel(p));
    let expected = clearance_of_vessel_links(&scene.lumen, &placed, scene.device.link_width_um, scene.device.tip_radius_um).unwrap().nearest.margin_um;
    println!(
        "CM: dynamic {:.4} µm at Δu = {:.4} µm ({}), static pose {expected:.4} µm, analytic {:.4} µm ({})",
        d.min_margin_um, d.du_um, d.location, analytic.min_margin_um, analytic.location
    );
    // Measured: dynamic 8.473 µm at Δu = −15.001 µm, static pose 8.490 µm, analytic 8.000 µm;
    // the PRBM's dynamic 7.980 µm (its step's 0.02 µm off the closed form).
    assert!((d.min_margin_um - expected).abs() < 0.05, "dynamic {} vs static {expected}", d.min_margin_um);
    assert!((d.min_margin_um - analytic.min_margin_um).abs() > 0.2, "dynamic {} vs analytic {}", d.min_margin_um, analytic.min_margin_um);
    // The PRBM's links are at the closed form: its dynamic clearance is the analytic one.
    let (p, _) = run(&wall_scene("prbm", 10.0, 8.0, 15.0, 400, 0.0));
    println!("PRBM: dynamic {:.4} µm, analytic {:.4} µm", p.clearance.min_margin_um, analytic.min_margin_um);
    assert!((p.clearance.min_margin_um - analytic.min_margin_um).abs() < 0.05);
}

#[test]
fn a_lateral_tip_load_bends_the_cm_as_its_static_compliance_says_and_not_the_prbm() {
    // The head pressed with 1 mN until the tip rests on the rigid right wall, the cable held.
    let samples_of = |model: &str| {
        let scene = wall_scene(model, 0.0, 0.5, 0.01, 800, 1.0);
        let (_, samples) = run(&scene);
        (scene, samples)
    };
    for model in ["prbm", "cm"] {
        let (scene, samples) = samples_of(model);
        let last = samples.last().unwrap();
        let seed_from_vessel = scene.device.placement.fed(last.feed_um).vessel_from_seed().inverse();
        let tip = seed_from_vessel.transform_point(parry2d_f64::math::Vector::new(last.tip_um[0], last.tip_um[1]));
        let tip = Point2::new(tip.x, tip.y);
        // The tip ball and the end of the blade (which tapers to the tip's diameter at N) meet the
        // wall together: their sum is the load at N.
        let on_tip = [last.tip_force_mn[0] + last.blade_force_mn[0], last.tip_force_mn[1] + last.blade_force_mn[1]];
        let f = seed_from_vessel.transform_vector(parry2d_f64::math::Vector::new(on_tip[0], on_tip[1]));
        let force = Vector2::new(f.x, f.y);
        let closed = scene.device.linkage.tip(last.du_um).unwrap();
        println!(
            "{model}: feed {} µm, contacts {}, link force {} mN, feed force {} mN, Δu {:.5} µm, tip force {force:?} mN, tip − closed form {:?} µm",
            last.feed_um,
            last.contacts,
            last.link_contact_force_mn,
            last.feed_force_mn,
            last.du_um,
            tip - closed
        );
        assert!(force.norm() > 0.5, "the wall pushes the tip back with most of the preload: {force:?}");
        if model == "prbm" {
            assert!((tip - closed).norm() < 0.05);
            continue;
        }
        let model = cm_model(&scene);
        let (_, loaded) = static_links(&model, Loads::displacement(last.du_um).with_tip_force(force));
        let (_, free) = static_links(&model, Loads::displacement(last.du_um));
        println!("cm: static deflection {:?} µm, Rapier − static {:?} µm", loaded - free, tip - loaded);
        assert!((loaded - free).norm() > 0.1, "the tip gives way from the wall: {:?}", loaded - free);
        // Measured: Rapier 1.92 µm across and 2.35 µm along, the static solve 1.87 and 2.37 (0.057 µm apart).
        assert!((tip - loaded).norm() < 0.03 * (loaded - free).norm(), "Rapier {tip} vs static {loaded}");
    }
}

/// Against the closed form at each sample's measured Δu: the largest tip distance (µm), the
/// largest input-force and hinge-energy errors relative to their peaks.
fn off_the_closed_form(scene: &Scene, samples: &[StepSample]) -> (f64, f64, f64) {
    let linkage = &scene.device.linkage;
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let (mut tip, mut force, mut energy, mut f_peak, mut u_peak) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for s in samples {
        let closed = scene.device.placement.point_to_vessel(linkage.tip(s.du_um).unwrap());
        tip = tip.max((Point2::new(s.tip_um[0], s.tip_um[1]) - closed).norm());
        let f = virtual_work_input_force(linkage, s.du_um, k, Vector2::zeros(), HingeSet::Six).unwrap();
        let u = prbm_energy_at(linkage, s.du_um, k, HingeSet::Six).unwrap();
        (force, energy, f_peak, u_peak) = (force.max((s.input_force_mn - f).abs()), energy.max((s.hinge_energy_nj - u).abs()), f_peak.max(f.abs()), u_peak.max(u));
    }
    (tip, force / f_peak, energy / u_peak)
}

#[test]
fn short_stiff_beams_run_the_prbm_stroke() {
    // At fixed k, beams shortened from the default 91.65 µm arcs to 3 µm: the CM's stroke in the
    // cutting loop tends to the PRBM closed form (cm_prbm_limit: 0.020 µm, 0.08 % statically).
    let prbm = wall_scene("prbm", 0.0, 20.0, 15.0, 400, 0.0);
    let measured = |scene: &Scene| off_the_closed_form(scene, &run(scene).1);
    let (tip_p, force_p, energy_p) = measured(&prbm);
    let long = wall_scene("cm", 0.0, 20.0, 15.0, 400, 0.0);
    let mut short = long.clone();
    short.device.linkage.design.flexures = cm_support::arcs_at_design_k(&short.device.linkage, 3.0);
    let ((tip_l, force_l, energy_l), (tip_s, force_s, energy_s)) = (measured(&long), measured(&short));
    println!("off the closed form: PRBM tip {tip_p:.4} µm, force {force_p:.2e}, energy {energy_p:.2e}; CM 91.65 µm beams {tip_l:.4} µm, {force_l:.2e}, {energy_l:.2e}; CM 3 µm beams {tip_s:.4} µm, {force_s:.2e}, {energy_s:.2e}");
    // Measured: PRBM 0.025 µm, 0.98 %, 0.12 %; default beams 6.07 µm, 10 %, 12 %; 3 µm beams
    // 0.045 µm, 0.19 %, 0.12 %. The bounds sit between the limit and the effect.
    assert!(tip_s < 0.1 && force_s < 0.01 && energy_s < 0.01, "3 µm beams: {tip_s} µm, {force_s}, {energy_s}");
    assert!(tip_l > 3.0 && force_l > 0.05 && energy_l > 0.05, "default beams: {tip_l} µm, {force_l}, {energy_l}");
    assert!(tip_p < 0.1 && force_p < 0.01 && energy_p < 0.01);
}

#[test]
fn an_unknown_model_is_one_line_naming_file_line_and_key() {
    let text = microlancet::scene::DEFAULT_SCENE_TOML.replace("[device]\n", "[device]\nmodel = \"beams\"\n");
    let line = text.lines().position(|l| l.starts_with("model =")).unwrap() + 1;
    let err = Scene::from_toml_str(&text, Path::new("bad-model.toml")).unwrap_err().to_string();
    println!("{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(&format!("bad-model.toml:{line}")) && err.contains("device.model") && err.contains("\"prbm\" or \"cm\""), "{err}");
}

#[test]
#[cfg(feature = "cli")] // runs the binary
fn the_cli_refuses_an_unknown_model_with_exit_2() {
    let dir = std::env::temp_dir().join(format!("microlancet-cm-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad-model.toml");
    std::fs::write(&path, microlancet::scene::DEFAULT_SCENE_TOML.replace("[device]\n", "[device]\nmodel = \"beams\"\n")).unwrap();
    for command in ["simulate", "clearance"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_microlancet")).args([command, "--format", "json"]).arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command}: {err}");
        assert!(out.stdout.is_empty() && err.trim_end().lines().count() == 1 && err.contains("device.model"), "{command}: {err}");
    }
}
