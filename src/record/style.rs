//! Colours: plaque by material (an annotation context names each class, a text legend lists
//! them), and a colour ramp for the healthy wall's contact pressure.

/// Colour of a plaque material, by the name the scene gives it (`lipid`, `fibrous`,
/// `calcified`, `custom`; anything else gets the generic plaque colour). Chosen to stay apart on
/// the viewer's dark background: lipid a pale yellow, fibrous a salmon, calcified a bluish white.
pub fn material_color(material: &str) -> [u8; 3] {
    match material {
        "lipid" => [235, 205, 90],
        "fibrous" => [230, 130, 110],
        "calcified" => [205, 220, 245],
        "custom" => [175, 120, 220],
        _ => [225, 185, 70],
    }
}

/// The colour's name in the legend.
pub fn material_color_name(material: &str) -> &'static str {
    match material {
        "lipid" => "pale yellow",
        "fibrous" => "salmon",
        "calcified" => "bluish white",
        "custom" => "violet",
        _ => "amber",
    }
}

/// The pressure ramp's colour at `pressure_kpa` on a scale of 0 to `full_scale_kpa`: blue at 0,
/// through yellow at half scale, to red at full scale and above (linear in sRGB between the
/// three stops). A non-finite or negative pressure maps to blue, a non-positive full scale to red.
///
/// ```
/// use microlancet::record::pressure_color;
/// assert_eq!(pressure_color(0.0, 10.0), [40, 90, 230]);
/// assert_eq!(pressure_color(5.0, 10.0), [240, 210, 40]);
/// assert_eq!(pressure_color(20.0, 10.0), [225, 30, 30]);
/// ```
pub fn pressure_color(pressure_kpa: f64, full_scale_kpa: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 3] = [[40.0, 90.0, 230.0], [240.0, 210.0, 40.0], [225.0, 30.0, 30.0]];
    let t = if !(full_scale_kpa > 0.0) {
        1.0
    } else if pressure_kpa.is_finite() {
        (pressure_kpa / full_scale_kpa).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (lo, hi, f) = if t <= 0.5 { (STOPS[0], STOPS[1], 2.0 * t) } else { (STOPS[1], STOPS[2], 2.0 * t - 1.0) };
    let mix = |k: usize| (lo[k] + (hi[k] - lo[k]) * f).round().clamp(0.0, 255.0) as u8;
    [mix(0), mix(1), mix(2)]
}

/// The same ramp over `lo` (blue) to `hi` (red and above) for any field (a stretch from 1).
pub fn ramp_color(value: f64, lo: f64, hi: f64) -> [u8; 3] {
    pressure_color(value - lo, hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_is_monotone_in_red_between_its_stops() {
        // Red rises from 40 to 240 over the first half: at a quarter it is the midpoint, 140.
        assert_eq!(pressure_color(2.5, 10.0)[0], 140);
        assert_eq!(pressure_color(f64::NAN, 10.0), pressure_color(0.0, 10.0));
        assert_eq!(pressure_color(1.0, 0.0), pressure_color(10.0, 10.0));
    }

    #[test]
    fn materials_have_distinct_colours() {
        let names = ["lipid", "fibrous", "calcified", "custom", "plaque"];
        for (i, a) in names.iter().enumerate() {
            for b in &names[i + 1..] {
                assert_ne!(material_color(a), material_color(b), "{a} and {b}");
            }
        }
    }
}
