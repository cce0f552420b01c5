//! Control allocation (the paper's Fig. 1 block): the commanded moment (M_y, M_z) shared among
//! the TVC (while the engine thrusts), the fins (where the dynamic pressure makes them
//! effective) and the cold-gas thrusters (exo-atmospheric flips, low dynamic pressure).
//!
//! A daisy chain ordered by authority: the actuator that can give the larger moment at this
//! flight condition goes first, the next takes what it could not give, the cold gas (400 N on a
//! 6 m arm, ≈ 2.5 kN m) last. Each inverse respects the position limits. The fins are
//! commanded where the moment wants them and their moment is counted where their rate limit lets
//! them get in the step (`allocate_from`, [`actuators::fin_servo`]), so the moment the allocation
//! reports is the one they give and what they cannot give yet goes on down the chain. The
//! nozzle's second-order dynamics and rate limit are left to the plant (the TVC loops' margins
//! account its lag). So at idle thrust (3 kN in the recovery's coasts, ≈ 1 kN m of TVC) the fins
//! carry the moment and the nozzle stays centred unless they saturate.
pub mod actuators;

use crate::onboard::{FIN_AREA, FIN_C, FIN_MAX, RCS_THRUST, TVC_MAX, X_FIN, X_PIVOT, X_RCS};
use actuators::{fin_servo, fins_for, fins_moment_increment, rcs_for, tvc_for};

/// What the allocation needs of the flight condition (plant outputs of the same names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightCondition {
    /// Dynamic pressure Q [Pa].
    pub q: f64,
    /// Thrust delivered by the engine [N].
    pub thrust: f64,
    /// CG height from the stage base [m].
    pub x_cg: f64,
    /// Angle of attack and sideslip [rad] (eq. 8), for the fins' incidence (eqs. 19–20).
    pub alpha: f64,
    pub beta: f64,
}

/// The largest moment [N m] each actuator can give about one lateral axis here.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Authority {
    pub tvc: f64,
    pub fins: f64,
    pub rcs: f64,
}

impl Authority {
    pub fn total(&self) -> f64 {
        self.tvc + self.fins + self.rcs
    }
}

/// Shortest lever arm from the CG at which the fins and the cold gas are used [m] (assumed: with
/// the upper stages on, the CG climbs past the fins (x_fin = 10.5 m) and the thrusters
/// (10.9 m) by MECO (x_CG = 11.1 m): their arm shrinks through zero and flips sign at
/// separation, when the CG drops to 4.5 m. A fin deflected for the full vehicle's arm would push
/// the wrong way for the 40°/s slew's half second after separation, seen to start a tumble.)
pub const MIN_ARM: f64 = 1.0;

/// Eqs. (16), (22), (24) at full deflection: T sin 6° |x_PVP − x_CG|; the fin pair's 2 Q S C̄
/// sin 20° |x_fin − x_CG| times |cos α| (their effectiveness at incidence α; zero broadside);
/// T̄ |x_thr − x_CG|. The fins and the cold gas have none within [`MIN_ARM`] of the CG.
pub fn authority(fc: &FlightCondition) -> Authority {
    let arm = |x: f64| if (x - fc.x_cg).abs() < MIN_ARM { 0.0 } else { (x - fc.x_cg).abs() };
    Authority {
        tvc: fc.thrust.max(0.0) * TVC_MAX.sin() * (X_PIVOT - fc.x_cg).abs(),
        fins: 2.0 * fc.q.max(0.0) * FIN_AREA * FIN_C * FIN_MAX.sin() * arm(X_FIN) * fc.alpha.cos().abs().min(fc.beta.cos().abs()),
        rcs: RCS_THRUST * arm(X_RCS),
    }
}

/// Actuator commands for the plant's inputs of the same names.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorCommands {
    /// TVC deflections (β_y, β_z) [rad].
    pub tvc: [f64; 2],
    /// Fin deflections 1..4 [rad] (1, 2 the pitch pair; 3, 4 the yaw pair).
    pub fins: [f64; 4],
    /// Cold-gas commands (β_y, β_z) ∈ [−1, 1].
    pub rcs: [f64; 2],
}

/// The outcome of one allocation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Allocation {
    pub commands: ActuatorCommands,
    /// The moment the commands give (at the actuators' commanded positions, the fins' at
    /// `fin_positions`, over their undeflected moment) [N m].
    pub moment: [f64; 2],
    /// Where the fin pairs (pitch, yaw) are at the end of the step, at which the moment is
    /// counted [rad]: the commands where the fins get there in the step (`allocate_from`).
    pub fin_positions: [f64; 2],
    /// Which actuators are at a position limit.
    pub saturated_tvc: bool,
    pub saturated_fins: bool,
    pub saturated_rcs: bool,
}

impl Allocation {
    /// The commanded moment could not be given in full.
    pub fn short_of(&self, m: [f64; 2]) -> bool {
        let tol = 1e-3 * (m[0].hypot(m[1])).max(1.0);
        (self.moment[0] - m[0]).abs() > tol || (self.moment[1] - m[1]).abs() > tol
    }
}

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

enum Actuator {
    Tvc,
    Fins,
}

/// Share the moment `m` (M_y, M_z) [N m] among the actuators (see the module's doc), the fins
/// at their commands.
pub fn allocate(m: [f64; 2], fc: &FlightCondition) -> Allocation {
    allocate_fins_from(m, fc, None)
}

/// [`allocate`] for fins that are at `from` (pitch pair, yaw pair) [rad] and move for one step
/// `h` [s] at their rate limit ([`actuators::fin_servo`]): the fins are commanded where the moment
/// wants them, and the moment they give is counted where they get to in the step, what they
/// cannot give yet going on down the chain. Fins the chain does not use are commanded to neutral,
/// and their moment on the way there is counted.
pub fn allocate_from(m: [f64; 2], fc: &FlightCondition, from: [f64; 2], h: f64) -> Allocation {
    allocate_fins_from(m, fc, Some((from, h)))
}

fn allocate_fins_from(m: [f64; 2], fc: &FlightCondition, servo: Option<([f64; 2], f64)>) -> Allocation {
    let auth = authority(fc);
    let mut out = Allocation::default();
    let mut rest = m;
    let negligible = 1e-9 * m[0].hypot(m[1]);
    let order = if auth.tvc > auth.fins { [Actuator::Tvc, Actuator::Fins] } else { [Actuator::Fins, Actuator::Tvc] };
    let reached = |b: [f64; 2]| servo.map_or(b, |(from, h)| fin_servo(from, b, h));
    let increment = |b: [f64; 2]| fins_moment_increment(b, fc.q.max(0.0), fc.alpha, fc.beta, fc.x_cg);
    let mut fins_used = false;
    for actuator in order {
        if rest[0].hypot(rest[1]) <= negligible {
            break;
        }
        let got = match actuator {
            Actuator::Tvc if auth.tvc > 0.0 => {
                let (beta, got) = tvc_for(rest, fc.thrust.max(0.0), fc.x_cg);
                out.commands.tvc = beta;
                out.saturated_tvc = beta.iter().any(|b| b.abs() >= TVC_MAX - 1e-9);
                got
            }
            Actuator::Fins if auth.fins > 0.0 => {
                let (b, _) = fins_for(rest, fc.q.max(0.0), fc.alpha, fc.beta, fc.x_cg);
                out.commands.fins = [b[0], b[0], b[1], b[1]];
                out.saturated_fins = b.iter().any(|b| b.abs() >= FIN_MAX - 1e-9);
                out.fin_positions = reached(b);
                fins_used = true;
                increment(out.fin_positions)
            }
            _ => continue,
        };
        out.moment = add(out.moment, got);
        rest = sub(m, out.moment);
    }
    if !fins_used {
        out.fin_positions = reached([0.0; 2]);
        if out.fin_positions != [0.0; 2] {
            out.moment = add(out.moment, increment(out.fin_positions));
            rest = sub(m, out.moment);
        }
    }
    if auth.rcs > 0.0 && rest[0].hypot(rest[1]) > negligible {
        let (beta, got) = rcs_for(rest, fc.x_cg);
        out.commands.rcs = beta;
        out.saturated_rcs = beta.iter().any(|b| b.abs() >= 1.0 - 1e-12);
        out.moment = add(out.moment, got);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::actuators::{fins_moment, rcs_moment, tvc_moment};
    use super::*;

    /// The moment the commands give over the undeflected fins' (eqs. 16, 22, 24).
    fn given(a: &Allocation, fc: &FlightCondition) -> [f64; 2] {
        let c = &a.commands;
        let fins = sub(fins_moment([c.fins[0], c.fins[2]], fc.q, fc.alpha, fc.beta, fc.x_cg), fins_moment([0.0; 2], fc.q, fc.alpha, fc.beta, fc.x_cg));
        add(add(tvc_moment(fc.thrust, fc.x_cg, c.tvc), fins), rcs_moment(c.rcs, fc.x_cg))
    }

    /// The full vehicle at MECO: the fins 0.6 m and the thrusters 0.2 m from the CG are not used.
    #[test]
    fn actuators_next_to_the_cg_stay_neutral() {
        let fc = FlightCondition { q: 1.7e3, thrust: 0.0, x_cg: 11.12, alpha: -0.07, beta: 0.0 };
        let a = allocate([30e3, 0.0], &fc);
        assert_eq!(a.commands, ActuatorCommands::default());
        assert_eq!(a.moment, [0.0; 2]);
        assert_eq!(authority(&fc).total(), 0.0);
    }

    #[test]
    fn boostback_moment_goes_to_the_tvc_alone() {
        let fc = FlightCondition { q: 30.0, thrust: 600e3, x_cg: 4.45, alpha: 2.5, beta: 0.0 };
        let a = allocate([40e3, -20e3], &fc);
        assert!((a.moment[0] - 40e3).abs() < 1e-6 && (a.moment[1] + 20e3).abs() < 1e-6);
        assert_eq!(a.commands.rcs, [0.0; 2]);
        assert!(a.commands.fins.iter().all(|b| b.abs() < 1e-12) && !a.saturated_tvc);
        assert!((given(&a, &fc)[0] - 40e3).abs() < 1e-6);
    }

    #[test]
    fn recovery_coast_uses_the_fins_and_keeps_the_nozzle_centred() {
        // base first at 10 kPa, idle thrust: the fins' 130 kN m against the nozzle's 1 kN m
        let fc = FlightCondition { q: 10e3, thrust: 3e3, x_cg: 4.46, alpha: 3.0, beta: 0.02 };
        let a = allocate([50e3, 10e3], &fc);
        assert!(!a.short_of([50e3, 10e3]), "{a:?}");
        assert_eq!(a.commands.tvc, [0.0; 2]);
        let g = given(&a, &fc);
        assert!((g[0] - 50e3).abs() < 1.0 && (g[1] - 10e3).abs() < 1.0);
    }

    #[test]
    fn what_the_others_cannot_give_goes_to_the_cold_gas_and_saturation_is_reported() {
        // the second flip: 30 Pa, no thrust, a large pitch moment wanted
        let fc = FlightCondition { q: 30.0, thrust: 0.0, x_cg: 4.45, alpha: 1.0, beta: 0.0 };
        let a = allocate([-20e3, 0.0], &fc);
        assert!(a.saturated_fins && a.saturated_rcs && !a.saturated_tvc);
        assert!(a.short_of([-20e3, 0.0]));
        let auth = authority(&fc);
        assert!((given(&a, &fc)[0] - a.moment[0]).abs() < 1e-6);
        let fins_alone = given(&Allocation { commands: ActuatorCommands { fins: a.commands.fins, ..Default::default() }, ..a }, &fc);
        assert!((a.moment[0].abs() - (auth.rcs + fins_alone[0].abs())).abs() < 1e-6);
        // a moment the cold gas can give alone
        let small = allocate([-500.0, 300.0], &FlightCondition { q: 0.0, ..fc });
        assert!(!small.short_of([-500.0, 300.0]) && !small.saturated_rcs);
    }
}
