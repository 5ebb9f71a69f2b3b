//! The real Rerun 0.36.3 viewer takes what microlancet sends: a `simulate --connect` to `rerun --port P --save FILE` saves the same entities, row counts and values as the file recording (and the CSV); the default recording renders under Xvfb to an image showing the plaque and the links in their colours; `--spawn` without a viewer on PATH fails in one line with exit 2; a stderr that is not a terminal gets no progress bar.

#![cfg(unix)]

use std::net::{TcpListener, TcpStream};
use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use microlancet::cutting::COLUMNS;
use microlancet::record::{entity_row_counts, material_color, paths, scalar_values};
use microlancet::scene::DEFAULT_SCENE_TOML;

use crate::scene_support;
use crate::tool_support::{rerun_cli, screenshot_possible};
use scene_support::{coarse_mesh, edit_scene, shortened};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_microlancet"))
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microlancet-viewer-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Steps of the short scene's one stroke.
const SHORT_STEPS: usize = 400;

/// The default scene cut to one stroke of 400 steps at its 2.5 µs step (1000 Hz), its plaque meshed
/// at 2 µm, written to `dir/short.toml`: these tests check what reaches the viewer, not the cut.
fn short_scene(dir: &Path) -> PathBuf {
    let mut edits = shortened(1, SHORT_STEPS as u32);
    edits.extend([coarse_mesh(), ("name =", "name = \"short\"".to_string())]);
    let path = dir.join("short.toml");
    std::fs::write(&path, edit_scene(DEFAULT_SCENE_TOML, &edits)).expect("scene");
    path
}

fn free_loopback_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free port")
}

/// Waits for `child` to exit, killing it after `limit`.
fn wait_or_kill(child: &mut Child, limit: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Ok(Some(status)) = child.try_wait() {
            return Some(status);
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// Sends `signal` to process group `group`; whether any process of it was there.
fn signal_group(group: u32, signal: &str) -> bool {
    Command::new("kill").args([signal, "--", &format!("-{group}")]).stderr(Stdio::null()).status().is_ok_and(|s| s.success())
}

/// Ends every process of group `group` (the pip `rerun` is a wrapper that runs the viewer as a
/// child, and `xvfb-run` starts Xvfb): SIGTERM, up to 30 s for them to flush and go, then SIGKILL.
fn stop_group(group: u32) {
    if !signal_group(group, "-TERM") {
        return;
    }
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(30) {
        if !signal_group(group, "-0") {
            return;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    signal_group(group, "-KILL");
}

/// A `rerun --port P --save FILE` server in its own process group, stopped when dropped.
struct SavingServer {
    child: Child,
}

impl SavingServer {
    fn start(cli: &str, port: u16, save: &Path, log: &Path) -> SavingServer {
        let log = std::fs::File::create(log).expect("log");
        let child = Command::new(cli)
            .args(["--bind", "127.0.0.1", "--port", &port.to_string(), "--save"])
            .arg(save)
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("log"))
            .stderr(log)
            .process_group(0)
            .spawn()
            .expect("start rerun");
        let server = SavingServer { child };
        let start = Instant::now();
        while TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(start.elapsed() < Duration::from_secs(60), "rerun did not listen on 127.0.0.1:{port} within 60 s");
            std::thread::sleep(Duration::from_millis(100));
        }
        server
    }

    fn stop(self) {
        // Drop does it: the whole group, wrapper and viewer.
    }
}

impl Drop for SavingServer {
    fn drop(&mut self) {
        stop_group(self.child.id());
        let _ = self.child.wait();
    }
}

/// One column of the simulation CSV.
/// Waits until `path` has kept its size for `quiet` (at most `limit`).
fn wait_until_size_settles(path: &Path, quiet: Duration, limit: Duration) {
    let start = Instant::now();
    let (mut size, mut since) = (None, Instant::now());
    while start.elapsed() < limit {
        let now = std::fs::metadata(path).map(|m| m.len()).ok();
        if now != size {
            (size, since) = (now, Instant::now());
        } else if size.is_some() && since.elapsed() >= quiet {
            return;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn csv_column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines.map(|l| l.split(',').nth(k).expect("field").parse().expect("a number")).collect()
}

#[test]
fn a_stream_to_a_real_viewer_saves_what_the_file_holds() {
    let Some(cli) = rerun_cli("the streaming test") else { return };
    let dir = temp_dir("stream");
    let scene = short_scene(&dir);
    let file = dir.join("file.rrd");
    let csv = dir.join("steps.csv");
    let out = bin().current_dir(&dir).arg("simulate").arg(&scene).arg("--record").arg(&file).arg("--csv").arg(&csv).output().expect("simulate");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "no progress bar on a pipe: {:?}", String::from_utf8_lossy(&out.stderr));

    let port = free_loopback_port();
    let saved = dir.join("saved.rrd");
    let server = SavingServer::start(&cli, port, &saved, &dir.join("server.log"));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = bin().current_dir(&dir).arg("simulate").arg(&scene).args(["--connect", &url]).output().expect("simulate --connect");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The client has flushed; the server writes what it received a little later.
    wait_until_size_settles(&saved, Duration::from_secs(2), Duration::from_secs(60));
    server.stop();

    let from_file = entity_row_counts(&file).expect("the file recording");
    let from_viewer = entity_row_counts(&saved).expect("the stream the viewer saved");
    assert!(from_file.len() > 30, "{from_file:?}");
    assert_eq!(from_viewer, from_file, "the same entities with the same rows");
    let steps = csv_column(&std::fs::read_to_string(&csv).expect("csv"), "time_s").len();
    assert_eq!(steps, SHORT_STEPS, "one stroke of the short scene's steps");
    for column in ["du_um", "input_force_mN", "tip_x_um", "hinge_energy_nJ", "removed_area_um2"] {
        let series = COLUMNS.iter().find(|c| c.name == column).unwrap_or_else(|| panic!("no column {column}")).path;
        let a = scalar_values(&file, series, paths::SIM_TIME).expect("file values");
        let b = scalar_values(&saved, series, paths::SIM_TIME).expect("streamed values");
        assert_eq!(a.len(), steps, "{series}: one value per step in the file recording");
        assert_eq!(a, b, "{series}: the stream carries the file's values");
        let csv_values = csv_column(&std::fs::read_to_string(&csv).expect("csv"), column);
        let values: Vec<f64> = b.iter().map(|(_, v)| *v).collect();
        assert_eq!(values, csv_values, "{series}: the values the CSV prints (shortest round-trip), bit for bit");
    }
}

/// Pixels within `tol` of `rgb` in an 8-bit RGB(A) PNG.
fn pixels_near(png_path: &Path, rgb: [u8; 3], tol: i32) -> (usize, u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png_path).expect("png")));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    let channels = info.color_type.samples();
    assert!(channels >= 3 && info.bit_depth == png::BitDepth::Eight, "{:?} {:?}", info.color_type, info.bit_depth);
    let near = buf[..info.buffer_size()].chunks(channels).filter(|p| (0..3).all(|k| (i32::from(p[k]) - i32::from(rgb[k])).abs() <= tol)).count();
    (near, info.width, info.height)
}

#[test]
fn the_default_recording_renders_in_the_real_viewer() {
    let Some(cli) = rerun_cli("the screenshot test") else { return };
    if !screenshot_possible("the screenshot test") {
        return;
    }
    let dir = temp_dir("shot");
    // One stroke of the default scene: the view, colours and legend are those of every stroke.
    let rrd = dir.join("default.rrd");
    let out = bin().current_dir(&dir).arg("simulate").arg(short_scene(&dir)).arg("--record").arg(&rrd).output().expect("simulate");
    assert!(out.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(rrd.is_file());
    let png = dir.join("shot.png");
    let port = free_loopback_port().to_string();
    let mut viewer = Command::new("xvfb-run")
        .arg("-a")
        .arg(&cli)
        .arg(&rrd)
        .args(["--renderer", "vulkan", "--bind", "127.0.0.1", "--port", &port, "--window-size", "1600x1000", "--screenshot-to"])
        .arg(&png)
        .env("XDG_RUNTIME_DIR", &dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .process_group(0)
        .spawn()
        .expect("xvfb-run");
    // 0.36.3 saves the screenshot and then panics on the way out (exit 102): the image is the check.
    let status = wait_or_kill(&mut viewer, Duration::from_secs(300));
    // xvfb-run can leave its Xvfb behind when the viewer dies that way.
    stop_group(viewer.id());
    assert!(png.is_file(), "no screenshot (viewer status {status:?})");
    let (plaque, w, h) = pixels_near(&png, material_color("lipid"), 12);
    assert!(w >= 1600 && h >= 1000 && w * 10 == h * 16, "a 1600 × 1000 window (at the viewer's screenshot scale): {w} × {h}");
    // The lipid plaque fills part of both 2D views; the links are drawn in their blue.
    let (links, _, _) = pixels_near(&png, [40, 110, 220], 12);
    let area = (w * h) as usize;
    eprintln!("screenshot {w} × {h}: {plaque} plaque-coloured and {links} link-coloured pixels");
    assert!(plaque > area / 1000, "{plaque} plaque-coloured pixels of {area}");
    assert!(links > area / 2000, "{links} link-coloured pixels of {area}");
    // The tip region fills the tissue with its stretch: near λ₁ = 1 the ramp's blue, which
    // nothing else draws (18 151 pixels of 6.4 M at the end of this one-stroke scene).
    let blue = microlancet::record::ramp_color(1.0, 1.0, microlancet::plaque::STRETCH_LIMIT);
    let (field, _, _) = pixels_near(&png, blue, 12);
    eprintln!("{field} pixels of the field's blue {blue:?}");
    assert!(field > area / 2000, "{field} field-coloured pixels of {area}: the tissue is not filled");
}

#[test]
fn spawn_without_a_viewer_on_path_fails_in_one_line() {
    let dir = temp_dir("spawn");
    let empty = dir.join("empty-bin");
    std::fs::create_dir_all(&empty).expect("dir");
    let scene = short_scene(&dir);
    let out = bin().current_dir(&dir).env("PATH", &empty).arg("simulate").arg(&scene).arg("--spawn").output().expect("runs");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: ") && err.contains("no `rerun` executable on PATH") && err.contains("pip install rerun-sdk==0.36.3"), "{err}");
    assert!(out.stdout.is_empty(), "no report for a run that did not happen");
}

#[test]
fn a_sweep_reports_one_unit_per_search_and_grid_point() {
    use std::sync::atomic::{AtomicU64, Ordering};
    struct Count(AtomicU64, AtomicU64);
    impl microlancet::progress::Progress for Count {
        fn advance(&self, n: u64, total: u64) {
            self.0.fetch_add(n, Ordering::Relaxed);
            self.1.store(total, Ordering::Relaxed);
        }
    }
    let scene = microlancet::scene::Scene::default_scene();
    let mut spec = microlancet::clearance::SweepSpec::around(&scene);
    spec.diameters_um.truncate(2);
    spec.offsets_x_um.truncate(3);
    spec.amplitudes_um.truncate(2);
    spec.samples = 21;
    let count = Count(AtomicU64::new(0), AtomicU64::new(0));
    microlancet::clearance::sweep_with_progress(&scene, &spec, &count).expect("sweep");
    // 2 × 3 searches for the largest safe amplitude, then 2 × 3 × 2 grid points.
    assert_eq!(count.1.load(Ordering::Relaxed), 6 + 12);
    assert_eq!(count.0.load(Ordering::Relaxed), 6 + 12);
}
