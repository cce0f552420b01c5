//! The attitude law's design figures: bandwidth and loop margins at the scheduling points.
//!   cargo run --release -p fmu_control --example control_design
use fmu_control::attitude_control::{Settings, design};

fn main() {
    for h in [0.01, 0.005, 0.02] {
        println!("{}", design::design_table(&Settings::default(), h));
    }
    let s = Settings::default();
    for p in design::scheduling_points() {
        let a = p.aero_stiffness();
        let lo = design::margins(&p, &s, 0.01, 0.5 * a);
        let hi = design::margins(&p, &s, 0.01, 1.5 * a);
        println!("{}: stiffness ×0.5 PM {:.1}° GM {:.1} dB; ×1.5 PM {:.1}° GM {:.1} dB", p.name, lo.phase_margin_deg, lo.gain_margin_db, hi.phase_margin_deg, hi.gain_margin_db);
    }
    println!("\n{}", design::dispersed_table(&s, 0.01));
}

