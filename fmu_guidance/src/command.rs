//! The attitude-and-thrust command that the phase sequencer and DESCENDO both produce.

use std::f64::consts::PI;

/// An attitude-and-thrust command, angles relative to the LP frame (eq. 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub thrust: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub separation: bool,
}

/// The prograde pitch: the body axis along the LP-frame velocity (α_eff = 0), the retrograde
/// pitch of the reversed velocity, unwrapped towards `near`.
pub fn prograde_pitch(v_lp: [f64; 3], near: f64) -> f64 {
    retrograde_pitch(v_lp.map(|x| -x), near)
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
