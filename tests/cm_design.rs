//! The design file's `[flexures]` table: the bundled beams reproduce the seed's eq. (1) k = 5.65e-7 N·m/rad as a consequence of their geometry (so does the default when the table is absent), and beam geometry that cannot fit is rejected with one line naming file:line:key, the admissible range and a fix, exit 2, nothing written.

use std::path::Path;
#[cfg(feature = "cli")]
use std::process::Command;

use microlancet::design::{BeamShape, Design, PAPER_DESIGN_TOML};

fn with_flexures(extra: &str) -> String {
    let base = PAPER_DESIGN_TOML.split("\n[flexures]").next().unwrap();
    format!("{base}\n[flexures]\n{extra}\n")
}

fn rejected(text: &str) -> String {
    match Design::from_toml_str(text, Path::new("bad.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bundled_beams_give_the_seeds_eq1_stiffness() {
    let d = Design::paper();
    for f in &d.flexures.hinges {
        let k_nm = f.eq1_stiffness_mn_um_per_rad() * 1e-9;
        assert!((k_nm / 5.65e-7 - 1.0).abs() < 1e-5, "{k_nm}");
        assert!(matches!(f.shape, BeamShape::Arc { .. }));
    }
    // Without the table: the [hinges] beam as a 90° arc of the implied length, the same k.
    let bare = PAPER_DESIGN_TOML.split("\n[flexures]").next().unwrap().rsplit_once("\n# The flexures as beams").unwrap().0.to_string();
    let d = Design::from_toml_str(&bare, Path::new("bare.toml")).unwrap();
    assert!(!d.flexures.from_file);
    let k = d.flexures.hinges[0].eq1_stiffness_mn_um_per_rad();
    assert!((k / d.hinges.k_mn_um_per_rad - 1.0).abs() < 1e-12);
}

#[test]
fn geometry_that_cannot_fit_names_the_key() {
    let cases: [(&str, &str, &str); 9] = [
        ("width_um = 25.0\nradius_um = 58.0\nsubtended_angle_deg = 90.0", "flexures.width_um", "(0, 20] µm"),
        ("radius_um = 58.0\nsubtended_angle_deg = 360.0", "flexures.subtended_angle_deg", "(0, 360) deg"),
        ("radius_um = 58.0\nsubtended_angle_deg = -10.0", "flexures.subtended_angle_deg", "(0, 360) deg"),
        ("radius_um = 2.0\nsubtended_angle_deg = 90.0", "flexures.radius_um", "half the width"),
        ("radius_um = 3.0\nsubtended_angle_deg = 60.0", "flexures.subtended_angle_deg", "R φ ≥ width"),
        ("length_um = 4.0", "flexures.length_um", "length ≥ width"),
        ("radius_um = 200.0\nsubtended_angle_deg = 90.0", "flexures.radius_um", "cannot fit"),
        ("length_um = 90.0\nradius_um = 58.0\nsubtended_angle_deg = 90.0", "flexures.length_um", "either"),
        ("radius_um = 58.0", "flexures.radius_um", "without `subtended_angle_deg`"),
    ];
    for (extra, key, range) in cases {
        let text = with_flexures(extra);
        let msg = rejected(&text);
        assert!(msg.starts_with("bad.toml:") && msg.contains(&format!("key `{key}`")) && msg.contains(range) && msg.contains("hint:") && !msg.contains('\n'), "{extra:?}: {msg}");
        let header = text.lines().position(|l| l == "[flexures]").unwrap();
        let line = header + text.lines().skip(header).position(|l| l.starts_with(key.rsplit('.').next().unwrap())).unwrap() + 1;
        assert!(msg.starts_with(&format!("bad.toml:{line}:")), "{extra:?}: line {line}: {msg}");
    }
}

#[test]
fn hinge_tables_override_and_are_located() {
    let text = with_flexures("radius_um = 58.3451\nsubtended_angle_deg = 90.0\n[flexures.B]\nlength_um = 91.648\norientation_deg = 30.0\nbulge = \"outside\"");
    let d = Design::from_toml_str(&text, Path::new("ok.toml")).unwrap();
    assert!(matches!(d.flexures.hinges[5].shape, BeamShape::Straight { .. }) && matches!(d.flexures.hinges[0].shape, BeamShape::Arc { .. }));
    assert!((d.flexures.hinges[5].orientation_rad - 30f64.to_radians()).abs() < 1e-15);
    let bad = with_flexures("radius_um = 58.3451\nsubtended_angle_deg = 90.0\n[flexures.F]\nwidth_um = 21.0");
    let msg = rejected(&bad);
    let line = bad.lines().position(|l| l == "width_um = 21.0").unwrap() + 1;
    assert!(msg.starts_with(&format!("bad.toml:{line}: key `flexures.F.width_um`")), "{msg}");
    for (extra, key) in
        [("segments = 0", "flexures.segments"), ("stress_concentration = 5.0", "flexures.stress_concentration"), ("[flexures.M]\nradius = 3.0", "flexures.M.radius")]
    {
        let msg = rejected(&with_flexures(extra));
        assert!(msg.contains(&format!("key `{key}`")) && msg.contains("hint:"), "{extra}: {msg}");
    }
}

#[test]
#[cfg(feature = "cli")] // runs the binary
fn cli_rejects_bad_beams_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("microlancet-cm-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("wide.toml");
    std::fs::write(&path, with_flexures("width_um = 25.0")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_microlancet")).args(["analyze", "--model", "cm", "--format", "json", "--design"]).arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("wide.toml:") && err.contains("flexures.width_um"), "{err}");
}
