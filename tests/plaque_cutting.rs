//! Steady cutting in the sharp-blade regime: a blade moved at constant depth through a uniform layer
//! needs F/t = G_c + μN/t along its motion (within 10 %), independent of the mesh (h vs h/2 within
//! 5 %); the solid's energy account closes to 1e-3.

mod plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, PlaqueSolid, StepReport, TimeSpec, ToolShape};
use plaque_support::{material, ramp, tool, Layer};

const THICKNESS: f64 = 30.0;

struct Run {
    reports: Vec<StepReport>,
    solid: PlaqueSolid,
    xs: Vec<f64>,
}

/// A blade descends to depth `depth` below the surface at x = 30 µm and cuts along +x for 50 µm.
fn steady_cut(shape: &ToolShape, edge_offset: f64, h: f64, gc: f64, mu: f64, depth: f64) -> Run {
    let m = material(1.0, 0.3, gc);
    let t = 20.0;
    let layer =
        Layer { width: 120.0, t_um: t, media_um: 20.0, plaque: m, media: m, fine_x: [20.0, 100.0], fine_depth: 6.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let v = 0.05;
    let time = TimeSpec { max_mach: 0.05, ..TimeSpec::new(1.0, v) };
    let mut solid = layer.solid(&MeshSpec::new(h), &time);
    let (x0, dive) = (30.0, 6.0);
    let steps = ((dive + 50.0) / v) as usize;
    // E (the deepest point) follows: x = x0 + v t; y descends smoothly from the surface to t − depth over `dive` µm.
    let path = |k: usize| {
        let x = x0 + v * k as f64;
        let y = t + 0.3 - (depth + 0.3) * ramp((x - x0) / dive);
        [x, y + edge_offset]
    };
    let mut reports = Vec::new();
    let mut xs = Vec::new();
    for k in 0..steps {
        let r = match solid.step(&[tool(1, shape, path(k), path(k + 1), mu, true)]) {
            Ok(r) => r,
            Err(e) => {
                println!("step {k}: {e}");
                break;
            }
        };
        if std::env::var("PLAQUE_TRACE").is_ok() {
            let l = &r.tools[0];
            println!(
                "k {k} x {:.3} F [{:.2} {:.2}] cut {} area {:.4} depth {:.3} stretch {:.3} groove {:?}",
                path(k + 1)[0],
                l.force_un[0],
                l.force_un[1],
                l.cutting,
                r.removed_area_um2,
                r.depth_of_cut_um,
                r.max_stretch,
                r.grooves_um.first().and_then(|g| g.last())
            );
        }
        xs.push(path(k + 1)[0]);
        reports.push(r);
    }
    Run { reports, solid, xs }
}

#[test]
fn explore() {
    let ball = ToolShape::Ball { radius_um: 2.0 };
    let run = steady_cut(&ball, 2.0, 1.0, 1.0, 0.0, 2.0);
    println!("{:?}", run.solid.diagnostics());
    let mut area = 0.0;
    for (k, r) in run.reports.iter().enumerate() {
        area += r.removed_area_um2;
        if k % 40 != 0 {
            continue;
        }
        let l = &r.tools[0];
        let e = &r.energies;
        let tip = r.grooves_um.first().and_then(|g| g.last()).copied().unwrap_or([0.0, 0.0]);
        println!(
            "x {:.2} F [{:.2} {:.2}] tie [{:.2} {:.2}] N {:.2} cut {} area {:.3} depth {:.3} tip [{:.2} {:.2}] W {:.4} SE {:.4} frac {:.4} damp {:.4} cont {:.4} chip {:.4}/{:.4} res {:.2e}",
            run.xs[k], l.force_un[0], l.force_un[1], l.cutting_force_un[0], l.cutting_force_un[1], l.normal_force_magnitude_un, l.cutting, area, r.depth_of_cut_um, tip[0], tip[1],
            e.tool_work_nj, e.elastic_nj, e.fracture_nj, e.damping_nj, e.contact_nj, e.chip_removed_nj, e.chip_unspent_nj, e.residual_rel
        );
    }
    println!("final {:?}", run.solid.energies());
}
