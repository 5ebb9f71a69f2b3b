//! The force-controlled feed: the catheter head carrying the device is pressed toward the plaque
//! by the apposition spring, and held back by the contact forces on the device.
//!
//! One degree of freedom, x: the head's advance along the feed direction (the seed's +x) from
//! its initial placement, µm. The spring's far end (the catheter shaft) sits at the programmed
//! advance a(t); the spring pushes with F_s = P(t) + k (a − x) (P the preload, built up over the
//! scene's `preload_ramp_ms`), the scene's contacts
//! push back with the component of their total force on the device along the feed direction:
//! m ẍ = F_s + F_contact − c ẋ, with c = 2 ζ √(k m). Integrated semi-implicitly (velocity first),
//! which is stable for ω dt < 2; at the scenes' steps ω dt is below 0.1.
//!
//! The Rapier world is the head's frame: the device stays at the identity and the vessel
//! (walls, plaque) moves by −x. Inertial forces of that frame on the light mechanism are
//! neglected: the head's accelerations are tiny against the hinge springs.

use serde::Serialize;

use crate::scene::FeedProgram;
use crate::units;

/// The head on its spring.
#[derive(Debug, Clone, PartialEq)]
pub struct ApposedHead {
    program: FeedProgram,
    /// Mass, ng.
    mass_ng: f64,
    /// Spring stiffness, µN/µm.
    stiffness_un_per_um: f64,
    /// Damping coefficient, µN·µs/µm.
    damping: f64,
    /// Advance from the initial placement, µm.
    x_um: f64,
    /// Its rate, µm/µs.
    v_um_per_us: f64,
    /// Time since the start, µs (the preload's ramp).
    t_us: f64,
    /// Energy accounts, µN·µm.
    energy: HeadEnergy,
}

/// Cumulative energy accounts of the head, µN·µm.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct HeadEnergy {
    /// Work of the spring on the head, ∫ F_s dx.
    pub spring_work: f64,
    /// Work of the contacts on the head, ∫ F_contact dx.
    pub contact_work: f64,
    /// Dissipated by the head's damper.
    pub damping: f64,
}

impl ApposedHead {
    /// The head at rest at its initial placement.
    pub fn new(program: &FeedProgram) -> ApposedHead {
        let mass_ng = units::mg_to_ng(program.catheter_mass_mg);
        let stiffness = units::n_per_m_to_un_per_um(program.stiffness_n_per_m);
        ApposedHead {
            program: *program,
            mass_ng,
            stiffness_un_per_um: stiffness,
            damping: 2.0 * program.damping_ratio * (stiffness * mass_ng).sqrt(),
            x_um: 0.0,
            v_um_per_us: 0.0,
            t_us: 0.0,
            energy: HeadEnergy::default(),
        }
    }

    /// Advance from the initial placement, µm.
    pub fn advance_um(&self) -> f64 {
        self.x_um
    }

    /// Rate of advance, µm/s.
    pub fn rate_um_per_s(&self) -> f64 {
        self.v_um_per_us * 1e6
    }

    /// Spring force on the head with the shaft at `shaft_um`, now, µN.
    pub fn spring_force_un(&self, shaft_um: f64) -> f64 {
        units::mn_to_un(self.program.preload_mn * self.program.preload_fraction(self.t_us)) + self.stiffness_un_per_um * (shaft_um - self.x_um)
    }

    /// The head's terminal rate of advance under the spring's largest force (the preload plus the
    /// stiffness times the shaft's whole advance `shaft_total_um`), µm/µs: from rest, m ẍ = F_s − c ẋ
    /// + F_contact with the contacts only holding the head back, so ẋ stays below max F_s / c.
    pub fn terminal_rate_um_per_us(&self, shaft_total_um: f64) -> f64 {
        let force = units::mn_to_un(self.program.preload_mn) + self.stiffness_un_per_um * shaft_total_um.max(0.0);
        force / self.damping
    }

    /// Kinetic energy, µN·µm.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass_ng * self.v_um_per_us * self.v_um_per_us
    }

    /// The energy accounts so far.
    pub fn energy(&self) -> HeadEnergy {
        self.energy
    }

    /// One step of `dt_us` with the shaft at `shaft_um` and the scene's force on the device along
    /// the feed direction `contact_un` (negative when the plaque pushes the device back), µN.
    pub fn step(&mut self, shaft_um: f64, contact_un: f64, dt_us: f64) {
        let spring = self.spring_force_un(shaft_um);
        let v0 = self.v_um_per_us;
        // Implicit in the damper, explicit in the spring and the contacts.
        let v1 = (self.mass_ng * v0 + (spring + contact_un) * dt_us) / (self.mass_ng + self.damping * dt_us);
        let dx = v1 * dt_us;
        self.energy.spring_work += spring * dx;
        self.energy.contact_work += contact_un * dx;
        // m (v1 − v0) = (F_s + F_c) dt − c v1 dt, times v1 dt: the forces' work is the change of
        // kinetic energy plus c v1² dt plus ½ m (v1 − v0)², the integrator's own dissipation.
        // Both are counted as the head's damping, so the head's account closes exactly.
        self.energy.damping += self.damping * v1 * v1 * dt_us + 0.5 * self.mass_ng * (v1 - v0) * (v1 - v0);
        self.v_um_per_us = v1;
        self.x_um += dx;
        self.t_us += dt_us;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn program(preload_mn: f64, k: f64) -> FeedProgram {
        FeedProgram { preload_mn, stiffness_n_per_m: k, advance_per_stroke_um: 0.0, catheter_mass_mg: 1.0, damping_ratio: 1.0, preload_ramp_ms: 0.0 }
    }

    #[test]
    fn against_a_linear_wall_the_head_settles_where_the_wall_holds_the_preload() {
        // A wall of stiffness K at x = 0: contact −K x for x > 0. Equilibrium: P − k x = K x.
        let (p_mn, k, wall) = (0.2, 50.0, 450.0);
        let mut head = ApposedHead::new(&program(p_mn, k));
        for _ in 0..200_000 {
            let x = head.advance_um();
            head.step(0.0, if x > 0.0 { -wall * x } else { 0.0 }, 2.5);
        }
        let expected = units::mn_to_un(p_mn) / (k + wall);
        assert!((head.advance_um() - expected).abs() < 1e-9 * expected.max(1.0), "{} vs {expected}", head.advance_um());
        // The head's account closes: the forces' work is its kinetic energy plus its damping.
        let e = head.energy();
        assert!((e.spring_work + e.contact_work - e.damping - head.kinetic_energy()).abs() < 1e-9 * e.spring_work, "{e:?}");
    }

    /// Largest wall force over `steps` steps of 0.25 µs of a head with `program` against a wall of
    /// stiffness `wall` µN/µm at x = 0, µN.
    fn peak_wall_force(program: &FeedProgram, wall: f64, steps: usize) -> f64 {
        let mut head = ApposedHead::new(program);
        let mut peak: f64 = 0.0;
        for _ in 0..steps {
            let force = wall * head.advance_um().max(0.0);
            peak = peak.max(force);
            head.step(0.0, -force, 0.25);
        }
        peak
    }

    #[test]
    fn a_preload_pressed_on_at_once_overshoots_as_a_step_load_and_a_ramped_one_does_not() {
        // Against a wall 30× stiffer than the spring, critical damping of the head on its spring is
        // ζ' = ζ √(k/(k + K)) on the wall: a step load overshoots its static value by
        // exp(−πζ'/√(1 − ζ'²)) (the linear oscillator's step response).
        let (p_mn, k, wall) = (0.02, 1.0, 30.0);
        let at_once = program(p_mn, k);
        let static_un = units::mn_to_un(p_mn) * wall / (k + wall);
        let zeta = at_once.damping_ratio * (k / (k + wall)).sqrt();
        let overshoot = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        let period_us = std::f64::consts::TAU * (1e6 / (k + wall)).sqrt();
        let steps = (20.0 * period_us / 0.25) as usize;
        let peak = peak_wall_force(&at_once, wall, steps);
        assert!((peak / static_un - (1.0 + overshoot)).abs() < 0.01, "peak {peak} µN, static {static_un} µN, analytic overshoot {overshoot}");
        // Built up over T = 5 periods of the head on the wall, the peak is the static force: the
        // ramp's jump of curvature 6/T² at its ends leaves a ringing of about 6/(ωT)² = 0.6 %.
        let ramped = FeedProgram { preload_ramp_ms: 5.0 * period_us * 1e-3, ..at_once };
        let peak = peak_wall_force(&ramped, wall, steps);
        assert!(peak / static_un - 1.0 < 0.01, "ramped peak {peak} µN against the static {static_un} µN");
    }

    #[test]
    fn a_free_head_approaches_its_terminal_rate_from_below() {
        // No contact: m v̇ = F − c v, so v → F/c from below (F the preload, the shaft held).
        let mut head = ApposedHead::new(&program(0.1, 20.0));
        let bound = head.terminal_rate_um_per_us(0.0);
        assert!((bound - 100.0 / (2.0 * (20.0_f64 * 1e6).sqrt())).abs() < 1e-12 * bound);
        let mut fastest: f64 = 0.0;
        for _ in 0..4000 {
            // The spring's far end keeps pace, so the spring force stays the preload.
            let shaft = head.advance_um();
            head.step(shaft, 0.0, 2.5);
            fastest = fastest.max(head.rate_um_per_s() * 1e-6);
        }
        assert!(fastest <= bound && fastest > 0.999 * bound, "{fastest} µm/µs against the bound {bound} µm/µs");
    }

    #[test]
    fn the_ramp_rises_smoothly_from_zero_to_the_whole_preload() {
        let p = FeedProgram { preload_ramp_ms: 2.0, ..program(0.1, 20.0) };
        assert_eq!(p.preload_fraction(0.0), 0.0);
        assert_eq!(p.preload_fraction(1000.0), 0.5);
        assert_eq!(p.preload_fraction(2000.0), 1.0);
        assert_eq!(p.preload_fraction(5000.0), 1.0);
        // Zero rate at both ends (finite differences of 3τ² − 2τ³).
        let rate = |t: f64| (p.preload_fraction(t + 1e-3) - p.preload_fraction(t - 1e-3)) / 2e-3;
        assert!(rate(1e-3) < 1e-5 && rate(2000.0 - 1e-3) < 1e-5);
        assert!((rate(1000.0) - 1.5 / 2000.0).abs() < 1e-9);
        assert_eq!(program(0.1, 20.0).preload_fraction(0.0), 1.0, "no ramp: the whole preload at once");
    }
}
