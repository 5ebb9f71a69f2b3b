//! x–y figures whose x is not time (the seed's Figure 12, k against F_m, and Figure 13, energy
//! against |Δu|): Rerun 0.36 has no x–y plot and a time-series view shows only the active
//! timeline, so the figure is drawn as static line strips in plot coordinates, with a frame,
//! grid, tick labels, axis titles and a legend, in a 2D view of its own.
//!
//! Plot coordinates: the frame spans [0, [`PLOT_WIDTH`]] × [0, [`PLOT_HEIGHT`]] (+y up under the
//! recording's flip), each axis mapped linearly from its data range rounded out to ticks.

use rerun::{Color, LineStrips2D, Points2D, Radius};

use super::{RecordError, Recorder, Rect};

/// Width of the plot frame, plot units.
pub const PLOT_WIDTH: f64 = 600.0;
/// Height of the plot frame, plot units.
pub const PLOT_HEIGHT: f64 = 400.0;

const FRAME_COLOR: [u8; 3] = [150, 150, 150];
const TEXT_COLOR: [u8; 3] = [200, 200, 200];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A line through the points in order.
    Line,
    /// A marker at each point.
    Markers,
}

/// One series of an x–y figure, in data units.
#[derive(Debug, Clone)]
pub struct XySeries {
    /// Legend entry (empty: not in the legend, e.g. markers that share a line's colour).
    pub name: String,
    /// Colour.
    pub color: [u8; 3],
    /// Points (x, y) in the axes' units.
    pub points: Vec<[f64; 2]>,
    /// Line or markers.
    pub style: SeriesStyle,
}

/// An x–y figure: axis titles with units and the series.
#[derive(Debug, Clone)]
pub struct XyPlot {
    /// x-axis title with its unit, e.g. `"F_m [mN]"`.
    pub x_title: String,
    /// y-axis title with its unit.
    pub y_title: String,
    /// The series.
    pub series: Vec<XySeries>,
}

/// One axis: its range (rounded out to ticks), the ticks, and the power of ten the tick labels
/// are divided by (0 when the values print plainly).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Lowest value, at the frame's start.
    pub lo: f64,
    /// Highest value, at the frame's end.
    pub hi: f64,
    /// Tick values from `lo` to `hi`.
    pub ticks: Vec<f64>,
    /// The tick step.
    pub step: f64,
    /// Tick labels show value / 10^exponent.
    pub exponent: i32,
}

/// A round step (1, 2 or 5 × 10ⁿ) near `raw`.
fn nice_step(raw: f64) -> f64 {
    let decade = 10f64.powf(raw.log10().floor());
    let m = raw / decade;
    let f = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    f * decade
}

impl Axis {
    /// The axis of `values` with about `target` intervals: the range rounded out to multiples of
    /// a 1-2-5 step. A single value (or equal values) gets a range of ±10 % around it (±1 at 0);
    /// `None` when no value is finite.
    ///
    /// ```
    /// use microlancet::record::Axis;
    /// let a = Axis::of(&[0.0, 20.0], 4).unwrap();
    /// assert_eq!((a.lo, a.hi, a.step), (0.0, 20.0, 5.0));
    /// assert_eq!(a.ticks, vec![0.0, 5.0, 10.0, 15.0, 20.0]);
    /// ```
    pub fn of(values: &[f64], target: usize) -> Option<Axis> {
        let finite = values.iter().copied().filter(|v| v.is_finite());
        let (mut lo, mut hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        if lo > hi {
            return None;
        }
        if lo == hi {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo, hi) = (lo - d, hi + d);
        }
        let step = nice_step((hi - lo) / target.max(1) as f64);
        // Tolerant rounding out: a value a hair past a tick (from the division) stays on it.
        let (first, last) = ((lo / step + 1e-9).floor() as i64, (hi / step - 1e-9).ceil() as i64);
        let ticks: Vec<f64> = (first..=last).map(|i| i as f64 * step).collect();
        let biggest = ticks.iter().fold(0.0f64, |m, t| m.max(t.abs()));
        let e = biggest.log10().floor() as i32;
        let exponent = if (-2..5).contains(&e) { 0 } else { e };
        Some(Axis { lo: first as f64 * step, hi: last as f64 * step, ticks, step, exponent })
    }

    /// Position of `v` along a frame of length `len` (0 at `lo`, `len` at `hi`).
    pub fn map(&self, v: f64, len: f64) -> f64 {
        (v - self.lo) / (self.hi - self.lo) * len
    }

    /// A tick's label: the value over 10^exponent with as many decimals as the step needs.
    pub fn label(&self, tick: f64) -> String {
        let scale = 10f64.powi(self.exponent);
        let step = self.step / scale;
        let decimals = (-(step.log10().floor()) as i32).max(0) as usize;
        let v = tick / scale;
        // "-0" reads oddly on an axis.
        let v = if v.abs() < 0.5 * step { 0.0 } else { v };
        format!("{v:.decimals$}")
    }

    /// The title with the power of ten the labels are divided by, e.g. `"k [N·m/rad] (×1e-7)"`.
    pub fn title(&self, title: &str) -> String {
        if self.exponent == 0 {
            title.to_string()
        } else {
            format!("{title} (×1e{})", self.exponent)
        }
    }
}

fn f32p(p: [f64; 2]) -> [f32; 2] {
    [p[0] as f32, p[1] as f32]
}

impl Recorder {
    /// Logs `plot` as static entities under `root` (e.g. `figures/fig12`): `frame` (the box and
    /// tick marks), `frame/grid`, `ticks/{x,y}<k>` and `titles/{x,y}` (labels), `series/<k>` and
    /// `legend/<k>`. Series
    /// points that are not finite are left out. Nothing is logged when no series has a finite
    /// point.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_xy_plot(&self, root: &str, plot: &XyPlot) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        let pts = |k: usize| plot.series.iter().flat_map(|s| s.points.iter().map(move |p| p[k])).collect::<Vec<f64>>();
        let (Some(x), Some(y)) = (Axis::of(&pts(0), 5), Axis::of(&pts(1), 5)) else {
            return Ok(());
        };
        let to_plot = |p: [f64; 2]| [x.map(p[0], PLOT_WIDTH), y.map(p[1], PLOT_HEIGHT)];
        self.log_frame(root, &x, &y)?;
        self.log_titles(root, plot, &x, &y)?;
        for (k, s) in plot.series.iter().enumerate() {
            let points: Vec<[f32; 2]> = s.points.iter().filter(|p| p[0].is_finite() && p[1].is_finite()).map(|&p| f32p(to_plot(p))).collect();
            let entity = format!("{root}/series/{k}");
            match s.style {
                SeriesStyle::Line => self.log_static(&entity, &LineStrips2D::new([points]).with_colors([s.color]).with_radii([Radius::new_ui_points(1.5)]))?,
                SeriesStyle::Markers => self.log_static(&entity, &Points2D::new(points).with_colors([s.color]).with_radii([Radius::new_ui_points(4.0)]))?,
            }
        }
        // Legend: one entry per named series, a coloured dot with the name hanging below it,
        // in a column under the x-axis title (labels are centred on their point, so inside the
        // frame they would cover the data and the tick labels).
        let named: Vec<&XySeries> = plot.series.iter().filter(|s| !s.name.is_empty()).collect();
        for (k, s) in named.iter().enumerate() {
            let anchor = [0.5 * PLOT_WIDTH, -PLOT_HEIGHT * (0.3 + 0.1 * k as f64)];
            self.log_static_label(&format!("{root}/legend/{k}"), anchor, &s.name, s.color, 3.0)?;
        }
        // A view fits its entities' points, not the label text hanging below or beside them:
        // an invisible box makes room for the tick labels, the titles and the last legend line.
        let bottom = -PLOT_HEIGHT * (0.3 + 0.1 * named.len().max(1) as f64 + 0.02);
        let room = Rect { min_um: [-0.17 * PLOT_WIDTH, bottom], max_um: [1.05 * PLOT_WIDTH, 1.2 * PLOT_HEIGHT] };
        self.log_static(
            &format!("{root}/extent"),
            &rerun::Boxes2D::from_centers_and_half_sizes([f32p(room.center_um())], [f32p([0.5 * room.size_um()[0], 0.5 * room.size_um()[1]])]).with_colors([Color::TRANSPARENT]),
        )
    }

    /// One label as its own single-point entity. The viewer fits a 2D view to a *robust* box of
    /// each entity's points, which for points spread around a figure (its tick labels, say)
    /// reaches well beyond them and shrinks the figure in its view; one point per entity keeps
    /// that box on the point.
    pub(crate) fn log_static_label(&self, entity: &str, anchor: [f64; 2], text: &str, color: [u8; 3], radius_ui: f32) -> Result<(), RecordError> {
        self.log_static(entity, &Points2D::new([f32p(anchor)]).with_labels([text]).with_colors([color]).with_radii([Radius::new_ui_points(radius_ui)]).with_show_labels(true))
    }

    /// A faint static box around `points_um` grown by `margin` of its larger side, so that a
    /// view of it, which fits what it shows, keeps that margin around moving or thick content.
    pub(crate) fn log_extent(&self, entity: &str, points_um: &[[f64; 2]], margin: f64) -> Result<(), RecordError> {
        let Some(tight) = super::Rect::around(points_um, 0.0) else {
            return Ok(());
        };
        let grow = margin * tight.size_um()[0].max(tight.size_um()[1]);
        let half = [(0.5 * tight.size_um()[0] + grow) as f32, (0.5 * tight.size_um()[1] + grow) as f32];
        self.log_static(
            entity,
            &rerun::Boxes2D::from_centers_and_half_sizes([f32p(tight.center_um())], [half])
                .with_colors([Color::from_unmultiplied_rgba(150, 150, 150, 40)])
                .with_radii([Radius::new_ui_points(0.5)]),
        )
    }

    fn log_frame(&self, root: &str, x: &Axis, y: &Axis) -> Result<(), RecordError> {
        let (w, h) = (PLOT_WIDTH, PLOT_HEIGHT);
        let frame: Vec<[f32; 2]> = [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h], [0.0, 0.0]].into_iter().map(f32p).collect();
        let tick = 0.015 * h;
        let mut marks: Vec<Vec<[f32; 2]>> = vec![frame];
        let mut grid: Vec<Vec<[f32; 2]>> = Vec::new();
        for &t in &x.ticks {
            let u = x.map(t, w);
            marks.push(vec![f32p([u, 0.0]), f32p([u, -tick])]);
            grid.push(vec![f32p([u, 0.0]), f32p([u, h])]);
        }
        for &t in &y.ticks {
            let v = y.map(t, h);
            marks.push(vec![f32p([0.0, v]), f32p([-tick, v])]);
            grid.push(vec![f32p([0.0, v]), f32p([w, v])]);
        }
        self.log_static(&format!("{root}/frame"), &LineStrips2D::new(marks).with_colors([FRAME_COLOR]).with_radii([Radius::new_ui_points(1.0)]))?;
        self.log_static(
            &format!("{root}/frame/grid"),
            &LineStrips2D::new(grid).with_colors([Color::from_unmultiplied_rgba(150, 150, 150, 50)]).with_radii([Radius::new_ui_points(0.5)]),
        )?;
        // Tick labels sit below the point they belong to, so the x labels hang under the axis
        // and the y labels are centred on their tick from a little higher up.
        for (k, &t) in x.ticks.iter().enumerate() {
            self.log_static_label(&format!("{root}/ticks/x{k}"), [x.map(t, w), -0.03 * h], &x.label(t), TEXT_COLOR, 0.1)?;
        }
        for (k, &t) in y.ticks.iter().enumerate() {
            self.log_static_label(&format!("{root}/ticks/y{k}"), [-0.07 * w, y.map(t, h) + 0.025 * h], &y.label(t), TEXT_COLOR, 0.1)?;
        }
        Ok(())
    }

    fn log_titles(&self, root: &str, plot: &XyPlot, x: &Axis, y: &Axis) -> Result<(), RecordError> {
        self.log_static_label(&format!("{root}/titles/x"), [0.5 * PLOT_WIDTH, -0.12 * PLOT_HEIGHT], &x.title(&plot.x_title), TEXT_COLOR, 0.1)?;
        self.log_static_label(&format!("{root}/titles/y"), [0.0, 1.12 * PLOT_HEIGHT], &y.title(&plot.y_title), TEXT_COLOR, 0.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_data() {
        // Figure 13's energy: 0 … 66.27 nJ in steps of 10 (66.27 / 5 = 13.3 rounds to 10).
        let a = Axis::of(&[0.0, 66.27], 5).unwrap();
        assert_eq!((a.lo, a.hi, a.step, a.exponent), (0.0, 70.0, 10.0, 0));
        assert_eq!(a.ticks.len(), 8);
        // Figure 12's stiffness, 5.1e-7 … 5.65e-7 N·m/rad: steps of 1e-8, labels in units of 1e-7.
        let k = Axis::of(&[5.137e-7, 5.65e-7], 5).unwrap();
        assert_eq!(k.exponent, -7);
        assert!((k.step - 1e-8).abs() < 1e-20 && (k.lo - 5.1e-7).abs() < 1e-18 && (k.hi - 5.7e-7).abs() < 1e-18, "{k:?}");
        assert_eq!(k.label(k.ticks[0]), "5.1");
        assert_eq!(k.title("k [N·m/rad]"), "k [N·m/rad] (×1e-7)");
        // One value: ±10 %.
        let one = Axis::of(&[2.0], 4).unwrap();
        assert!(one.lo <= 1.8 && one.hi >= 2.2);
        assert!(Axis::of(&[f64::NAN], 4).is_none());
    }

    #[test]
    fn the_map_sends_the_range_onto_the_frame() {
        let a = Axis::of(&[-3.0, 7.0], 5).unwrap();
        assert_eq!((a.lo, a.hi), (-4.0, 8.0));
        assert_eq!(a.map(-4.0, 600.0), 0.0);
        assert_eq!(a.map(8.0, 600.0), 600.0);
        assert_eq!(a.map(2.0, 600.0), 300.0);
        assert_eq!(a.label(0.0), "0");
        assert_eq!(a.label(-2.0), "-2");
    }
}
