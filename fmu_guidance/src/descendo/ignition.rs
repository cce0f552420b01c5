//! Coast arcs and ignitions (spec/descendo.md §7) for an engine that cannot throttle below a
//! realistic minimum thrust (DESIGN.md §6): where the relaxed plan (minimum thrust 0) burns, which
//! burn windows the lossless stage may fly, and which of its burns the engine is in. DRL's
//! re-entry burn, cut-off and landing burn (DESIGN.md §5) are two windows; RTLS flies one.

use super::socp::{BurnSchedule, Trajectory};
use crate::vec3::norm;

/// At or above this planned minimum thrust [N] the engine cannot idle through the coast (DESIGN.md
/// §6: the default 3 kN acts as a coast; a realistic ≥ 60 kN does not), and DESCENDO plans coast
/// arcs and ignitions. Assumed: 10 kN, 0.2 m/s² on the 5 t stage.
pub const IGNITION_LOGIC_THRUST_MIN: f64 = 10e3;

/// Burns the recovery may light. Assumed: two, DRL's re-entry burn and landing burn (DESIGN.md
/// §5); a third restart buys nothing on our missions (the relaxed plans have at most two burns).
pub const MAX_RECOVERY_BURNS: u32 = 2;

/// Shortest coast between two burns [s]; a shorter gap in the relaxed plan is burnt through at
/// the minimum thrust. Assumed: a restart costs a chill-down and spin-up of a few seconds, and a
/// gap of one or two nodes (2–4 s at N = 50 from h_s) is the relaxed plan's rounding, not a coast.
pub const MIN_COAST_S: f64 = 6.0;

/// A node burns when its planned thrust exceeds half the minimum thrust (spec/descendo.md §7).
fn burning(tr: &Trajectory, thrust_min: f64, k: usize) -> bool {
    norm(&tr.w[k]) * tr.mass[k] > 0.5 * thrust_min
}

/// Ignition node of a relaxed-stage trajectory (spec/descendo.md §7, step 2): the first node of
/// the last window of nodes whose thrust exceeds half the minimum thrust (0 when none does).
pub fn ignition_node(tr: &Trajectory, thrust_min: f64) -> usize {
    let Some(last) = (0..tr.w.len()).rev().find(|&k| burning(tr, thrust_min, k)) else { return 0 };
    (0..=last).rev().take_while(|&k| burning(tr, thrust_min, k)).last().unwrap_or(0)
}

/// The relaxed plan's burn windows (half-open node ranges, in time order): the nodes that burn,
/// with coasts shorter than MIN_COAST_S burnt through.
pub fn relaxed_burn_windows(tr: &Trajectory, thrust_min: f64) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for k in (0..tr.w.len()).filter(|&k| burning(tr, thrust_min, k)) {
        match out.last_mut() {
            Some(w) if tr.t[k] - tr.t[w.1 - 1] < MIN_COAST_S => w.1 = k + 1,
            _ => out.push((k, k + 1)),
        }
    }
    out
}

/// The burn schedule of the lossless stage from a relaxed plan (spec/descendo.md §7 generalised
/// to several burns): the relaxed plan's windows, the last one the landing burn to touchdown.
/// `windows_left`: the burns the engine may still fly in this horizon, counting the one it is in
/// when `lit`; `lit`: the engine burns now, so the first window starts at node 0 (a relaxed plan
/// that coasts from now cuts the engine at node 0). More windows than allowed: with two or more,
/// the earlier windows merge into one burn before the landing burn; with one, the spec's single
/// ignition at the last window (burning from now when lit).
pub fn burn_schedule(tr: &Trajectory, thrust_min: f64, windows_left: u32, lit: bool) -> BurnSchedule {
    let nodes = tr.w.len();
    let mut w = relaxed_burn_windows(tr, thrust_min);
    if w.is_empty() {
        return BurnSchedule::always(nodes);
    }
    // The landing burn flies to touchdown and spans at least the last interval (the lossless
    // problem's final velocity and pointing rows act on its last two nodes): a relaxed plan that
    // burns only at its last node (seen at N = 25 from the RTLS h_s state: [(0, 1), (24, 25)]) gets
    // the last two.
    if let Some(last) = w.last_mut() {
        *last = (last.0.min(nodes.saturating_sub(2)), nodes);
    }
    if lit && w[0].0 > 0 {
        w.insert(0, (0, 1));
    }
    let landing = *w.last().unwrap();
    let w = match windows_left {
        _ if w.len() as u32 <= windows_left.max(1) => w,
        0 | 1 if lit => vec![(0, nodes)],
        0 | 1 => vec![landing],
        _ => vec![(w[0].0, w[w.len() - 2].1), landing],
    };
    BurnSchedule::windows(nodes, &w)
}

/// The schedule with its landing burn starting at node `k` instead (the ignition-node search
/// below h_P); the earlier windows are kept, and a landing burn reaching back into them merges
/// with them (from node 0: burning throughout).
pub fn with_landing_burn_from(schedule: &BurnSchedule, k: usize) -> BurnSchedule {
    let mut w = schedule.burn_windows();
    let nodes = schedule.nodes();
    match w.last_mut() {
        Some(last) => last.0 = k.min(nodes - 2),
        None => w.push((k.min(nodes - 2), nodes)),
    }
    BurnSchedule::windows(nodes, &w)
}

/// Which burn the engine is in (coast-arc planning). The commands follow the plan (engine off
/// where it plans less than half the minimum thrust), so the state only counts the burns the
/// guidance has committed to.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Burns {
    /// Ignitions committed so far (the engine is lit within the guidance period of each).
    pub lit: u32,
    /// The landing burn is committed: the engine burns to touchdown.
    pub landing: bool,
}

impl Burns {
    /// Burn windows the lossless stage may still fly, counting the one the engine is in.
    pub fn windows_left(&self, burning_now: bool) -> u32 {
        MAX_RECOVERY_BURNS.saturating_sub(self.lit) + burning_now as u32
    }

    /// Record an accepted plan: an ignition within the guidance period is committed, and once the
    /// burn the engine is in (or lights) is the plan's last window, it is the landing burn.
    /// Returns the committed ignition time, if any.
    pub fn commit(&mut self, schedule: &BurnSchedule, times: &[f64], t_now: f64, period: f64, burning_now: bool) -> Option<f64> {
        let windows = schedule.burn_windows();
        let &(start, _) = windows.first()?;
        let mut ignition = None;
        if !burning_now && times[start] - t_now < period {
            self.lit += 1;
            ignition = Some(times[start]);
        }
        if windows.len() == 1 && (burning_now || ignition.is_some()) {
            self.landing = true;
        }
        ignition
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trajectory whose thrust at node k is `kn[k]` kN on a 1 t stage, one node per 2 s.
    fn profile(kn: &[f64]) -> Trajectory {
        Trajectory {
            t: (0..kn.len()).map(|k| 2.0 * k as f64).collect(),
            r: vec![[0.0; 3]; kn.len()],
            v: vec![[0.0; 3]; kn.len()],
            mass: vec![1000.0; kn.len()],
            w: kn.iter().map(|t| [0.0, 0.0, t * 1e3 / 1000.0]).collect(),
            sigma: kn.iter().map(|t| t * 1e3 / 1000.0).collect(),
            lift: vec![[0.0; 3]; kn.len()],
            virtual_control: 0.0,
        }
    }

    /// The closed-loop DRL relaxed plan at h_s with 60 kN (nodes 12–20 and 37–49 above 30 kN) has
    /// this shape: a re-entry burn, a 30 s coast, a landing burn.
    fn reentry_coast_landing() -> Trajectory {
        let mut kn = vec![0.0; 50];
        kn[12..21].iter_mut().for_each(|t| *t = 200.0);
        kn[37..50].iter_mut().for_each(|t| *t = 150.0);
        kn[25] = 20.0; // below half the minimum: a coast node
        profile(&kn)
    }

    #[test]
    fn burn_windows_of_a_relaxed_plan() {
        let tr = reentry_coast_landing();
        assert_eq!(relaxed_burn_windows(&tr, 60e3), vec![(12, 21), (37, 50)]);
        assert_eq!(ignition_node(&tr, 60e3), 37);
        // a one-node (2 s) gap is burnt through, a three-node (6 s) one is a coast
        let mut kn = vec![100.0; 20];
        kn[5] = 0.0;
        kn[10..13].iter_mut().for_each(|t| *t = 0.0);
        assert_eq!(relaxed_burn_windows(&profile(&kn), 60e3), vec![(0, 10), (13, 20)]);
        // a relaxed plan burning at its last node only: the landing burn spans the last interval
        let mut kn = vec![0.0; 25];
        kn[0] = 100.0;
        kn[24] = 100.0;
        assert_eq!(burn_schedule(&profile(&kn), 60e3, 2, false).burn_windows(), vec![(0, 1), (23, 25)]);
        // never above half the minimum: burn from now
        assert_eq!(burn_schedule(&profile(&[10.0; 10]), 60e3, 2, false).burn_windows(), vec![(0, 10)]);
    }

    #[test]
    fn schedules_from_unlit_to_the_landing_burn() {
        let tr = reentry_coast_landing();
        // unlit, two burns left: re-entry burn, cut-off, landing burn
        assert_eq!(burn_schedule(&tr, 60e3, 2, false).burn_windows(), vec![(12, 21), (37, 50)]);
        // after the cut-off, one burn left: the spec's single ignition at the last window
        assert_eq!(burn_schedule(&tr, 60e3, 1, false).burn_windows(), vec![(37, 50)]);
        // lit, with only the burn it is in left: burn through to touchdown
        assert_eq!(burn_schedule(&tr, 60e3, 1, true).burn_windows(), vec![(0, 50)]);
        // lit with a landing burn left, where the relaxed plan coasts to its re-entry burn: burn
        // on through it (one restart is left, for the landing burn)
        assert_eq!(burn_schedule(&tr, 60e3, 2, true).burn_windows(), vec![(0, 21), (37, 50)]);
        // lit, where the relaxed plan coasts to the landing burn: cut off at node 0
        let mut kn = vec![0.0; 50];
        kn[37..50].iter_mut().for_each(|t| *t = 150.0);
        assert_eq!(burn_schedule(&profile(&kn), 60e3, 2, true).burn_windows(), vec![(0, 1), (37, 50)]);
        // three windows, two allowed: the earlier ones merge
        let mut kn = vec![0.0; 50];
        for r in [3..6, 15..18, 40..50] {
            kn[r].iter_mut().for_each(|t| *t = 100.0);
        }
        assert_eq!(burn_schedule(&profile(&kn), 60e3, 2, false).burn_windows(), vec![(3, 18), (40, 50)]);
    }

    #[test]
    fn ignitions_are_counted_and_the_last_burn_is_the_landing_burn() {
        let tr = reentry_coast_landing();
        let mut b = Burns::default();
        let two = burn_schedule(&tr, 60e3, b.windows_left(false), false);
        // the re-entry ignition 24 s ahead is not committed; 0.5 s ahead it is
        assert_eq!(b.commit(&two, &tr.t, 0.0, 1.0, false), None);
        assert_eq!(b.commit(&two, &tr.t, 23.5, 1.0, false), Some(24.0));
        assert_eq!(b, Burns { lit: 1, landing: false });
        // burning: the re-entry burn and the landing burn are still both allowed
        assert_eq!(b.windows_left(true), 2);
        // cut off: one left; its ignition commits the landing burn
        assert_eq!(b.windows_left(false), 1);
        let one = burn_schedule(&tr, 60e3, 1, false);
        assert_eq!(b.commit(&one, &tr.t, 73.8, 1.0, false), Some(74.0));
        assert_eq!(b, Burns { lit: 2, landing: true });
        // a burn that becomes the plan's only window is the landing burn
        let mut c = Burns { lit: 1, landing: false };
        assert_eq!(c.commit(&BurnSchedule::always(50), &tr.t, 30.0, 1.0, true), None);
        assert!(c.landing);
    }
}
