//! SI unit definitions for `<UnitDefinitions>`: every unit a variable uses is declared with its
//! SI base-unit exponents (FMI 2.0 §2.2.2). Only the units actually used are written.

/// Exponents of (kg, m, s, A, K, mol, cd, rad) and a factor to the SI base combination.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
}

const fn bu(kg: i32, m: i32, s: i32, k: i32, rad: i32, factor: f64) -> BaseUnit {
    BaseUnit { kg, m, s, a: 0, k, mol: 0, cd: 0, rad, factor }
}

/// The units this project's FMUs may use. A variable with a unit not listed here is refused
/// when the model description is built.
pub const KNOWN_UNITS: &[(&str, BaseUnit)] = &[
    ("1", bu(0, 0, 0, 0, 0, 1.0)),
    ("s", bu(0, 0, 1, 0, 0, 1.0)),
    ("1/s", bu(0, 0, -1, 0, 0, 1.0)),
    ("m", bu(0, 1, 0, 0, 0, 1.0)),
    ("m/s", bu(0, 1, -1, 0, 0, 1.0)),
    ("m/s2", bu(0, 1, -2, 0, 0, 1.0)),
    ("kg", bu(1, 0, 0, 0, 0, 1.0)),
    ("kg/s", bu(1, 0, -1, 0, 0, 1.0)),
    ("kg.m2", bu(1, 2, 0, 0, 0, 1.0)),
    ("N", bu(1, 1, -2, 0, 0, 1.0)),
    ("N/s", bu(1, 1, -3, 0, 0, 1.0)),
    ("N.m", bu(1, 2, -2, 0, 0, 1.0)),
    ("Pa", bu(1, -1, -2, 0, 0, 1.0)),
    ("W/m2", bu(1, 0, -3, 0, 0, 1.0)),
    ("K", bu(0, 0, 0, 1, 0, 1.0)),
    ("rad", bu(0, 0, 0, 0, 1, 1.0)),
    ("rad/s", bu(0, 0, -1, 0, 1, 1.0)),
    ("rad/s2", bu(0, 0, -2, 0, 1, 1.0)),
    ("deg", bu(0, 0, 0, 0, 1, std::f64::consts::PI / 180.0)),
    ("deg/s", bu(0, 0, -1, 0, 1, std::f64::consts::PI / 180.0)),
    ("km", bu(0, 1, 0, 0, 0, 1000.0)),
];

pub fn lookup(name: &str) -> Option<BaseUnit> {
    KNOWN_UNITS.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}
