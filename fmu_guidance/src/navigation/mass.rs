//! The onboard mass estimate (spec/plant.md §11b: there is no mass sensor): the mass at the start
//! less the integrated commanded propellant flow at the onboard Isp, ṁ = −T_cmd / (Isp g₀)
//! (eq. 17 with the guidance's own command and its engine data, never the plant's true mass).

use fmu_plant::propulsion::mass_flow;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassEstimate {
    pub mass: f64,
    /// The lowest mass the estimate may reach (the dry stage) [kg].
    pub floor: f64,
}

impl MassEstimate {
    /// The estimate after dt seconds at the commanded thrust [N], Isp [s].
    pub fn burn(&mut self, thrust_cmd: f64, isp: f64, dt: f64) {
        if thrust_cmd > 0.0 && dt > 0.0 && isp > 0.0 {
            self.mass = (self.mass + mass_flow(thrust_cmd, isp) * dt).max(self.floor);
        }
    }

    /// The payload released at separation [kg].
    pub fn release(&mut self, payload: f64) {
        self.mass = (self.mass - payload).max(self.floor);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 600 kN for 30 s at Isp 280 s: 6555.3 kg (eq. 17 by hand: 600e3·30/(280·9.80665)).
    #[test]
    fn the_boostback_burns_its_propellant_at_the_onboard_isp() {
        let mut m = MassEstimate { mass: 20_000.0, floor: 2_750.0 };
        for _ in 0..3000 {
            m.burn(600e3, 280.0, 0.01);
        }
        assert!((20_000.0 - m.mass - 6_555.3).abs() < 0.1, "{}", m.mass);
        m.burn(1e9, 280.0, 1.0);
        assert_eq!(m.mass, 2_750.0);
    }
}
