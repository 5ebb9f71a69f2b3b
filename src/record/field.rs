//! Filled fields in 2D views and the healthy wall's pressure along the vessel.
//!
//! Rerun 0.36.3 draws no filled shape in a 2D view: `Mesh3D` appears only in 3D views, and
//! `Boxes2D`, `Ellipses2D` and the strips are outlines. An `Image` is drawn filled, at its pixel
//! coordinates; with a `Transform3D` (translation and scale) on its entity it lands on the
//! vessel frame in µm. So a field on the deformed tissue is rasterised on the CPU into an RGBA
//! image (transparent outside the tissue) over the part of the tip region the window covers, at
//! [`FIELD_PIXELS_MAX`] pixels along the region's longer side, and its colour bar is a one-row
//! image of the ramp between two labels.

use rerun::{AnyValues, AsComponents, Clear, Color, Image, LineStrips2D, Points2D, Radius, Transform3D};

use super::format::fmt_qty;
use super::region::Rect;
use super::style::ramp_color;
use super::{f32p, paths, RecordError, Recorder};

/// Pixels along the tip region's longer side of a field image (the default region, 94.7 µm ×
/// 138 µm, gets 0.54 µm pixels, about half the default element size).
pub const FIELD_PIXELS_MAX: f64 = 256.0;

/// The colour of wall where no pressure is computed (bare rigid wall, the unread ends of a
/// window): a neutral grey, apart from every colour of the ramp.
pub const NO_PRESSURE_COLOR: [u8; 3] = [120, 120, 120];

/// Entries of the colour bar's ramp image.
const BAR_PIXELS: usize = 64;

/// A field's range and name as the legend and the colour bar state it.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldRange {
    /// What is drawn (`max principal stretch λ₁`), as the legend names it.
    pub name: String,
    /// Its short name on the colour bar (`λ₁`, `wall pressure`).
    pub symbol: String,
    /// The value drawn blue, and the value drawn red (and everything above), in `unit`.
    pub range: [f64; 2],
    /// The unit of the values (`""` for a ratio).
    pub unit: String,
}

impl FieldRange {
    fn label(&self, v: f64) -> String {
        if self.unit.is_empty() {
            super::format::fmt_sig(v, super::LABEL_DIGITS)
        } else {
            fmt_qty(v, &self.unit)
        }
    }
}

/// A field rasterised: RGBA rows from the smallest y up (the +y-up half turn shows row 0 at
/// the bottom), `[width, height]` pixels of `px_um` µm from `origin_um`.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// RGBA, row-major, row 0 at `origin_um[1]`.
    pub rgba: Vec<u8>,
    /// Width and height, pixels.
    pub size: [u32; 2],
    /// Lower-left corner, µm.
    pub origin_um: [f64; 2],
    /// Pixel side, µm.
    pub px_um: f64,
}

/// Fills every triangle (vessel frame, µm) with the colour of its value over `within`, at
/// pixels of `px_um`; pixels whose centre no triangle covers stay transparent. `None` when no
/// triangle reaches `within`.
pub fn rasterize(triangles_um: &[[[f64; 2]; 3]], colors: &[[u8; 3]], within: Rect, px_um: f64) -> Option<Raster> {
    let reach: Vec<[f64; 2]> = triangles_um.iter().flatten().copied().filter(|p| within.contains(*p)).collect();
    let bbox = Rect::around(&reach, px_um)?;
    let lo = [bbox.min_um[0].max(within.min_um[0]), bbox.min_um[1].max(within.min_um[1])];
    let hi = [bbox.max_um[0].min(within.max_um[0]), bbox.max_um[1].min(within.max_um[1])];
    let w = ((hi[0] - lo[0]) / px_um).ceil().max(1.0) as usize;
    let h = ((hi[1] - lo[1]) / px_um).ceil().max(1.0) as usize;
    let mut rgba = vec![0u8; 4 * w * h];
    for (t, c) in triangles_um.iter().zip(colors) {
        fill_triangle(t, *c, lo, px_um, [w, h], &mut rgba);
    }
    Some(Raster { rgba, size: [w as u32, h as u32], origin_um: lo, px_um })
}

/// Sets the pixels whose centres lie in triangle `t` (either orientation) to `c`, opaque.
fn fill_triangle(t: &[[f64; 2]; 3], c: [u8; 3], origin: [f64; 2], px: f64, size: [usize; 2], rgba: &mut [u8]) {
    let [a, b, d] = *t;
    let area = (b[0] - a[0]) * (d[1] - a[1]) - (d[0] - a[0]) * (b[1] - a[1]);
    if !(area.abs() > 1e-12) {
        return;
    }
    let col = |x: f64| (x - origin[0]) / px - 0.5;
    let row = |y: f64| (y - origin[1]) / px - 0.5;
    let xs = [a[0], b[0], d[0]];
    let ys = [a[1], b[1], d[1]];
    let (c0, c1) = (col(xs.iter().copied().fold(f64::INFINITY, f64::min)).ceil().max(0.0) as usize, col(xs.iter().copied().fold(f64::NEG_INFINITY, f64::max)).floor());
    let (r0, r1) = (row(ys.iter().copied().fold(f64::INFINITY, f64::min)).ceil().max(0.0) as usize, row(ys.iter().copied().fold(f64::NEG_INFINITY, f64::max)).floor());
    if c1 < 0.0 || r1 < 0.0 {
        return;
    }
    let (c1, r1) = ((c1 as usize).min(size[0] - 1), (r1 as usize).min(size[1] - 1));
    let edge = |p: [f64; 2], q: [f64; 2], x: [f64; 2]| ((q[0] - p[0]) * (x[1] - p[1]) - (x[0] - p[0]) * (q[1] - p[1])) * area.signum();
    for r in r0..=r1 {
        for k in c0..=c1 {
            let x = [origin[0] + (k as f64 + 0.5) * px, origin[1] + (r as f64 + 0.5) * px];
            if edge(a, b, x) >= 0.0 && edge(b, d, x) >= 0.0 && edge(d, a, x) >= 0.0 {
                let i = 4 * (r * size[0] + k);
                rgba[i..i + 4].copy_from_slice(&[c[0], c[1], c[2], 255]);
            }
        }
    }
}

/// Arc length along `poly` of the point of `poly` closest to `p`, µm.
pub fn arc_of(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    let mut start = 0.0;
    for w in poly.windows(2) {
        let d = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        let t = if l2 > 0.0 { (((p[0] - w[0][0]) * d[0] + (p[1] - w[0][1]) * d[1]) / l2).clamp(0.0, 1.0) } else { 0.0 };
        let q = [w[0][0] + t * d[0], w[0][1] + t * d[1]];
        let dist = (p[0] - q[0]).hypot(p[1] - q[1]);
        if dist < best.0 {
            best = (dist, start + t * l2.sqrt());
        }
        start += l2.sqrt();
    }
    best.1
}

/// The part of `poly` between arc lengths `a` < `b`, µm (empty when they do not overlap it).
pub fn sub_polyline(poly: &[[f64; 2]], a: f64, b: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    let mut start = 0.0;
    for w in poly.windows(2) {
        let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        let at = |s: f64| {
            let t = if l > 0.0 { ((s - start) / l).clamp(0.0, 1.0) } else { 0.0 };
            [w[0][0] + t * (w[1][0] - w[0][0]), w[0][1] + t * (w[1][1] - w[0][1])]
        };
        let (lo, hi) = (a.max(start), b.min(start + l));
        if lo < hi {
            if out.is_empty() {
                out.push(at(lo));
            }
            out.push(at(hi));
        }
        start += l;
    }
    if out.len() < 2 {
        out.clear();
    }
    out
}

/// The parts of `poly` outside every arc-length interval of `covered`.
pub fn polyline_outside(poly: &[[f64; 2]], covered: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
    let total = poly.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum::<f64>();
    let mut iv: Vec<[f64; 2]> = covered.iter().map(|c| [c[0].min(c[1]), c[0].max(c[1])]).collect();
    iv.sort_by(|x, y| x[0].total_cmp(&y[0]));
    let mut out = Vec::new();
    let mut from = 0.0;
    for c in iv {
        if c[0] > from {
            out.push(sub_polyline(poly, from, c[0]));
        }
        from = from.max(c[1]);
    }
    if from < total {
        out.push(sub_polyline(poly, from, total));
    }
    out.retain(|p| p.len() >= 2);
    out
}

/// One run of the wall the tissue reports a pressure for: the interface nodes in wall order.
#[derive(Debug, Clone, PartialEq)]
pub struct WallPressureRun {
    /// The nodes, deformed, vessel frame, µm.
    pub points_um: Vec<[f64; 2]>,
    /// The pressure at each, kPa.
    pub pressure_kpa: Vec<f64>,
}

impl WallPressureRun {
    /// One strip per node, from the midpoint with its predecessor through the node to the
    /// midpoint with its successor, so each node's pressure colours the wall it stands for.
    fn node_strips(&self) -> Vec<Vec<[f64; 2]>> {
        let p = &self.points_um;
        let mid = |i: usize, j: usize| [0.5 * (p[i][0] + p[j][0]), 0.5 * (p[i][1] + p[j][1])];
        (0..p.len())
            .map(|i| {
                let mut s = Vec::with_capacity(3);
                if i > 0 {
                    s.push(mid(i - 1, i));
                }
                s.push(p[i]);
                if i + 1 < p.len() {
                    s.push(mid(i, i + 1));
                }
                if s.len() == 1 {
                    s.push(p[i]);
                }
                s
            })
            .collect()
    }
}

impl Recorder {
    /// Logs the healthy wall along the whole vessel at the current time
    /// (`world/lumen/wall_pressure`): each node of the tissue's `runs` as a strip coloured by
    /// its pressure on the ramp from 0 to `full_scale_kpa`, and the `bare` polylines (wall with
    /// no pressure computed) in [`NO_PRESSURE_COLOR`] at 0 kPa. The pressures are also the
    /// entity's `pressure_kPa` values (one per strip: the selection panel shows them).
    ///
    /// # Errors
    /// A run with different numbers of points and pressures, or the stream rejects the data.
    pub fn log_wall_pressure(&mut self, runs: &[WallPressureRun], bare_um: &[Vec<[f64; 2]>], full_scale_kpa: f64) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        if let Some(r) = runs.iter().find(|r| r.points_um.len() != r.pressure_kpa.len()) {
            return Err(RecordError::LengthMismatch { entity: paths::WALL_PRESSURE.into(), timeline: "-".into(), values: r.pressure_kpa.len(), times: r.points_um.len() });
        }
        if self.legend.pressure_full_scale_kpa != Some(full_scale_kpa) {
            self.legend.pressure_full_scale_kpa = Some(full_scale_kpa);
            self.refresh_legend()?;
            self.log_pressure_bar(full_scale_kpa)?;
        }
        let mut strips: Vec<Vec<[f32; 2]>> = Vec::new();
        let mut colors: Vec<Color> = Vec::new();
        let mut values: Vec<f64> = Vec::new();
        for r in runs {
            for (s, &p) in r.node_strips().iter().zip(&r.pressure_kpa) {
                strips.push(s.iter().copied().map(f32p).collect());
                colors.push(ramp_color(p, 0.0, full_scale_kpa).into());
                values.push(p);
            }
        }
        for b in bare_um {
            strips.push(b.iter().copied().map(f32p).collect());
            colors.push(NO_PRESSURE_COLOR.into());
            values.push(0.0);
        }
        if strips.is_empty() {
            return self.log(paths::WALL_PRESSURE, &Clear::flat());
        }
        let lines = LineStrips2D::new(strips).with_colors(colors).with_radii([Radius::new_ui_points(3.0)]);
        let values = AnyValues::default().with_component::<rerun::components::Scalar>(paths::PRESSURE_KPA_COMPONENT, values);
        self.log(paths::WALL_PRESSURE, &[&lines as &dyn AsComponents, &values])
    }

    /// The wall pressure's colour bar in the vessel view, static: along the bottom left of the
    /// walls, 0 kPa to the full scale.
    fn log_pressure_bar(&self, full_scale_kpa: f64) -> Result<(), RecordError> {
        let Some(v) = self.vessel_bounds else { return Ok(()) };
        let [w, h] = v.size_um();
        let from = [v.min_um[0] + 0.04 * w, v.min_um[1] + 0.03 * h];
        let range = FieldRange { name: "wall pressure".into(), symbol: "wall pressure".into(), range: [0.0, full_scale_kpa], unit: "kPa".into() };
        self.log_color_bar(paths::WALL_PRESSURE_BAR, from, 0.3 * w, 0.008 * h, &range, true)
    }

    /// A colour bar at `entity` (static): the ramp as a one-row image from `from_um` over
    /// `length_um` × `height_um`, the range's ends labelled below it at `<entity>_labels` (a
    /// sibling: a child would inherit the image's pixel scale; `static_` logs it static).
    pub(crate) fn log_color_bar(&self, entity: &str, from_um: [f64; 2], length_um: f64, height_um: f64, range: &FieldRange, static_: bool) -> Result<(), RecordError> {
        let rgba: Vec<u8> = (0..BAR_PIXELS)
            .flat_map(|i| {
                let v = range.range[0] + (range.range[1] - range.range[0]) * (i as f64 + 0.5) / BAR_PIXELS as f64;
                let c = ramp_color(v, range.range[0], range.range[1]);
                [c[0], c[1], c[2], 255]
            })
            .collect();
        let image = Image::from_rgba32(rgba, [BAR_PIXELS as u32, 1]);
        let place = Transform3D::from_translation_scale([from_um[0] as f32, from_um[1] as f32, 0.0], [(length_um / BAR_PIXELS as f64) as f32, height_um as f32, 1.0]);
        let ends = [from_um, [from_um[0] + length_um, from_um[1]]];
        let labels = [format!("{} {}", range.symbol, range.label(range.range[0])), range.label(range.range[1])];
        let labels_entity = format!("{entity}_labels");
        let points =
            Points2D::new(ends.map(f32p)).with_labels(labels).with_colors([super::geometry::LABEL_TEXT_COLOR]).with_radii([Radius::new_ui_points(0.1)]).with_show_labels(true);
        let bar = [&place as &dyn AsComponents, &image];
        if static_ {
            self.log_static(entity, &bar)?;
            self.log_static(&labels_entity, &points)
        } else {
            self.log(entity, &bar)?;
            self.log(&labels_entity, &points)
        }
    }

    /// Logs a field on the deformed tissue of `deposit` filled in the tip region at the current
    /// time (`tip_region/field/<deposit>`): each triangle (µm) in the ramp colour of its value
    /// over `range`, rasterised; the range goes to the legend and to a colour bar in the tip
    /// region (`tip_region/field_bar`). Nothing is drawn before the tip region is set; a window
    /// outside it clears its image.
    ///
    /// # Errors
    /// Different numbers of triangles and values, or the stream rejects the data.
    pub fn log_tissue_field(&mut self, deposit: &str, triangles_um: &[[[f64; 2]; 3]], values: &[f64], range: &FieldRange) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        let Some(region) = self.region else { return Ok(()) };
        if triangles_um.len() != values.len() {
            return Err(RecordError::LengthMismatch { entity: paths::TIP_REGION_FIELD.into(), timeline: "-".into(), values: values.len(), times: triangles_um.len() });
        }
        if self.legend.field.as_ref() != Some(range) {
            self.legend.field = Some(range.clone());
            self.refresh_legend()?;
            let [w, h] = region.size_um();
            self.log_color_bar(paths::TIP_REGION_FIELD_BAR, [region.min_um[0] + 0.06 * w, region.max_um[1] - 0.04 * h], 0.6 * w, 0.012 * h, range, true)?;
        }
        let entity = format!("{}/{deposit}", paths::TIP_REGION_FIELD);
        let colors: Vec<[u8; 3]> = values.iter().map(|&v| ramp_color(v, range.range[0], range.range[1])).collect();
        let [w, h] = region.size_um();
        let Some(r) = rasterize(triangles_um, &colors, region, w.max(h) / FIELD_PIXELS_MAX) else {
            return self.log(&entity, &Clear::flat());
        };
        let place = Transform3D::from_translation_scale([r.origin_um[0] as f32, r.origin_um[1] as f32, 0.0], [r.px_um as f32, r.px_um as f32, 1.0]);
        let image = Image::from_rgba32(r.rgba, r.size);
        self.log(&entity, &[&place as &dyn AsComponents, &image])
    }

    /// Logs the open cuts' grooves (the crack tips' paths, deformed, µm) of `deposit` in the tip
    /// region at the current time (`tip_region/cracks/<deposit>`); none clears them.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_cracks(&self, deposit: &str, grooves_um: &[Vec<[f64; 2]>]) -> Result<(), RecordError> {
        if !self.is_enabled() || self.region.is_none() {
            return Ok(());
        }
        let entity = format!("{}/{deposit}", paths::TIP_REGION_CRACKS);
        let strips: Vec<Vec<[f32; 2]>> = grooves_um.iter().filter(|g| g.len() >= 2).map(|g| g.iter().copied().map(f32p).collect()).collect();
        if strips.is_empty() {
            return self.log(&entity, &Clear::flat());
        }
        self.log(&entity, &LineStrips2D::new(strips).with_colors([CRACK_COLOR]).with_radii([Radius::new_ui_points(1.5)]))
    }
}

impl Recorder {
    /// Logs the outlines of every piece removed from `deposit` so far (reference configuration,
    /// µm, closed) in the tip region at the current time (`tip_region/removed/<deposit>`): the
    /// path the cuts took, which the open grooves show only until each chip breaks free.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_removed(&self, deposit: &str, outlines_um: &[Vec<[f64; 2]>]) -> Result<(), RecordError> {
        if !self.is_enabled() || self.region.is_none() {
            return Ok(());
        }
        let strips: Vec<Vec<[f32; 2]>> = outlines_um.iter().filter(|o| o.len() >= 2).map(|o| o.iter().chain(o.first()).copied().map(f32p).collect()).collect();
        let entity = format!("{}/{deposit}", paths::TIP_REGION_REMOVED);
        if strips.is_empty() {
            return self.log(&entity, &Clear::flat());
        }
        let color = Color::from_unmultiplied_rgba(CRACK_COLOR[0], CRACK_COLOR[1], CRACK_COLOR[2], 140);
        self.log(&entity, &LineStrips2D::new(strips).with_colors([color]).with_radii([Radius::new_ui_points(0.75)]))
    }
}

/// The crack path's colour: white, apart from the ramp and the materials.
pub const CRACK_COLOR: [u8; 3] = [255, 255, 255];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raster_fills_the_pixels_inside_a_triangle_and_no_others() {
        // The lower-left half of a 4 × 4 µm square at 1 µm pixels: the pixel centres strictly
        // below the diagonal x + y = 4 (6 of 16) and the 4 on it (the edge test is inclusive).
        let t = [[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]];
        let r = rasterize(&t, &[[255, 0, 0]], Rect { min_um: [0.0, 0.0], max_um: [4.0, 4.0] }, 1.0).unwrap();
        assert_eq!(r.size, [4, 4]);
        let filled = r.rgba.chunks(4).filter(|p| p[3] == 255).count();
        assert_eq!(filled, 10, "{:?}", r.rgba);
        // Row 0 is the smallest y, all in; the top row (y = 3.5) holds only (0.5, 3.5).
        assert!(r.rgba[..16].chunks(4).all(|p| p[3] == 255));
        assert_eq!(r.rgba[48..].chunks(4).map(|p| p[3]).collect::<Vec<_>>(), [255, 0, 0, 0]);
    }

    #[test]
    fn the_bare_wall_is_the_wall_minus_the_read_runs() {
        let wall = [[0.0, 0.0], [0.0, 10.0], [0.0, 30.0]];
        assert_eq!(arc_of(&wall, [1.0, 12.0]), 12.0);
        let bare = polyline_outside(&wall, &[[5.0, 15.0]]);
        assert_eq!(bare, vec![vec![[0.0, 0.0], [0.0, 5.0]], vec![[0.0, 15.0], [0.0, 30.0]]]);
        assert_eq!(polyline_outside(&wall, &[]), vec![wall.to_vec()]);
    }
}
