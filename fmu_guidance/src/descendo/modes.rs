//! The recovery burn's command modes (spec/descendo.md §17): which law flies the stage between
//! guidance steps, as flight software telemeters its mode. `descendo::command` chooses the mode
//! with the command it computes (one function, `recovery_command_in_mode`); [`ModeLatch`] holds
//! the mode flown, with the time it was entered, logs each transition and is published as the
//! Integer output `gui.mode` (the codes of [`Mode`]).

/// A command mode of the recovery burn. The codes are `gui.mode`'s (a public contract: new modes
/// get new codes, none is renumbered).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum Mode {
    /// Not in the recovery burn (phases 0–5).
    Inactive = 0,
    /// Thrust and attitude from the accepted plan (its force realised with the thrust and the
    /// tilted stage's aerodynamic force).
    FollowPlan = 1,
    /// The plan coasts (idle or engine off, no steering): retrograde, or upright where the air is
    /// too thin to matter.
    PlanCoast = 2,
    /// The plan frozen near touchdown (no more solves): followed with a PD correction towards its
    /// state.
    FrozenTrack = 3,
    /// The terminal descent law (plan frozen or exhausted): the sink envelope to v_td, the
    /// horizontal speed nulled near the ground; a stage slower than the envelope coasts until it
    /// reaches it.
    TerminalDescent = 4,
    /// The terminal descent's bounded hover at its height, flying out a horizontal error.
    TerminalHover = 5,
    /// No accepted plan yet: a retrograde coast, engine off, until the stage must brake.
    PlanFreeCoast = 6,
    /// No accepted plan: braking on the terminal descent law, landing where it can.
    PlanFreeBraking = 7,
    /// The engine cut (an engine that cannot hover: a free fall from here meets the ground slowly
    /// enough, or the law asks for less than its minimum thrust).
    EngineCut = 8,
    /// Touchdown reported (phase 7).
    Landed = 9,
}

impl Mode {
    pub const ALL: [Mode; 10] = [Mode::Inactive, Mode::FollowPlan, Mode::PlanCoast, Mode::FrozenTrack, Mode::TerminalDescent, Mode::TerminalHover, Mode::PlanFreeCoast, Mode::PlanFreeBraking, Mode::EngineCut, Mode::Landed];

    pub fn code(self) -> i32 {
        self as i32
    }

    pub fn from_code(code: i32) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.code() == code)
    }

    pub fn name(self) -> &'static str {
        match self {
            Mode::Inactive => "inactive",
            Mode::FollowPlan => "follow plan",
            Mode::PlanCoast => "plan coast",
            Mode::FrozenTrack => "frozen track",
            Mode::TerminalDescent => "terminal descent",
            Mode::TerminalHover => "terminal hover",
            Mode::PlanFreeCoast => "plan-free coast",
            Mode::PlanFreeBraking => "plan-free braking",
            Mode::EngineCut => "engine cut",
            Mode::Landed => "landed",
        }
    }

    /// Whether the mode is kept once entered (the terminal descent and its hover: the terminal
    /// law, once it has taken the stage, flies it to touchdown; a plan accepted after that, or
    /// a plan that the law took over from, does not take it back).
    pub fn latches(self) -> bool {
        matches!(self, Mode::TerminalDescent | Mode::TerminalHover)
    }

    /// `gui.mode`'s description: each code and its name.
    pub fn description() -> String {
        let codes: Vec<String> = Mode::ALL.iter().map(|m| format!("{} {}", m.code(), m.name())).collect();
        format!("recovery-burn command mode (spec/descendo.md §17): {}", codes.join(", "))
    }
}

/// The mode flown and the time it was entered [s] (saved in the FMU state).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeLatch {
    pub mode: Mode,
    pub since: f64,
}

impl Default for ModeLatch {
    fn default() -> Self {
        ModeLatch { mode: Mode::Inactive, since: 0.0 }
    }
}

impl ModeLatch {
    /// The mode chosen at time `t`: held, or entered, with the transition's log line.
    pub fn update(&mut self, mode: Mode, t: f64) -> Option<String> {
        if mode == self.mode {
            return None;
        }
        let line = format!("t = {t:.2} s: mode {} → {} (after {:.2} s)", self.mode.name(), mode.name(), t - self.since);
        *self = ModeLatch { mode, since: t };
        Some(line)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_and_round_trip() {
        for (k, m) in Mode::ALL.iter().enumerate() {
            assert_eq!(m.code(), k as i32);
            assert_eq!(Mode::from_code(m.code()), Some(*m));
        }
        assert_eq!(Mode::from_code(10), None);
        assert_eq!(Mode::from_code(-1), None);
    }

    #[test]
    fn a_transition_is_logged_once_with_the_time_in_the_mode_left() {
        let mut l = ModeLatch::default();
        assert!(l.update(Mode::Inactive, 1.0).is_none());
        let line = l.update(Mode::FollowPlan, 276.0).unwrap();
        assert!(line.contains("inactive → follow plan"), "{line}");
        assert!(l.update(Mode::FollowPlan, 277.0).is_none());
        let line = l.update(Mode::TerminalDescent, 388.5).unwrap();
        assert!(line.contains("after 112.50 s"), "{line}");
        assert_eq!(l, ModeLatch { mode: Mode::TerminalDescent, since: 388.5 });
    }
}
