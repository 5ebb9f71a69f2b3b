//! The 2D geometry of a recording: walls, plaque, mechanism, actuator, tip path, contacts,
//! clearance and wall pressure, each with its copy in the tip region (clipped to it) and its
//! entry in the legend.

use rerun::datatypes::Rgba32;
use rerun::{AnnotationContext, Arrows2D, Boxes2D, Clear, Color, LineStrips2D, Points2D, Radius, TextDocument};

use super::field::FieldRange;
use super::format::{fmt_qty, fmt_sig};
use super::region::{scale_bar_um, Rect};
use super::style::{material_color, material_color_name};
use super::{f32p, f32v, paths, RecordError, Recorder};

const WALL_COLOR: [u8; 3] = [170, 170, 170];
const LINK_COLOR: [u8; 3] = [40, 110, 220];
const LINK_LABEL_COLOR: [u8; 3] = [110, 160, 240];
const JOINT_COLOR: [u8; 3] = [230, 230, 230];
const TIP_COLOR: [u8; 3] = [220, 40, 40];
const CONTACT_COLOR: [u8; 3] = [255, 140, 0];
const FORCE_COLOR: [u8; 3] = [200, 0, 200];
const ACTUATOR_COLOR: [u8; 3] = [0, 170, 100];
const CLEAR_OK_COLOR: [u8; 3] = [30, 170, 60];
const CLEAR_BAD_COLOR: [u8; 3] = [230, 20, 20];
const REGION_COLOR: [u8; 3] = [120, 190, 230];
const DEBRIS_LABEL_COLOR: [u8; 3] = [200, 120, 60];
/// Plain label text (a colour bar's ends).
pub(crate) const LABEL_TEXT_COLOR: [u8; 3] = [230, 230, 230];

/// Forces below this are not drawn (their arrow and label are cleared), mN: at three
/// significant digits the label would show rounding noise of a force that is gone.
pub const SHOWN_FORCE_MIN_MN: f64 = 1e-3;

/// What the legend lists. Re-logged (static) whenever its text changes.
#[derive(Debug, Default, Clone)]
pub(crate) struct Legend {
    /// Material names; class id = index + 1.
    materials: Vec<String>,
    contact_scale_um_per_mn: Option<f64>,
    actuator_scale_um_per_mn: Option<f64>,
    region: Option<Rect>,
    required_margin_um: Option<f64>,
    pub(crate) pressure_full_scale_kpa: Option<f64>,
    /// The field the tip region fills the tissue with.
    pub(crate) field: Option<FieldRange>,
    /// The text last logged.
    logged: Option<String>,
}

impl Legend {
    fn markdown(&self) -> String {
        let mut s = String::from("* **Orientation:** +y of the vessel (and seed) frame up, x to the right, as in the seed's figures; lengths in µm.\n");
        if !self.materials.is_empty() {
            let list: Vec<String> = self.materials.iter().map(|m| format!("{m}: {}", material_color_name(m))).collect();
            s.push_str(&format!("* **Plaque by material:** {}.\n", list.join("; ")));
        }
        if let Some(r) = self.region {
            let [w, h] = r.size_um();
            s.push_str(&format!(
                "* **Tip region:** the light-blue box in the vessel view, {} × {}; scale bar {}.\n",
                fmt_qty(w, "µm"),
                fmt_qty(h, "µm"),
                fmt_qty(scale_bar_um(w, 0.25), "µm")
            ));
        }
        if let Some(c) = self.contact_scale_um_per_mn {
            s.push_str(&format!("* **Contact forces** on the device: magenta arrows, {} per mN; the tip region labels their sum.\n", fmt_qty(c, "µm")));
        }
        if let Some(a) = self.actuator_scale_um_per_mn {
            s.push_str(&format!("* **Cable force** on B: green arrow, {} per mN (hidden below {}).\n", fmt_qty(a, "µm"), fmt_qty(SHOWN_FORCE_MIN_MN, "mN")));
        }
        if let Some(m) = self.required_margin_um {
            s.push_str(&format!("* **Wall clearance:** the closest-point segment to the healthy wall, green at or above the required {}, red below.\n", fmt_qty(m, "µm")));
        }
        if let Some(p) = self.pressure_full_scale_kpa {
            s.push_str(&format!(
                "* **Wall pressure** on the healthy wall (vessel view, bar at the bottom left): the media under each deposit and on the bare wall the device can reach, from blue ({}) through yellow ({}) to red ({}, the wall's strength, and above). Grey: no pressure computed, drawn as {}: the wall the device cannot reach, which is rigid (a contact there shows only as a force arrow), and a window's pinned ends.\n",
                fmt_qty(0.0, "kPa"),
                fmt_qty(0.5 * p, "kPa"),
                fmt_qty(p, "kPa"),
                fmt_qty(0.0, "kPa")
            ));
        }
        if let Some(f) = &self.field {
            let unit = if f.unit.is_empty() { String::new() } else { format!(" {}", f.unit) };
            s.push_str(&format!(
                "* **Tissue (tip region):** filled by its {} from blue ({}{unit}) through yellow to red ({}{unit} and above), bar at the top left; its surface in the material's colour; the open cuts' crack paths in white, the pieces removed so far outlined in faint white.\n",
                f.name,
                super::format::fmt_sig(f.range[0], super::LABEL_DIGITS),
                super::format::fmt_sig(f.range[1], super::LABEL_DIGITS)
            ));
        }
        s.push_str("* **Tip path:** red, growing; the faded red line is the closed-form path of the initial placement.\n");
        s
    }
}

/// The midpoint of the longest side of a polyline: where a link's name goes, away from the
/// joints at its ends (for link 3, M-F-N, the middle of the blade F-N).
fn label_anchor(points: &[[f64; 2]]) -> Option<[f64; 2]> {
    let len = |w: &[[f64; 2]]| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
    let w = points.windows(2).max_by(|a, b| len(a).total_cmp(&len(b)))?;
    Some([0.5 * (w[0][0] + w[1][0]), 0.5 * (w[0][1] + w[1][1])])
}

/// A label's box as the layout sees it, µm: the text hangs below its anchor (as the viewer
/// draws a point's label), `h` tall and about 0.35 `h` per character plus 0.3 `h` of padding
/// wide (measured on the 0.36.3 viewer's default font in the vessel view).
pub fn label_box_um(anchor: [f64; 2], text: &str, h: f64) -> Rect {
    let w = (0.35 * text.chars().count() as f64 + 0.3) * h;
    Rect { min_um: [anchor[0] - 0.5 * w, anchor[1] - h], max_um: [anchor[0] + 0.5 * w, anchor[1]] }
}

/// Whether two label boxes overlap (touching is apart).
pub fn labels_overlap(a: &Rect, b: &Rect) -> bool {
    (0..2).all(|k| a.min_um[k] < b.max_um[k] && b.min_um[k] < a.max_um[k])
}

/// The anchor nearest `preferred` whose label box clears every box in `placed`: tried on rings
/// of half a text height `h` outward, eight directions each, up to six heights away; the
/// preferred anchor when none clears (a crowd no nearby spot can hold).
pub fn place_label(preferred: [f64; 2], text: &str, h: f64, placed: &[Rect]) -> [f64; 2] {
    let clears = |a: [f64; 2]| {
        let b = label_box_um(a, text, h);
        !placed.iter().any(|p| labels_overlap(&b, p))
    };
    if clears(preferred) {
        return preferred;
    }
    for ring in 1..=12 {
        let r = 0.5 * h * f64::from(ring);
        // Below first (the text already hangs that way), then the sides, then above.
        for (dx, dy) in [(0.0, -1.0), (1.0, 0.0), (-1.0, 0.0), (1.0, -1.0), (-1.0, -1.0), (0.0, 1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let a = [preferred[0] + dx * r, preferred[1] + dy * r];
            if clears(a) {
                return a;
            }
        }
    }
    preferred
}

fn thin(points: f32) -> Radius {
    Radius::new_ui_points(points)
}

impl Recorder {
    /// Logs the lumen walls as static line strips, one per wall polyline, µm.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_walls(&mut self, walls_um: &[Vec<[f64; 2]>]) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        let strips: Vec<Vec<[f32; 2]>> = walls_um.iter().map(|w| f32v(w)).collect();
        let all: Vec<[f64; 2]> = walls_um.iter().flatten().copied().collect();
        self.vessel_bounds = Rect::around(&all, 0.0);
        self.log_static(paths::WALLS, &LineStrips2D::new(strips).with_colors([WALL_COLOR]).with_radii([thin(1.5)]))
    }

    /// Logs the deformed tissue of deposit `deposit` (material `material`, e.g. `lipid`, see
    /// [`super::material_color`]) at the current time: the mesh edges as line segments, µm, at
    /// `world/tissue/<deposit>` and, clipped to the tip region, its deformed surface `surface_um`
    /// at `tip_region/tissue/<deposit>` (the region fills the tissue with a field instead).
    /// A new material extends the annotation context at `/` (class id, name, colour) and the
    /// legend.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_tissue(&mut self, deposit: &str, material: &str, segments_um: &[[[f64; 2]; 2]], surface_um: &[[f64; 2]]) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        let class_id = self.material_class(material)?;
        if !self.legend_has_material(material) {
            self.refresh_legend()?;
        }
        let strips = |keep: &dyn Fn(&[[f64; 2]; 2]) -> bool| -> Vec<[[f32; 2]; 2]> { segments_um.iter().filter(|s| keep(s)).map(|s| [f32p(s[0]), f32p(s[1])]).collect() };
        let all = strips(&|_| true);
        self.log(&format!("{}/{deposit}", paths::TISSUE), &LineStrips2D::new(all).with_class_ids([class_id]).with_show_labels(false).with_radii([thin(0.4)]))?;
        if let Some(region) = self.region {
            // The tip region fills the tissue with a field (`log_tissue_field`); the material
            // shows as the surface's colour.
            let pieces: Vec<Vec<[f32; 2]>> = region.clip_polyline(surface_um).iter().map(|p| f32v(p)).collect();
            let entity = format!("{}/tissue/{deposit}", paths::TIP_REGION);
            if pieces.is_empty() {
                self.log(&entity, &Clear::flat())?;
            } else {
                self.log(&entity, &LineStrips2D::new(pieces).with_class_ids([class_id]).with_show_labels(false).with_radii([thin(1.5)]))?;
            }
        }
        Ok(())
    }

    /// Whether the legend already lists `material`.
    fn legend_has_material(&self, material: &str) -> bool {
        self.legend.logged.as_deref().is_some_and(|t| t.contains(&format!("{material}: ")))
    }

    /// The class id of `material`, adding it to the annotation context when new.
    fn material_class(&mut self, material: &str) -> Result<u16, RecordError> {
        if let Some(i) = self.legend.materials.iter().position(|m| m == material) {
            return Ok(i as u16 + 1);
        }
        self.legend.materials.push(material.to_string());
        let classes: Vec<(u16, &str, Rgba32)> = self
            .legend
            .materials
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let [r, g, b] = material_color(m);
                (i as u16 + 1, m.as_str(), Rgba32::from_rgb(r, g, b))
            })
            .collect();
        self.log_static("/", &AnnotationContext::new(classes))?;
        Ok(self.legend.materials.len() as u16)
    }

    /// Sets the tip region (µm, vessel frame): logs its frame (`tip_region/frame`), a scale bar
    /// of a round length about a quarter of its width (`tip_region/scale_bar`) and its outline
    /// in the vessel view (`world/tip_region`), all static; from then on the tissue, mechanism
    /// and contact force are also logged clipped to it under `tip_region/`.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn set_tip_region(&mut self, region: Rect) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        self.region = Some(region);
        self.legend.region = Some(region);
        let [w, h] = region.size_um();
        let c = f32p(region.center_um());
        let half = [0.5 * w as f32, 0.5 * h as f32];
        let frame_color = Color::from_unmultiplied_rgba(REGION_COLOR[0], REGION_COLOR[1], REGION_COLOR[2], 90);
        self.log_static(&format!("{}/frame", paths::TIP_REGION), &Boxes2D::from_centers_and_half_sizes([c], [half]).with_colors([frame_color]).with_radii([thin(1.0)]))?;
        self.log_static(paths::TIP_REGION_OUTLINE, &Boxes2D::from_centers_and_half_sizes([c], [half]).with_colors([REGION_COLOR]).with_radii([thin(1.0)]))?;
        let bar = scale_bar_um(w, 0.25);
        let (x0, y0) = (region.min_um[0] + 0.06 * w, region.min_um[1] + 0.06 * h);
        self.log_static(
            &format!("{}/scale_bar", paths::TIP_REGION),
            &LineStrips2D::new([[f32p([x0, y0]), f32p([x0 + bar, y0])]]).with_colors([JOINT_COLOR]).with_radii([thin(2.0)]).with_labels([fmt_qty(bar, "µm")]),
        )?;
        self.refresh_legend()
    }

    /// Logs the mechanism on frames: `links` as line strips named at the midpoints of their
    /// longest sides (e.g. `("link 3", vec![m, f, n])`) and `joints` as labelled points (M0, M,
    /// F, B, A, A0, N), µm; in the tip region, the parts inside it.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_mechanism(&mut self, joints: &[(&str, [f64; 2])], links: &[(&str, Vec<[f64; 2]>)]) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        self.log_mechanism_now(joints, links)
    }

    pub(crate) fn log_mechanism_now(&mut self, joints: &[(&str, [f64; 2])], links: &[(&str, Vec<[f64; 2]>)]) -> Result<(), RecordError> {
        let strips: Vec<Vec<[f32; 2]>> = links.iter().map(|(_, p)| f32v(p)).collect();
        self.log(paths::LINKS, &LineStrips2D::new(strips).with_colors([LINK_COLOR]).with_radii([thin(2.5)]))?;
        let mut named: Vec<([f64; 2], &str)> = links.iter().filter_map(|(n, p)| label_anchor(p).map(|a| (a, *n))).collect();
        // The vessel view's labels, laid out: the joints' stay on their joints, the debris'
        // where it was placed; each link name moves to the nearest spot that clears them.
        if let Some(h) = self.label_text_height_um() {
            let mut placed: Vec<Rect> = joints.iter().map(|(n, p)| label_box_um(*p, n, h)).collect();
            // The debris stays where it broke free while the mechanism moves on: its labels are
            // laid out again at every frame, right after the joints'.
            self.log_debris_labels(h, &mut placed)?;
            for (anchor, name) in &mut named {
                *anchor = place_label(*anchor, name, h, &placed);
                placed.push(label_box_um(*anchor, name, h));
            }
            self.frame_label_boxes = placed;
        }
        self.log_labels(paths::LINK_LABELS, &named, LINK_LABEL_COLOR)?;
        let points: Vec<[f32; 2]> = joints.iter().map(|(_, p)| f32p(*p)).collect();
        self.log(paths::JOINTS, &Points2D::new(points).with_labels(joints.iter().map(|(n, _)| *n)).with_colors([JOINT_COLOR]).with_radii([thin(3.0)]).with_show_labels(true))?;
        if let Some(region) = self.region {
            self.log_region_mechanism(&region, joints, links)?;
        }
        Ok(())
    }

    /// Labels at invisible anchor points (a label hangs just below its point); cleared when empty.
    fn log_labels(&self, entity: &str, labels: &[([f64; 2], &str)], color: [u8; 3]) -> Result<(), RecordError> {
        if labels.is_empty() {
            return self.log(entity, &Clear::flat());
        }
        let anchors: Vec<[f32; 2]> = labels.iter().map(|(a, _)| f32p(*a)).collect();
        self.log(entity, &Points2D::new(anchors).with_labels(labels.iter().map(|(_, t)| *t)).with_colors([color]).with_radii([thin(0.1)]).with_show_labels(true))
    }

    fn log_region_mechanism(&self, region: &Rect, joints: &[(&str, [f64; 2])], links: &[(&str, Vec<[f64; 2]>)]) -> Result<(), RecordError> {
        let root = paths::TIP_REGION;
        let mut strips: Vec<Vec<[f32; 2]>> = Vec::new();
        let mut names: Vec<([f64; 2], &str)> = Vec::new();
        for (name, points) in links {
            let pieces = region.clip_polyline(points);
            let longest = pieces.iter().filter_map(|p| label_anchor(p).map(|a| (a, p))).max_by(|a, b| path_len(a.1).total_cmp(&path_len(b.1)));
            if let Some((anchor, _)) = longest {
                names.push((anchor, *name));
            }
            strips.extend(pieces.iter().map(|p| f32v(p)));
        }
        let links_entity = format!("{root}/mechanism/links");
        if strips.is_empty() {
            self.log(&links_entity, &Clear::flat())?;
        } else {
            self.log(&links_entity, &LineStrips2D::new(strips).with_colors([LINK_COLOR]).with_radii([thin(4.0)]))?;
        }
        self.log_labels(&format!("{root}/mechanism/labels"), &names, LINK_LABEL_COLOR)?;
        let inside: Vec<([f64; 2], &str)> = joints.iter().filter(|(_, p)| region.contains(*p)).map(|(n, p)| (*p, *n)).collect();
        self.log_labels(&format!("{root}/mechanism/joints"), &inside, JOINT_COLOR)
    }

    /// Logs the actuator (cable) force on frames as an arrow at `at_um` (joint B): vector =
    /// `force_mn` × `scale_um_per_mn`, and its label `F_m = … mN` beyond the arrow's head
    /// (`world/mechanism/actuator/label`). A force below [`SHOWN_FORCE_MIN_MN`] clears both.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_actuator_force(&mut self, at_um: [f64; 2], force_mn: [f64; 2], scale_um_per_mn: f64) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        if self.legend.actuator_scale_um_per_mn != Some(scale_um_per_mn) {
            self.legend.actuator_scale_um_per_mn = Some(scale_um_per_mn);
            self.refresh_legend()?;
        }
        let magnitude = force_mn[0].hypot(force_mn[1]);
        if !(magnitude >= SHOWN_FORCE_MIN_MN) {
            return self.log(paths::ACTUATOR, &Clear::recursive());
        }
        let v = [force_mn[0] * scale_um_per_mn, force_mn[1] * scale_um_per_mn];
        self.log(paths::ACTUATOR, &Arrows2D::from_vectors([f32p(v)]).with_origins([f32p(at_um)]).with_colors([ACTUATOR_COLOR]).with_radii([thin(1.5)]))?;
        // The label hangs below the arrow's head, or farther along the arrow for a short one,
        // so it never sits on the label of the joint it starts from.
        let reach = (magnitude * scale_um_per_mn).max(self.label_offset_um());
        let mut anchor = [at_um[0] + force_mn[0] / magnitude * reach, at_um[1] + force_mn[1] / magnitude * reach];
        let label = format!("F_m = {}", fmt_qty(magnitude, "mN"));
        if let Some(h) = self.label_text_height_um() {
            anchor = place_label(anchor, &label, h, &self.frame_label_boxes);
            self.frame_label_boxes.push(label_box_um(anchor, &label, h));
        }
        self.log_labels(paths::ACTUATOR_LABEL, &[(anchor, &label)], ACTUATOR_COLOR)
    }

    /// How far a label must sit from a point to clear that point's own label, µm: 6 % of the
    /// vessel's smaller side (a joint label is about 5 % of the whole-vessel view tall), 100 µm
    /// before the walls are known.
    fn label_offset_um(&self) -> f64 {
        self.label_text_height_um().unwrap_or(100.0)
    }

    /// The height of a label's text in the vessel view, µm, as the label layout takes it: 6 % of
    /// the vessel's smaller side (the view fits the vessel, and a label is about 5 % of it);
    /// `None` before the walls are known (no layout then).
    pub fn label_text_height_um(&self) -> Option<f64> {
        self.vessel_bounds.map(|v| 0.06 * v.size_um()[0].min(v.size_um()[1]))
    }

    /// Logs pieces that broke free at the current time, frame or not: points at `at_um` (where
    /// they broke free) in `world/debris`, and their labels (`debris 8.21 µm`) at
    /// `world/debris/labels`, laid out clear of the vessel view's labels of the last frame and
    /// again at every frame (until the next pieces replace them).
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_debris(&mut self, at_um: &[[f64; 2]], labels: &[String]) -> Result<(), RecordError> {
        if !self.is_enabled() || at_um.is_empty() {
            return Ok(());
        }
        let color = Color::from_rgb(120, 60, 20);
        self.log(
            paths::DEBRIS,
            &Points2D::new(at_um.iter().copied().map(f32p)).with_labels(labels.iter().cloned()).with_colors([color]).with_radii([thin(5.0)]).with_show_labels(false),
        )?;
        self.debris = at_um.iter().copied().zip(labels.iter().cloned()).collect();
        match self.label_text_height_um() {
            Some(h) => {
                // The last frame's boxes without the debris' own.
                let mut placed: Vec<Rect> = std::mem::take(&mut self.frame_label_boxes).into_iter().skip(self.frame_debris_boxes).collect();
                let result = self.log_debris_labels(h, &mut placed);
                self.frame_label_boxes = placed;
                result
            }
            None => {
                let named: Vec<([f64; 2], &str)> = self.debris.iter().map(|(a, l)| (*a, l.as_str())).collect();
                self.log_labels(paths::DEBRIS_LABELS, &named, DEBRIS_LABEL_COLOR)
            }
        }
    }

    /// Lays the debris labels out against `placed` (text height `h`), logs them, and puts their
    /// boxes at the front of `placed` (their count in `frame_debris_boxes`).
    fn log_debris_labels(&mut self, h: f64, placed: &mut Vec<Rect>) -> Result<(), RecordError> {
        self.frame_debris_boxes = 0;
        if self.debris.is_empty() {
            return Ok(());
        }
        let mut named: Vec<([f64; 2], &str)> = Vec::with_capacity(self.debris.len());
        let mut boxes = Vec::with_capacity(self.debris.len());
        for (at, label) in &self.debris {
            let mut all = placed.clone();
            all.extend(boxes.iter().copied());
            let a = place_label(*at, label, h, &all);
            boxes.push(label_box_um(a, label, h));
            named.push((a, label.as_str()));
        }
        self.log_labels(paths::DEBRIS_LABELS, &named, DEBRIS_LABEL_COLOR)?;
        self.frame_debris_boxes = boxes.len();
        boxes.append(placed);
        *placed = boxes;
        Ok(())
    }

    /// Appends a tip position (µm) to the growing tip path. The point is always kept and the
    /// tip coordinates are buffered as [`paths::TIP_X_UM`] / [`paths::TIP_Y_UM`] (one row per
    /// call); the strip `world/tip/path/s<NNNN>` is sent on frames and whenever a segment of
    /// [`super::TIP_SEGMENT_POINTS`] points completes.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn push_tip(&mut self, tip_um: [f64; 2]) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        self.log_scalar(paths::TIP_X_UM, tip_um[0]);
        self.log_scalar(paths::TIP_Y_UM, tip_um[1]);
        let frame = self.frame;
        self.push_tip_point(tip_um, frame)
    }

    pub(crate) fn push_tip_point(&mut self, tip_um: [f64; 2], send: bool) -> Result<(), RecordError> {
        self.tip.segment.push(f32p(tip_um));
        self.tip.unsent = true;
        let full = self.tip.segment.len() >= super::TIP_SEGMENT_POINTS;
        if send || full {
            self.send_tip_segment()?;
        }
        if full {
            let last = self.tip.segment[self.tip.segment.len() - 1];
            self.tip.index += 1;
            self.tip.segment.clear();
            self.tip.segment.push(last);
        }
        Ok(())
    }

    pub(super) fn send_tip_segment(&mut self) -> Result<(), RecordError> {
        let entity = format!("{}/s{:04}", paths::TIP_PATH, self.tip.index);
        self.log(&entity, &LineStrips2D::new([self.tip.segment.as_slice()]).with_colors([TIP_COLOR]).with_radii([thin(1.5)]))?;
        self.tip.unsent = false;
        Ok(())
    }

    /// Logs the analytic tip path as a static, faded ghost strip, µm (the legend names it).
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_analytic_tip_path(&self, points_um: &[[f64; 2]]) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        self.log_static(paths::ANALYTIC_TIP_PATH, &LineStrips2D::new([f32v(points_um)]).with_colors([Color::from_unmultiplied_rgba(220, 40, 40, 70)]).with_radii([thin(3.0)]))
    }

    /// Logs contact points (µm) and, at each, the force on the device (mN) as an arrow of length
    /// |F| × `scale_um_per_mn`, on frames; in the tip region, the sum of the forces as one label
    /// (`F_tip = … mN`, the count of contacts) placed beside the contacts on the side the force
    /// points to. An empty set clears the contacts and that label. The scale is written to
    /// [`paths::FORCE_ARROW_SCALE`] whenever it changes.
    ///
    /// # Errors
    /// Different numbers of points and forces, or the stream rejects the data.
    pub fn log_contacts(&mut self, points_um: &[[f64; 2]], forces_mn: &[[f64; 2]], scale_um_per_mn: f64) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        if points_um.len() != forces_mn.len() {
            return Err(RecordError::LengthMismatch { entity: paths::CONTACT_FORCES.into(), timeline: "-".into(), values: forces_mn.len(), times: points_um.len() });
        }
        if self.force_scale_um_per_mn != Some(scale_um_per_mn) {
            self.force_scale_um_per_mn = Some(scale_um_per_mn);
            let s = fmt_sig(scale_um_per_mn, 3);
            let text = format!("Contact force arrows: {s} µm of arrow per mN of force (1 mN ↦ {s} µm).");
            self.log(paths::FORCE_ARROW_SCALE, &TextDocument::new(text))?;
            self.legend.contact_scale_um_per_mn = Some(scale_um_per_mn);
            self.refresh_legend()?;
        }
        if points_um.is_empty() {
            self.log_tip_force(None)?;
            return self.log(paths::CONTACTS, &Clear::recursive());
        }
        let origins = f32v(points_um);
        self.log(paths::CONTACTS, &Points2D::new(origins.iter().copied()).with_colors([CONTACT_COLOR]).with_radii([thin(3.0)]))?;
        let vectors: Vec<[f32; 2]> = forces_mn.iter().map(|f| f32p([f[0] * scale_um_per_mn, f[1] * scale_um_per_mn])).collect();
        self.log(paths::CONTACT_FORCES, &Arrows2D::from_vectors(vectors).with_origins(origins).with_colors([FORCE_COLOR]).with_radii([thin(1.0)]))?;
        self.log_tip_force(Some((points_um, forces_mn)))
    }

    fn log_tip_force(&self, contacts: Option<(&[[f64; 2]], &[[f64; 2]])>) -> Result<(), RecordError> {
        let Some(region) = self.region else {
            return Ok(());
        };
        let Some((points, forces)) = contacts else {
            return self.log(paths::TIP_FORCE, &Clear::flat());
        };
        let n = points.len() as f64;
        let centroid = [points.iter().map(|p| p[0]).sum::<f64>() / n, points.iter().map(|p| p[1]).sum::<f64>() / n];
        let sum = [forces.iter().map(|f| f[0]).sum::<f64>(), forces.iter().map(|f| f[1]).sum::<f64>()];
        let magnitude = sum[0].hypot(sum[1]);
        if !(magnitude >= SHOWN_FORCE_MIN_MN) {
            return self.log(paths::TIP_FORCE, &Clear::flat());
        }
        // Beside the contacts, on the side the summed force points to (into the lumen for a
        // plaque pushing back), far enough not to sit on the tip's own label.
        let dir = if magnitude > 0.0 { [sum[0] / magnitude, sum[1] / magnitude] } else { [0.0, -1.0] };
        let offset = 0.12 * region.size_um()[1].min(region.size_um()[0]);
        let anchor = [centroid[0] + dir[0] * offset, centroid[1] + dir[1] * offset];
        let contacts = if points.len() == 1 { "1 contact".to_string() } else { format!("{} contacts", points.len()) };
        let label = format!("F_tip = {} ({contacts})", fmt_qty(magnitude, "mN"));
        self.log(paths::TIP_FORCE, &Points2D::new([f32p(anchor)]).with_labels([label]).with_colors([FORCE_COLOR]).with_radii([thin(0.1)]).with_show_labels(true))
    }

    /// Logs the closest-point segment of the wall clearance from `a_um` (device) to `b_um`
    /// (wall) on frames, green when its length is at least `required_margin_um` and red below,
    /// and its label in the same colour (`wall clearance 188 µm ≥ 20.0 µm`) at the top centre of
    /// the walls logged by [`Recorder::log_walls`] (a label that long would cover the device
    /// or leave the vessel anywhere near the segment; without walls, at the segment's middle).
    /// The scalar [`paths::CLEARANCE_UM`] is not logged here.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_clearance_segment(&mut self, a_um: [f64; 2], b_um: [f64; 2], required_margin_um: f64) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        if self.legend.required_margin_um != Some(required_margin_um) {
            self.legend.required_margin_um = Some(required_margin_um);
            self.refresh_legend()?;
        }
        let d = (b_um[0] - a_um[0]).hypot(b_um[1] - a_um[1]);
        let ok = d >= required_margin_um;
        let color = if ok { CLEAR_OK_COLOR } else { CLEAR_BAD_COLOR };
        self.log(paths::CLEARANCE, &LineStrips2D::new([[f32p(a_um), f32p(b_um)]]).with_colors([color]).with_radii([thin(1.5)]))?;
        let label = format!("wall clearance {} {} {}", fmt_qty(d, "µm"), if ok { "≥" } else { "<" }, fmt_qty(required_margin_um, "µm"));
        let anchor = match self.vessel_bounds {
            Some(v) => [v.center_um()[0], v.max_um[1] - 0.02 * v.size_um()[1]],
            None => [0.5 * (a_um[0] + b_um[0]), 0.5 * (a_um[1] + b_um[1])],
        };
        self.log_labels(paths::CLEARANCE_LABEL, &[(anchor, &label)], color)
    }

    /// Clears the clearance segment and its label on frames (no wall in reach).
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn clear_clearance_segment(&self) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        self.log(paths::CLEARANCE, &Clear::flat())?;
        self.log(paths::CLEARANCE_LABEL, &Clear::flat())
    }

    /// Re-logs the legend (static) when its text changed.
    pub(crate) fn refresh_legend(&mut self) -> Result<(), RecordError> {
        let text = self.legend.markdown();
        if self.legend.logged.as_deref() == Some(text.as_str()) {
            return Ok(());
        }
        self.log_static(paths::LEGEND, &TextDocument::from_markdown(text.clone()))?;
        self.legend.logged = Some(text);
        Ok(())
    }
}

fn path_len(points: &[[f64; 2]]) -> f64 {
    points.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_link_is_named_in_the_middle_of_its_longest_side() {
        // M-F-N with F-N the longer side: the label goes to the blade's midpoint.
        let mfn = [[0.0, 0.0], [3.0, 4.0], [9.0, 12.0]];
        assert_eq!(label_anchor(&mfn), Some([6.0, 8.0]));
        assert_eq!(label_anchor(&[[1.0, 1.0]]), None);
    }

    #[test]
    fn the_legend_lists_what_was_logged_with_formatted_numbers() {
        let mut l = Legend { materials: vec!["fibrous".into()], contact_scale_um_per_mn: Some(50.0), required_margin_um: Some(20.0), ..Legend::default() };
        l.region = Rect::around(&[[0.0, 0.0]], 42.5);
        let md = l.markdown();
        assert!(md.contains("fibrous: salmon"), "{md}");
        assert!(md.contains("85.0 µm × 85.0 µm") && md.contains("scale bar 20.0 µm"), "{md}");
        assert!(md.contains("50.0 µm per mN") && md.contains("required 20.0 µm"), "{md}");
        assert!(!md.contains("Wall pressure") && !md.contains("Tissue"), "only what was logged: {md}");
    }

    #[test]
    fn the_legend_states_the_ranges_of_the_wall_pressure_and_the_tissue_field_with_their_units() {
        let field = FieldRange { name: "max principal stretch λ₁".into(), symbol: "λ₁".into(), range: [1.0, 1.5], unit: String::new() };
        let l = Legend { pressure_full_scale_kpa: Some(450.0), field: Some(field), ..Legend::default() };
        let md = l.markdown();
        assert!(md.contains("blue (0 kPa)") && md.contains("yellow (225 kPa)") && md.contains("red (450 kPa, the wall's strength"), "{md}");
        assert!(md.contains("Grey: no pressure computed, drawn as 0 kPa: the wall the device cannot reach"), "{md}");
        assert!(md.contains("max principal stretch λ₁ from blue (1.00) through yellow to red (1.50 and above)"), "{md}");
    }

    #[test]
    fn a_label_moves_to_the_nearest_spot_clear_of_the_others() {
        // A label on a joint's: moved one ring (half a text height) down, where it clears.
        let h = 10.0;
        let joint = label_box_um([0.0, 0.0], "F", h);
        let a = place_label([0.0, 0.0], "link 4", h, &[joint]);
        assert!(!labels_overlap(&label_box_um(a, "link 4", h), &joint), "{a:?}");
        assert!((a[0] - 0.0).abs() + (a[1] + 10.0).abs() < 1e-12, "one text height below, the first ring that clears: {a:?}");
        // Boxes that only touch are apart; a clear spot is kept.
        assert!(!labels_overlap(&label_box_um([0.0, 0.0], "F", h), &label_box_um([0.0, -10.0], "F", h)));
        assert_eq!(place_label([100.0, 0.0], "B", h, &[joint]), [100.0, 0.0]);
    }
}
