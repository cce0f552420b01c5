//! The launch-and-recovery phase sequencer (DESIGN.md §4–§5): ascent tables, MECO, separation,
//! constant-rate flips, the RTLS boostback, the ballistic coast in retrograde attitude, DESCENDO
//! from h_s, landed. Phase changes are decided at communication points; an event whose exact time
//! falls inside a step (the end of a flip) is logged with its exact time.

pub mod ascent;
pub mod boostback;

use std::f64::consts::PI;

/// DESIGN.md §4 phase numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Phase {
    Ascent = 0,
    CoastToSeparation = 1,
    Flip = 2,
    Boostback = 3,
    SecondFlip = 4,
    BallisticCoast = 5,
    RecoveryBurn = 6,
    Landed = 7,
}

impl Phase {
    pub fn from_code(c: i32) -> Option<Phase> {
        use Phase::*;
        [Ascent, CoastToSeparation, Flip, Boostback, SecondFlip, BallisticCoast, RecoveryBurn, Landed].get(c as usize).copied()
    }
    pub fn name(self) -> &'static str {
        match self {
            Phase::Ascent => "ascent",
            Phase::CoastToSeparation => "coast to separation",
            Phase::Flip => "flip",
            Phase::Boostback => "boostback",
            Phase::SecondFlip => "second flip",
            Phase::BallisticCoast => "ballistic coast",
            Phase::RecoveryBurn => "recovery burn",
            Phase::Landed => "landed",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mission {
    Rtls,
    Drl,
}

/// Mission timing and profile parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile {
    pub mission: Mission,
    pub meco: f64,
    pub separation: f64,
    /// [rad/s]
    pub flip1_rate: f64,
    pub flip2_rate: f64,
    pub boostback_thrust: f64,
    pub boostback_duration: f64,
    /// [rad]
    pub boostback_pitch: f64,
    pub boostback_yaw: f64,
    /// Steer and cut the boostback on the predicted impact point (`boostback`); the burn then
    /// ends at the latest after BOOSTBACK_MAX_DURATION_FACTOR × boostback_duration.
    pub boostback_closed_loop: bool,
    pub h_s: f64,
}

impl Profile {
    /// The longest the boostback may burn [s].
    pub fn boostback_max_duration(&self) -> f64 {
        if self.boostback_closed_loop { boostback::BOOSTBACK_MAX_DURATION_FACTOR * self.boostback_duration } else { self.boostback_duration }
    }
}

/// An attitude-and-thrust command, angles relative to the LP frame (eq. 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub thrust: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub separation: bool,
}

/// The sequencer's memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sequencer {
    pub phase: Phase,
    /// When the current phase began [s].
    pub phase_start: f64,
    /// Pitch at the start of the current flip [rad].
    pub flip_from: f64,
}

/// The retrograde pitch θ_retro = atan2(−v_z, −v_x) of the LP-frame velocity (α_eff = 180°),
/// unwrapped towards `near` (so a flip passing through 180° stays continuous).
pub fn retrograde_pitch(v_lp: [f64; 3], near: f64) -> f64 {
    let mut r = (-v_lp[2]).atan2(-v_lp[0].hypot(v_lp[1]) * v_lp[0].signum());
    while r - near > PI {
        r -= 2.0 * PI;
    }
    while near - r > PI {
        r += 2.0 * PI;
    }
    r
}

impl Sequencer {
    pub fn new(phase: Phase, t: f64) -> Sequencer {
        Sequencer { phase, phase_start: t, flip_from: ascent::pitch(t.min(110.0)) }
    }

    fn enter(&mut self, phase: Phase, t: f64, log: &mut Vec<String>, why: String) {
        log.push(format!("phase {} → {} at t = {t:.3} s: {why}", self.phase as i32, phase as i32));
        self.phase = phase;
        self.phase_start = t;
    }

    /// End the boostback at `t` (the closed-loop cut-off, or the burn's duration): the second
    /// flip starts from the boostback pitch.
    pub fn cut_boostback(&mut self, p: &Profile, t: f64, log: &mut Vec<String>, why: String) {
        self.flip_from = p.boostback_pitch;
        self.enter(Phase::SecondFlip, t, log, why);
    }

    /// Advance the phase logic at communication point `t` with the navigated LP velocity,
    /// altitude and touchdown flag; returns the open-loop command for time `t_cmd` (the middle
    /// of the interval the command will be held over). `None` in the recovery burn: DESCENDO
    /// commands then.
    pub fn update(&mut self, p: &Profile, t: f64, t_cmd: f64, v_lp: [f64; 3], altitude: f64, touchdown: bool, last_pitch: f64, log: &mut Vec<String>) -> Option<Command> {
        let hold = Command { thrust: 0.0, roll: PI, pitch: last_pitch, yaw: 0.0, separation: t_cmd >= p.separation };
        if touchdown && self.phase != Phase::Landed {
            self.enter(Phase::Landed, t, log, "touchdown reported by the plant".into());
        }
        loop {
            let before = self.phase;
            match self.phase {
                Phase::Ascent if t_cmd >= p.meco => self.enter(Phase::CoastToSeparation, p.meco, log, "MECO".into()),
                Phase::CoastToSeparation if t_cmd >= p.separation => {
                    self.flip_from = ascent::pitch(p.meco);
                    self.enter(Phase::Flip, p.separation, log, "separation: upper stages released".into());
                }
                Phase::Flip => {
                    let target = match p.mission {
                        Mission::Rtls => p.boostback_pitch,
                        Mission::Drl => retrograde_pitch(v_lp, self.flip_from + PI),
                    };
                    let theta = self.flip_from + p.flip1_rate * (t_cmd - self.phase_start);
                    if theta >= target {
                        let t_end = self.phase_start + (target - self.flip_from) / p.flip1_rate;
                        match p.mission {
                            Mission::Rtls => self.enter(Phase::Boostback, t_end, log, format!("flip complete (θ = {:.1}°), boostback ignition", target.to_degrees())),
                            Mission::Drl => self.enter(Phase::BallisticCoast, t_end, log, "flip to retrograde complete".into()),
                        }
                    }
                }
                Phase::Boostback if t_cmd >= self.phase_start + p.boostback_max_duration() => {
                    let t_end = self.phase_start + p.boostback_max_duration();
                    self.cut_boostback(p, t_end, log, "boostback cut-off".into());
                }
                Phase::SecondFlip => {
                    let theta = self.flip_from - p.flip2_rate * (t_cmd - self.phase_start);
                    if theta <= retrograde_pitch(v_lp, 0.0) {
                        self.enter(Phase::BallisticCoast, t, log, "second flip reached retrograde".into());
                    }
                }
                Phase::BallisticCoast if altitude <= p.h_s && v_lp[2] < 0.0 => {
                    self.enter(Phase::RecoveryBurn, t, log, format!("h = {:.0} m ≤ h_s: DESCENDO takes over", altitude));
                }
                _ => {}
            }
            if self.phase == before {
                break;
            }
        }
        match self.phase {
            Phase::Ascent => Some(Command { thrust: ascent::thrust(t_cmd), roll: PI, pitch: ascent::pitch(t_cmd), yaw: 0.0, separation: false }),
            Phase::CoastToSeparation => Some(Command { pitch: ascent::pitch(p.meco), separation: false, ..hold }),
            Phase::Flip => {
                let target = match p.mission {
                    Mission::Rtls => p.boostback_pitch,
                    Mission::Drl => retrograde_pitch(v_lp, self.flip_from + PI),
                };
                Some(Command { pitch: (self.flip_from + p.flip1_rate * (t_cmd - self.phase_start)).min(target), ..hold })
            }
            Phase::Boostback => Some(Command { thrust: p.boostback_thrust, pitch: p.boostback_pitch, yaw: p.boostback_yaw, ..hold }),
            Phase::SecondFlip => {
                let theta = self.flip_from - p.flip2_rate * (t_cmd - self.phase_start);
                Some(Command { pitch: theta.max(retrograde_pitch(v_lp, 0.0)), ..hold })
            }
            Phase::BallisticCoast => Some(Command { pitch: retrograde_pitch(v_lp, last_pitch), ..hold }),
            Phase::RecoveryBurn => None,
            Phase::Landed => Some(Command { thrust: 0.0, ..hold }),
        }
    }
}
