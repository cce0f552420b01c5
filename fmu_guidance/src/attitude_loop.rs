//! Which loop realises the guidance's attitude commands, worked out from the inputs (issue #26):
//! *perfect* attitude, where the plant holds the commanded attitude (RlvPlant's `attitude_mode` 0,
//! the paper's assumption), or *closed* attitude, where an attitude controller (RlvControl, or a
//! user's own) tracks the commands with a lag. A user never says which: the guidance sees it.
//!
//! The test: a plant in perfect attitude reports as its attitude (inputs `roll`, `pitch`, `yaw`)
//! the very command it flew, digit for digit; depending on the master's ordering (Jacobi or
//! Gauss–Seidel) that is one of the guidance's last [`HISTORY`] commands. A closed loop's attitude
//! is the controller's response and differs from each of them by its tracking error, which is
//! never below [`DEPARTURE_TOL_RAD`] for long (RlvControl's ascent error is 0.01–0.4°). One
//! departure latches the closed loop: it is a property of the connected system, which does not
//! change in flight.
//!
//! Unconnected attitude inputs keep their start value 0 (roll 0 is no attitude the guidance ever
//! commands, it flies roll π): they tell nothing, and the loop stays perfect.

/// The number of past commands a perfect plant's reported attitude may be (the command of this
/// interval, of the one before, and the one before that for a master that exchanges late).
pub const HISTORY: usize = 3;

/// Least departure of the measured attitude from every recent command that shows a closed loop
/// [rad]. Assumed: 1 µrad (0.2 arcsec), far above a perfect plant's exact repeat (0) and far below
/// any attitude controller's tracking error.
pub const DEPARTURE_TOL_RAD: f64 = 1e-6;

/// Communication points after the start before the test applies: at the first ones the plant's
/// attitude is its initial one (the pad's, or `init.roll/pitch/yaw`), not a command's.
pub const SETTLING_POINTS: u32 = HISTORY as u32;

/// Response time of a closed attitude loop as the terminal descent assumes it [s] (descendo::
/// descendo::terminal::terminal_acceleration's slowing and thrust sizing, `gui.attitude_tau` < 0 = this once
/// the loop is seen closed). RlvControl's bandwidth at the landing is 2–3 rad/s (its design
/// table): τ ≈ 1/ω ≈ 0.4 s.
pub const CLOSED_LOOP_TAU_S: f64 = 0.4;

/// The detector's memory (saved in the FMU state).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AttitudeLoop {
    /// The last commands (roll, pitch, yaw) [rad], newest first.
    pub recent: Vec<[f64; 3]>,
    /// Communication points seen.
    pub points: u32,
    /// A departure has been seen: the loop is closed (latched).
    pub closed: bool,
}

/// The smallest angle between two angles [rad], in [0, π].
fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

impl AttitudeLoop {
    /// At a communication point: the measured attitude against the recent commands; returns the
    /// departure [rad] when this point is the one that shows the loop closed.
    pub fn observe(&mut self, measured: [f64; 3]) -> Option<f64> {
        self.points = self.points.saturating_add(1);
        if self.closed || self.points <= SETTLING_POINTS || self.recent.is_empty() || measured == [0.0; 3] {
            return None;
        }
        let departure = self.recent.iter().map(|c| (0..3).map(|k| angle_between(measured[k], c[k])).fold(0.0, f64::max)).fold(f64::INFINITY, f64::min);
        if departure > DEPARTURE_TOL_RAD {
            self.closed = true;
            return Some(departure);
        }
        None
    }

    /// The command just decided (roll, pitch, yaw) [rad], to compare the next attitudes with.
    pub fn commanded(&mut self, cmd: [f64; 3]) {
        self.recent.insert(0, cmd);
        self.recent.truncate(HISTORY);
    }

    /// The attitude loop's response time [s] for a `gui.attitude_tau` setting: a setting ≥ 0 as
    /// it is, a negative one (automatic) 0 in perfect attitude and [`CLOSED_LOOP_TAU_S`] once the
    /// loop is seen closed.
    pub fn tau(&self, setting: f64) -> f64 {
        if setting >= 0.0 {
            setting
        } else if self.closed {
            CLOSED_LOOP_TAU_S
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A perfect plant repeats the command it flew (here, the one before the newest): never closed,
    /// however the commands move, and with roll at ±π.
    #[test]
    fn a_plant_that_repeats_its_commands_is_perfect() {
        let mut d = AttitudeLoop::default();
        let cmd = |k: usize| [if k % 2 == 0 { PI } else { -PI }, 1.5 - 0.01 * k as f64, 1e-3 * k as f64];
        for k in 0..500 {
            let measured = if k == 0 { [PI, PI / 2.0, 0.0] } else { cmd(k - 1) };
            assert_eq!(d.observe(measured), None, "{k}");
            d.commanded(cmd(k));
        }
        assert!(!d.closed);
        assert_eq!(d.tau(-1.0), 0.0);
    }

    /// A loop that tracks with a lag (first order, 0.4 s, at 100 Hz) is seen closed within the
    /// first second of a pitch manoeuvre, and stays so; a set τ is kept either way.
    #[test]
    fn a_lagging_attitude_is_a_closed_loop() {
        let mut d = AttitudeLoop::default();
        let mut pitch = PI / 2.0;
        let mut seen = None;
        for k in 0..200 {
            if let Some(dep) = d.observe([PI, pitch, 0.0]) {
                seen = Some((k, dep));
            }
            let cmd = PI / 2.0 - 0.001 * k as f64;
            d.commanded([PI, cmd, 0.0]);
            pitch += (cmd - pitch) * 0.01 / 0.4;
        }
        let (k, dep) = seen.expect("closed loop not seen");
        assert!(k < 100 && dep > DEPARTURE_TOL_RAD, "{k} {dep}");
        assert!(d.closed && d.observe([0.1, 0.2, 0.3]).is_none());
        assert_eq!(d.tau(-1.0), CLOSED_LOOP_TAU_S);
        assert_eq!(d.tau(0.0), 0.0);
        assert_eq!(d.tau(0.7), 0.7);
    }

    /// Unconnected attitude inputs (all zero) show nothing.
    #[test]
    fn unconnected_attitude_inputs_tell_nothing() {
        let mut d = AttitudeLoop::default();
        for _ in 0..10 {
            assert_eq!(d.observe([0.0; 3]), None);
            d.commanded([PI, 1.0, 0.0]);
        }
        assert!(!d.closed);
    }
}
