//! Prints the base-first controllability table of RlvPlant's documentation page
//! (fmu_plant::controllability): the incidence the fins and the cold gas trim with their whole
//! and with half their authority, nominal and at the adverse dispersion corners.
//!
//!   cargo run --release -p fmu_plant --example base_first_trim

use fmu_plant::aerodynamics::tables::AeroData;
use fmu_plant::controllability::{corners, shown, trim_table};
use fmu_plant::vehicle::DRY_STAGE;

fn main() {
    println!("incidence held base first [deg], whole / half of the fins' and cold gas's authority (x_CG = {} m)", DRY_STAGE.h_cg);
    print!("{:>5} {:>7}", "Mach", "Q [kPa]");
    for (name, _) in corners() {
        print!(" {name:>15}");
    }
    println!();
    for row in trim_table(&AeroData::shipped()) {
        print!("{:>5} {:>7}", row.mach, row.q / 1e3);
        for (whole, half) in &row.held {
            print!(" {:>15}", format!("{} / {}", shown(*whole), shown(*half)));
        }
        println!();
    }
}
