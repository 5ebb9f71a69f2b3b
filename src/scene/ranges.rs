//! Plausible ranges of the scene's physical quantities, checked at load: each comes from the
//! anatomy or the device, so a value outside is a typo or a unit slip, never a design. Counts
//! have upper bounds so that no input runs for hours by accident.

use crate::input::Plausible;

/// Lumen diameters, µm: from the smallest arterioles a 0.5 mm lancet could enter to the aorta.
pub const LUMEN_DIAMETER_UM: Plausible = Plausible::new(100.0, 30_000.0, "µm", "lumens from 0.1 mm arterioles to a 30 mm aorta");
/// Lumen length, µm.
pub const LUMEN_LENGTH_UM: Plausible = Plausible::new(100.0, 200_000.0, "µm", "a vessel segment up to 200 mm");
/// Coordinates of lumen points and device offsets, µm.
pub const COORDINATE_UM: Plausible = Plausible::new(-1.0e6, 1.0e6, "µm", "scene coordinates within a metre of the origin");
/// Centreline radius of an arc lumen, µm.
pub const ARC_RADIUS_UM: Plausible = Plausible::new(500.0, 1.0e6, "µm", "a bend no tighter than 0.5 mm");
/// Turned angle of an arc lumen, degrees.
pub const ARC_ANGLE_DEG: Plausible = Plausible::new(-360.0, 360.0, "deg", "at most one full turn");
/// Device rotation, degrees.
pub const ROTATION_DEG: Plausible = Plausible::new(-360.0, 360.0, "deg", "one turn either way");
/// Width of the lancet's links, µm.
pub const LINK_WIDTH_UM: Plausible = Plausible::new(1.0, 200.0, "µm", "etched links of a 0.5 mm device");
/// Tip radius, µm.
pub const TIP_RADIUS_UM: Plausible = Plausible::new(0.05, 50.0, "µm", "an etched tip from 50 nm to 50 µm");
/// Hinge stiffness, N·m/rad.
pub const HINGE_K_NM_PER_RAD: Plausible = Plausible::new(1.0e-9, 1.0e-3, "N·m/rad", "silicon flexures of this size: the seed's is 5.65e-7");
/// Hinge width and length, µm.
pub const HINGE_DIMENSION_UM: Plausible = Plausible::new(0.5, 500.0, "µm", "flexures of a 0.5 mm device");
/// Stroke amplitude, µm (the design's assembling range is checked beside it).
pub const AMPLITUDE_UM: Plausible = Plausible::new(0.01, 500.0, "µm", "cable strokes of a 0.5 mm device");
/// Stroke frequency, Hz. The loader also refuses a frequency whose stroke needs more steps of the
/// verified step than a stroke may take (0.0366 Hz is the slowest for the seed's device; see
/// `Ctx::check_step_box`).
pub const FREQUENCY_HZ: Plausible = Plausible::new(0.01, 100_000.0, "Hz", "below the first mode of the lancet, about 30 kHz");
/// Cable force limit, mN.
pub const FORCE_LIMIT_MN: Plausible = Plausible::new(0.001, 100.0, "mN", "a cable on a 30 µm thick silicon device");
/// Medium damping, 1/s.
pub const MEDIUM_DAMPING_PER_S: Plausible = Plausible::new(0.0, 1.0e7, "1/s", "blood's viscous drag on the links and more");
/// Required wall margin, µm.
pub const MIN_MARGIN_UM: Plausible = Plausible::new(0.0, 5000.0, "µm", "a margin smaller than the lumen");

/// Apposition preload, mN (the cable and the wall limits are checked beside it).
pub const PRELOAD_MN: Plausible = Plausible::new(0.0, 100.0, "mN", "a catheter pressing a 0.5 mm device");
/// Mach number of the plaque solid's time plan (the tool's speed over the scaled shear wave speed).
pub const MAX_TOOL_MACH: Plausible =
    Plausible::new(0.005, 0.2, "", "the inertial part of the tissue's answer is of order Mach² of the elastic part: 0.05 holds the default stroke to 1 %");
/// Time over which the catheter builds the preload up, ms.
pub const PRELOAD_RAMP_MS: Plausible = Plausible::new(0.0, 1000.0, "ms", "a clinician pressing the catheter on over at most a second");
/// Shaft advance per stroke, µm.
pub const ADVANCE_PER_STROKE_UM: Plausible = Plausible::new(0.0, 1000.0, "µm", "a catheter advanced at most 1 mm per stroke");

/// Thickness of the healthy wall layer (media) under the plaque, µm.
pub const MEDIA_THICKNESS_UM: Plausible = Plausible::new(10.0, 3000.0, "µm", "arterial media from 10 µm arterioles to the 3 mm aorta");

/// Blood pressures of the lumen's pulsation, mmHg (`[lumen] pressure_mmHg`, `reference_pressure_mmHg`).
pub const PRESSURE_MMHG: Plausible = Plausible::new(20.0, 300.0, "mmHg", "arterial pressures from shock to a hypertensive crisis");
/// Heart rate of the lumen's pulsation, bpm.
pub const HEART_RATE_BPM: Plausible = Plausible::new(20.0, 250.0, "bpm", "from severe bradycardia to the fastest tachycardias");

/// Largest number of strokes of one run.
pub const MAX_STROKES: u64 = 1000;
/// Largest number of Rapier steps per stroke period.
pub const MAX_STEPS_PER_STROKE: u64 = 10_000_000;
/// Largest number of Δu samples of the clearance sweep.
pub const MAX_CLEARANCE_SAMPLES: u64 = 100_000;
/// Largest number of Rapier steps of a whole run (strokes × steps per stroke).
pub const MAX_TOTAL_STEPS: u64 = 50_000_000;
