//! The in-flight estimates of the onboard model and their schedule: the wind from the air data
//! (`air_data`), the drag and lateral-force scales from the sensed specific force
//! (`drag_estimate`), each where its flag asks for it, sampled at every communication point from
//! the ballistic coast on (the descent into the atmosphere is where the accelerometer senses the
//! drag alone, engine off, so the recovery burn's first plans at h_s fly the drag the stage
//! meets, not the model's), and written into the `OnboardModel` the plans and commands share.

use crate::air_data::{AirData, WindEstimate, wind_sample};
use crate::descendo::model::{Nav, OnboardModel, nominal_lateral_force};
use crate::drag_estimate::{AeroScale, drag_scale_sample, lateral_scale_sample, model_drag};
use crate::phases::Phase;
use crate::unmodelled_acceleration::UnmodelledAcceleration;
use crate::vec3::norm;

/// The estimates and which of them are flown (`gui.wind_estimation`, `gui.drag_estimation`,
/// `gui.lift_estimation`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimates {
    pub wind: WindEstimate,
    pub drag: AeroScale,
    pub lift: AeroScale,
    /// What the onboard model leaves out of the sensed specific force, for the terminal law in
    /// closed attitude (crate::unmodelled_acceleration); sampled in the recovery burn.
    pub unmodelled: UnmodelledAcceleration,
    pub wind_on: bool,
    pub drag_on: bool,
    pub lift_on: bool,
}

/// Whether the estimates are sampled in `phase`: from the ballistic coast on.
pub fn scheduled(phase: Phase) -> bool {
    matches!(phase, Phase::BallisticCoast | Phase::RecoveryBurn)
}

impl Estimates {
    /// The model with the current estimates: the wind, the drag and lateral-force scales.
    pub fn apply(&self, model: &mut OnboardModel) {
        model.wind = self.wind.wind;
        model.drag_scale = self.drag.scale;
        model.lift_scale = self.lift.scale;
    }

    /// One sample from this communication point's air data and sensed specific force `f_rp`
    /// (RP axes, that of the interval ending here, flown with the thrust `thrust_cmd` [N]) over
    /// an interval of `h` seconds; `c_lr` RP → LP. The drag and lateral-force scales are measured
    /// against the wind-corrected model, so they need the wind estimate.
    #[allow(clippy::too_many_arguments)]
    pub fn update(&mut self, model: &mut OnboardModel, nav: &Nav, air: &AirData, f_rp: &[f64; 3], thrust_cmd: f64, c_lr: &[[f64; 3]; 3], h: f64) {
        if self.wind_on {
            self.wind.update(wind_sample(&nav.v, air, c_lr, model.pad_alt + nav.r[2].max(0.0)), h);
            model.wind = self.wind.wind;
        }
        if (self.drag_on || self.lift_on) && self.wind_on {
            let v_air = model.air_relative(&nav.v);
            let (alt, speed) = (model.pad_alt + nav.r[2].max(0.0), norm(&v_air));
            if self.drag_on {
                self.drag.update(drag_scale_sample(f_rp, thrust_cmd, nav.mass, air, c_lr, &v_air, model_drag(alt, speed, nav.mass)), h);
                model.drag_scale = self.drag.scale;
            }
            if self.lift_on {
                let nominal = |phi: f64| nominal_lateral_force(alt, speed, phi) / nav.mass;
                self.lift.update(lateral_scale_sample(f_rp, thrust_cmd, nav.mass, air, c_lr, &v_air, nominal), h);
                model.lift_scale = self.lift.scale;
            }
        }
    }

    /// The estimates flown, for the solver log: " [wind estimate (x, y) m/s] [drag scale s] …".
    pub fn summary(&self) -> String {
        let mut s = if self.wind_on && self.wind.initialised { format!(" [wind estimate ({:.1}, {:.1}) m/s]", self.wind.wind[0], self.wind.wind[1]) } else { String::new() };
        if self.drag_on && self.drag.initialised {
            s.push_str(&format!(" [drag scale {:.3}]", self.drag.scale));
        }
        if self.lift_on && self.lift.initialised {
            s.push_str(&format!(" [lift scale {:.3}]", self.lift.scale));
        }
        s
    }
}
