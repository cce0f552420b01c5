//! The launch-and-recovery phase sequencer (DESIGN.md §4–§5): ascent tables, MECO, separation,
//! constant-rate flips, the RTLS boostback, the ballistic coast in retrograde attitude, DESCENDO
//! from h_s, landed. Phase changes are decided at communication points; an event whose exact time
//! falls inside a step (the end of a flip) is logged with its exact time.

pub mod ascent;
pub mod boostback;

use crate::command::{Command, prograde_pitch, retrograde_pitch};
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

/// The least rate of the second flip in closed attitude [rad/s] (`Profile::second_flip_rate`):
/// 5°/s. Why: the flip must end while the air is still too thin to hold the stage off
/// retrograde. At flip2.rate's 2°/s the RTLS flip from the boostback's 180° to retrograde
/// (≈ 130°) takes ≈ 65 s and ends near 1 kPa; a stage of an adverse aerodynamic corner was still
/// 27° off retrograde at 520 Pa, where the aerodynamic moment (14 kN m) beat the fins and cold
/// gas at their limits (7 kN m), and it departed into a trim 50° off that it held to the ground
/// (rtls_6dof_full run 15: C_N × 1.20, fin slope × 0.73, x_CP 0.48 m towards the base). The
/// cold gas alone (400 N × 6.4 m on J_N = 5 × 10⁴ kg m², 0.05 rad/s²) reaches 5°/s in 1.7 s
/// and stops from it in as long, so the flip is flown at a constant rate for 90 % of its 26 s
/// and ends ≈ 200 s at tens of pascals; at the bang-bang limit (≈ 19 s for 162°,
/// spec/plant.md §7) the law's braking curve would have no margin. rtls_6dof_full (shipped seed,
/// 100 runs) with it: success 91 → 94, the runs without a touchdown 4 → 2.
pub const SECOND_FLIP_RATE_CLOSED_ATTITUDE: f64 = 5.0 * PI / 180.0;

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
    /// Flip after separation the way the air turns the stage (`flip1.direction` = 1): nose
    /// down when the body axis is below the flight path at separation, up otherwise. Nose first
    /// the separated stage is statically unstable (CP 10 m above the base, CG at 4.5 m) and at
    /// the separation's 1.5 kPa its fins cannot hold it beyond ≈ 10° of incidence, so in closed
    /// attitude it turns that way whatever is commanded. false: always nose up (the paper's,
    /// perfect attitude).
    pub flip1_with_the_air: bool,
    /// DRL: a closed-loop correction burn after separation (`drl.correction_burn`,
    /// phases::boostback): the flip ends along the velocity still to be gained, the burn is
    /// steered and cut as the RTLS closed-loop boostback, and a second flip turns the stage to
    /// retrograde. false: the paper's DRL (no burn before h_s).
    pub drl_correction: bool,
    /// The attitude loop is seen closed (set with it, crate::attitude_loop), and the burns are
    /// flown as an attitude-controlled stage can:
    /// - the DRL correction burn along the flow, prograde (θ on the flight path) forward and
    ///   retrograde back, instead of horizontally at θ = 0 or 180°. At separation the stage's axis
    ///   is 3° below a 21° flight path at 1.5 kPa; nose first it is statically unstable, and the
    ///   fins and cold gas hold it within ≈ 10° of incidence there (flip1_with_the_air): a turn to
    ///   θ = 0 is a 21° incidence it cannot hold, and without the engine lit the stage tumbles
    ///   (measured: drl_6dof_full run 6, 1–1.5 rad/s for the 60 s of the burn's window, never
    ///   lit). Along the flow the forward burn needs no turn and the backward one is the flip to
    ///   retrograde the DRL flies anyway; the closed-loop cut-off on the predicted impact takes the
    ///   vertical part of the thrust into account;
    /// - a steered burn (the closed-loop boostback, the correction burn) lights its engine only
    ///   while the measured body axis is within boostback::BURN_POINTING_TOLERANCE_RAD of its
    ///   commanded one (boostback::wait_for_attitude).
    ///
    /// false: the horizontal burns, lit as commanded (perfect attitude).
    pub closed_attitude: bool,
    /// The drag factor the closed-loop burns aim with (`boostback.aim_drag_scale`): the impact
    /// point is predicted with the onboard drag times this.
    pub aim_drag_scale: f64,
}

impl Profile {
    /// The rate the second flip is flown at [rad/s]: `flip2_rate`, and in closed attitude at least
    /// SECOND_FLIP_RATE_CLOSED_ATTITUDE (perfect attitude: the profile's own, the paper's
    /// configuration).
    pub fn second_flip_rate(&self) -> f64 {
        if self.closed_attitude { self.flip2_rate.max(SECOND_FLIP_RATE_CLOSED_ATTITUDE) } else { self.flip2_rate }
    }

    /// The longest the boostback (or the DRL correction burn) may burn [s].
    pub fn boostback_max_duration(&self) -> f64 {
        let closed_loop = self.boostback_closed_loop || (self.mission == Mission::Drl && self.drl_correction);
        if closed_loop { boostback::BOOSTBACK_MAX_DURATION_FACTOR * self.boostback_duration } else { self.boostback_duration }
    }
}

/// The sequencer's memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sequencer {
    pub phase: Phase,
    /// When the current phase began [s].
    pub phase_start: f64,
    /// Pitch at the start of the current flip [rad].
    pub flip_from: f64,
    /// Direction of the current flip: +1 nose up (pitch rising), −1 nose down.
    pub flip_sign: f64,
    /// The pitch of the DRL correction burn, 0 (thrust forward: the drag-only impact falls short
    /// of the pad) or π (back: beyond it), decided at separation from the predicted impact; None:
    /// no correction burn.
    pub correction: Option<f64>,
}


impl Sequencer {
    pub fn new(phase: Phase, t: f64) -> Sequencer {
        Sequencer { phase, phase_start: t, flip_from: ascent::pitch(t.min(110.0)), flip_sign: 1.0, correction: None }
    }

    fn enter(&mut self, phase: Phase, t: f64, log: &mut Vec<String>, why: String) {
        log.push(format!("phase {} → {} at t = {t:.3} s: {why}", self.phase as i32, phase as i32));
        self.phase = phase;
        self.phase_start = t;
    }

    /// The pitch the flip after separation ends at, on its side of the circle: the boostback
    /// attitude (RTLS), the correction burn's (DRL with one) or retrograde (DRL), half a turn
    /// from the start in the flip's direction (within a turn for the correction burn's).
    fn flip_target(&self, p: &Profile, v_lp: [f64; 3]) -> f64 {
        match (p.mission, self.correction) {
            (Mission::Rtls, _) if self.flip_sign > 0.0 => p.boostback_pitch,
            (Mission::Rtls, _) => p.boostback_pitch - 2.0 * PI,
            // along the flow: the short turn to the flight path, or the flip to retrograde
            (Mission::Drl, Some(_)) if p.closed_attitude => self.burn_pitch(p, v_lp),
            (Mission::Drl, Some(burn)) => {
                let mut target = burn;
                while self.flip_sign * (target - self.flip_from) <= 0.0 {
                    target += self.flip_sign * 2.0 * PI;
                }
                while self.flip_sign * (target - self.flip_from) > 2.0 * PI {
                    target -= self.flip_sign * 2.0 * PI;
                }
                target
            }
            (Mission::Drl, None) => retrograde_pitch(v_lp, self.flip_from + self.flip_sign * PI),
        }
    }

    /// The pitch the boostback (or the DRL correction burn) is flown at, for the LP velocity
    /// `v_lp`: along the flow in closed attitude (`closed_attitude`) (prograde for the forward burn,
    /// retrograde on the first flip's side for the backward one).
    pub fn burn_pitch(&self, p: &Profile, v_lp: [f64; 3]) -> f64 {
        match self.correction {
            Some(burn) if p.closed_attitude && burn.cos() > 0.0 => prograde_pitch(v_lp, self.flip_from),
            Some(_) if p.closed_attitude => retrograde_pitch(v_lp, self.flip_from + self.flip_sign * PI),
            Some(burn) => burn,
            None => p.boostback_pitch,
        }
    }

    /// End the boostback at `t` (the closed-loop cut-off, or the burn's duration): the second
    /// flip starts from the burn's pitch at flip2.rate. The RTLS one pitches down; after a DRL
    /// correction burn it turns the shorter way to retrograde (`v_lp`, the LP velocity now).
    pub fn cut_boostback(&mut self, p: &Profile, t: f64, v_lp: [f64; 3], log: &mut Vec<String>, why: String) {
        self.flip_from = self.burn_pitch(p, v_lp);
        self.flip_sign = match p.mission {
            Mission::Rtls => -1.0,
            Mission::Drl if retrograde_pitch(v_lp, self.flip_from) >= self.flip_from => 1.0,
            Mission::Drl => -1.0,
        };
        self.enter(Phase::SecondFlip, t, log, why);
    }

    /// The second flip's pitch at `t_cmd` and whether it has reached retrograde.
    fn second_flip(&self, p: &Profile, t_cmd: f64, v_lp: [f64; 3]) -> (f64, bool) {
        let theta = self.flip_from + self.flip_sign * p.second_flip_rate() * (t_cmd - self.phase_start);
        // retrograde on the flip's side of the circle: the RTLS one ends in the first half turn
        // (its retrograde lies below 180°), the DRL one wherever it turns to
        let retro = retrograde_pitch(v_lp, if p.mission == Mission::Drl { theta } else { 0.0 });
        let done = self.flip_sign * (theta - retro) >= 0.0;
        (if done { retro } else { theta }, done)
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
                    let flight_path = v_lp[2].atan2(v_lp[0].hypot(v_lp[1]));
                    // a forward correction burn (θ = 0) is a short turn nose down from the ascent's
                    // pitch; otherwise nose up, or the way of the air
                    let forward_burn = matches!(self.correction, Some(b) if b.cos() > 0.0);
                    self.flip_sign = if forward_burn && p.closed_attitude {
                        // the short turn to the flight path
                        if prograde_pitch(v_lp, self.flip_from) >= self.flip_from { 1.0 } else { -1.0 }
                    } else if forward_burn || (p.flip1_with_the_air && self.flip_from < flight_path) {
                        -1.0
                    } else {
                        1.0
                    };
                    let how = if self.flip_sign < 0.0 { format!(", flip nose down (θ {:.1}° below the flight path's {:.1}°)", self.flip_from.to_degrees(), flight_path.to_degrees()) } else { String::new() };
                    self.enter(Phase::Flip, p.separation, log, format!("separation: upper stages released{how}"));
                }
                Phase::Flip => {
                    let target = self.flip_target(p, v_lp);
                    let theta = self.flip_from + self.flip_sign * p.flip1_rate * (t_cmd - self.phase_start);
                    if self.flip_sign * (theta - target) >= 0.0 {
                        let t_end = self.phase_start + (target - self.flip_from) / (self.flip_sign * p.flip1_rate);
                        match (p.mission, self.correction) {
                            (Mission::Rtls, _) => self.enter(Phase::Boostback, t_end, log, format!("flip complete (θ = {:.1}°), boostback ignition", target.to_degrees())),
                            (Mission::Drl, Some(_)) => self.enter(Phase::Boostback, t_end, log, format!("flip complete (θ = {:.1}°), correction burn ignition", target.to_degrees())),
                            (Mission::Drl, None) => self.enter(Phase::BallisticCoast, t_end, log, "flip to retrograde complete".into()),
                        }
                    }
                }
                Phase::Boostback if t_cmd >= self.phase_start + p.boostback_max_duration() => {
                    let t_end = self.phase_start + p.boostback_max_duration();
                    self.cut_boostback(p, t_end, v_lp, log, "boostback cut-off".into());
                }
                Phase::SecondFlip => {
                    if self.second_flip(p, t_cmd, v_lp).1 {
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
                let target = self.flip_target(p, v_lp);
                let theta = self.flip_from + self.flip_sign * p.flip1_rate * (t_cmd - self.phase_start);
                Some(Command { pitch: if self.flip_sign > 0.0 { theta.min(target) } else { theta.max(target) }, ..hold })
            }
            Phase::Boostback => Some(Command { thrust: p.boostback_thrust, pitch: self.burn_pitch(p, v_lp), yaw: p.boostback_yaw, ..hold }),
            Phase::SecondFlip => Some(Command { pitch: self.second_flip(p, t_cmd, v_lp).0, ..hold }),
            Phase::BallisticCoast => Some(Command { pitch: retrograde_pitch(v_lp, last_pitch), ..hold }),
            Phase::RecoveryBurn => None,
            Phase::Landed => Some(Command { thrust: 0.0, ..hold }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(mission: Mission, with_the_air: bool) -> Profile {
        Profile { mission, meco: 110.0, separation: 112.0, flip1_rate: 15f64.to_radians(), flip2_rate: 2f64.to_radians(), boostback_thrust: 600e3, boostback_duration: 30.0, boostback_pitch: PI, boostback_yaw: 0.0, boostback_closed_loop: false, h_s: 25e3, flip1_with_the_air: with_the_air, drl_correction: false, closed_attitude: false, aim_drag_scale: 1.0 }
    }

    /// Fly the sequencer from MECO to the end of the first flip at 0.01 s with a fixed LP velocity;
    /// (the pitch commands, the phase after the flip).
    fn flip(p: &Profile, v_lp: [f64; 3]) -> (Vec<f64>, Phase) {
        let mut s = Sequencer::new(Phase::CoastToSeparation, 110.0);
        let mut pitch = Vec::new();
        let mut last = ascent::pitch(110.0);
        for k in 0..2500 {
            let t = 110.0 + 0.01 * k as f64;
            let c = s.update(p, t, t + 0.005, v_lp, 50e3, false, last, &mut Vec::new()).unwrap();
            last = c.pitch;
            if s.phase == Phase::Flip {
                pitch.push(c.pitch);
            } else if !pitch.is_empty() {
                return (pitch, s.phase);
            }
        }
        panic!("the flip did not end");
    }

    #[test]
    fn the_flip_turns_the_way_of_the_air_when_asked() {
        let theta = ascent::pitch(110.0);
        // the flight path 5° above the axis: with the air the nose goes down, to −180° ≡ 180°
        let gamma = theta + 5f64.to_radians();
        let v = [1600.0 * gamma.cos(), 0.0, 1600.0 * gamma.sin()];
        let (down, next) = flip(&profile(Mission::Rtls, true), v);
        assert_eq!(next, Phase::Boostback);
        assert!(down.windows(2).all(|w| w[1] <= w[0]));
        // the last command before the boostback is within one step's 0.15° of the target
        assert!((down.last().unwrap() + PI).abs() < 3e-3, "{}", down.last().unwrap());
        // (θ + 180°) / 15°/s of nose-down flip against (180° − θ) / 15°/s up
        let (up, _) = flip(&profile(Mission::Rtls, false), v);
        assert!(up.windows(2).all(|w| w[1] >= w[0]) && (up.last().unwrap() - PI).abs() < 3e-3);
        let want = (PI + theta) / (PI - theta);
        assert!(((down.len() as f64 / up.len() as f64) - want).abs() < 0.02, "{} vs {want}", down.len() as f64 / up.len() as f64);
        // the axis above the flight path: nose up either way
        let gamma = theta - 5f64.to_radians();
        let v = [1600.0 * gamma.cos(), 0.0, 1600.0 * gamma.sin()];
        let (up2, _) = flip(&profile(Mission::Rtls, true), v);
        assert_eq!(up2, up);
        // DRL: retrograde on the nose-down side, one turn below the nose-up one
        let gamma = theta + 5f64.to_radians();
        let v = [1600.0 * gamma.cos(), 0.0, 1600.0 * gamma.sin()];
        let (down, next) = flip(&profile(Mission::Drl, true), v);
        let (up, _) = flip(&profile(Mission::Drl, false), v);
        assert_eq!(next, Phase::BallisticCoast);
        assert!((up.last().unwrap() - down.last().unwrap() - 2.0 * PI).abs() < 6e-3);
    }

    /// The DRL with a correction burn: the flip ends at the burn's pitch (a short nose-down turn
    /// to θ = 0 for a forward burn, nose up to 180° for a backward one), the burn is phase 3,
    /// and after the cut-off the second flip turns the shorter way to retrograde at flip2.rate
    /// and ends there, whether the stage still climbs or already falls.
    #[test]
    fn drl_correction_burn_flips_to_the_burn_and_then_to_retrograde() {
        let p = Profile { drl_correction: true, ..profile(Mission::Drl, false) };
        let theta0 = ascent::pitch(110.0);
        for (burn, sign) in [(0.0, -1.0), (PI, 1.0)] {
            let mut s = Sequencer::new(Phase::CoastToSeparation, 110.0);
            s.correction = Some(burn);
            let v = [1600.0 * 0.4f64.cos(), 0.0, 1600.0 * 0.4f64.sin()];
            let mut last = theta0;
            let mut t = 110.0;
            let mut pitch = Vec::new();
            while s.phase != Phase::Boostback {
                let c = s.update(&p, t, t + 0.005, v, 50e3, false, last, &mut Vec::new()).unwrap();
                if s.phase == Phase::Flip {
                    pitch.push(c.pitch);
                }
                last = c.pitch;
                t += 0.01;
                assert!(t < 140.0, "no burn");
            }
            assert_eq!(s.flip_sign, sign);
            assert!(pitch.windows(2).all(|w| sign * (w[1] - w[0]) >= 0.0));
            // the flip lasts |burn − θ0| / 15°/s
            let want = (burn - theta0).abs() / p.flip1_rate;
            assert!((s.phase_start - 112.0 - want).abs() < 0.02, "{} against {want}", s.phase_start - 112.0);
            let c = s.update(&p, t, t + 0.005, v, 50e3, false, last, &mut Vec::new()).unwrap();
            assert_eq!((c.pitch, c.thrust), (burn, p.boostback_thrust));
            // cut off climbing (flight path +10°) and falling (−10°)
            for gamma in [10f64.to_radians(), -10f64.to_radians()] {
                let mut f = s;
                let v = [1200.0 * gamma.cos(), 0.0, 1200.0 * gamma.sin()];
                f.cut_boostback(&p, t, v, &mut Vec::new(), "test".into());
                let retro = retrograde_pitch(v, burn);
                let turn = (retro - burn).abs();
                assert!(turn <= PI, "the shorter way: {turn}");
                let mut tt = t;
                let mut last = burn;
                while f.phase == Phase::SecondFlip {
                    tt += 0.01;
                    let c = f.update(&p, tt, tt + 0.005, v, 50e3, false, last, &mut Vec::new()).unwrap();
                    assert!((c.pitch - last).abs() <= p.flip2_rate * 0.015 + 1e-9 || f.phase == Phase::BallisticCoast);
                    last = c.pitch;
                    assert!(tt < t + 200.0);
                }
                assert_eq!(f.phase, Phase::BallisticCoast);
                assert!(((tt - t) - turn / p.flip2_rate).abs() < 0.03, "{} s against {} s", tt - t, turn / p.flip2_rate);
                assert!((last - retrograde_pitch(v, last)).abs() < 1e-9);
            }
        }
    }

    /// In closed attitude the RTLS second flip, from the boostback's 180° to retrograde, is flown at
    /// SECOND_FLIP_RATE_CLOSED_ATTITUDE (flip2.rate's 2°/s is slower) and ends in 1/2.5 of the
    /// time; perfect attitude keeps flip2.rate, and a flip2.rate above the floor is flown as set.
    #[test]
    fn in_closed_attitude_the_second_flip_is_flown_at_least_at_its_floor() {
        let v = [-900.0, 0.0, -300.0];
        let flip_time = |p: &Profile| {
            let mut s = Sequencer::new(Phase::Boostback, 125.0);
            s.cut_boostback(p, 170.0, v, &mut Vec::new(), "test".into());
            let (mut t, mut last) = (170.0, PI);
            while s.phase == Phase::SecondFlip {
                t += 0.01;
                last = s.update(p, t, t + 0.005, v, 60e3, false, last, &mut Vec::new()).unwrap().pitch;
                assert!(t < 300.0);
            }
            (t - 170.0, last)
        };
        let turn = PI - retrograde_pitch(v, 0.0);
        let paper = profile(Mission::Rtls, true);
        let closed = Profile { closed_attitude: true, ..paper };
        let (slow, end_slow) = flip_time(&paper);
        let (fast, end_fast) = flip_time(&closed);
        assert!((slow - turn / paper.flip2_rate).abs() < 0.03, "{slow} s");
        assert!((fast - turn / SECOND_FLIP_RATE_CLOSED_ATTITUDE).abs() < 0.03, "{fast} s");
        assert!((end_slow - end_fast).abs() < 1e-9 && (end_fast - retrograde_pitch(v, 0.0)).abs() < 1e-9);
        let faster = Profile { flip2_rate: 8f64.to_radians(), ..closed };
        assert!((flip_time(&faster).0 - turn / faster.flip2_rate).abs() < 0.03);
    }

    /// Along the flow (closed attitude): the forward burn's flip is the short turn from the
    /// ascent's pitch up to the flight path (a 21° path, θ = 18.5° at MECO: 2.5° at 15°/s), the
    /// burn is commanded on the flight path; the backward burn's flip turns with the air nose
    /// down to retrograde (the DRL's own flip) and the burn is commanded there; the second flip
    /// starts from the burn's pitch.
    #[test]
    fn a_correction_burn_along_the_flow_flips_to_the_flight_path_or_to_retrograde() {
        let p = Profile { drl_correction: true, closed_attitude: true, ..profile(Mission::Drl, true) };
        let theta0 = ascent::pitch(110.0);
        let gamma = theta0 + 2.5f64.to_radians();
        let v = [1500.0 * gamma.cos(), 0.0, 1500.0 * gamma.sin()];
        for (burn, sign, target) in [(0.0, 1.0, gamma), (PI, -1.0, gamma - PI)] {
            let mut s = Sequencer::new(Phase::CoastToSeparation, 110.0);
            s.correction = Some(burn);
            let (mut t, mut last) = (110.0, theta0);
            while s.phase != Phase::Boostback {
                last = s.update(&p, t, t + 0.005, v, 50e3, false, last, &mut Vec::new()).unwrap().pitch;
                t += 0.01;
                assert!(t < 140.0, "no burn");
            }
            assert_eq!(s.flip_sign, sign);
            let want = (target - theta0).abs() / p.flip1_rate;
            assert!((s.phase_start - 112.0 - want).abs() < 0.02, "{} s against {want} s", s.phase_start - 112.0);
            let c = s.update(&p, t, t + 0.005, v, 50e3, false, last, &mut Vec::new()).unwrap();
            assert!((c.pitch - target).abs() < 1e-12, "{} against {}", c.pitch.to_degrees(), target.to_degrees());
            s.cut_boostback(&p, t, v, &mut Vec::new(), "test".into());
            assert!((s.flip_from - target).abs() < 1e-12);
        }
    }
}
