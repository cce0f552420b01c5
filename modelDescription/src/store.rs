//! The value store of one instance: every declared variable's current value, one array per base
//! type, indexed by the slot the declaration assigned. Models read inputs and parameters and write
//! outputs through typed handles; the adapter's get/set dispatch works on the same arrays.

use crate::variables::{BooleanVar, IntegerVar, RealVar, Start, StringVar, Variable};

#[derive(Debug, Clone, PartialEq)]
pub struct Store {
    pub(crate) reals: Vec<f64>,
    pub(crate) integers: Vec<i32>,
    pub(crate) booleans: Vec<bool>,
    pub(crate) strings: Vec<String>,
}

impl Store {
    /// All variables at their start values; calculated variables start at 0 / false / "".
    pub fn from_starts(vars: &[Variable], counts: [usize; 4]) -> Store {
        let mut s = Store {
            reals: vec![0.0; counts[0]],
            integers: vec![0; counts[1]],
            booleans: vec![false; counts[2]],
            strings: vec![String::new(); counts[3]],
        };
        for v in vars {
            match &v.start {
                Some(Start::Real(x)) => s.reals[v.slot] = *x,
                Some(Start::Integer(x)) => s.integers[v.slot] = *x,
                Some(Start::Boolean(x)) => s.booleans[v.slot] = *x,
                Some(Start::String(x)) => s.strings[v.slot] = x.clone(),
                None => {}
            }
        }
        s
    }

    #[inline]
    pub fn real(&self, h: RealVar) -> f64 {
        self.reals[h.0]
    }
    #[inline]
    pub fn set_real(&mut self, h: RealVar, v: f64) {
        self.reals[h.0] = v;
    }
    #[inline]
    pub fn integer(&self, h: IntegerVar) -> i32 {
        self.integers[h.0]
    }
    #[inline]
    pub fn set_integer(&mut self, h: IntegerVar, v: i32) {
        self.integers[h.0] = v;
    }
    #[inline]
    pub fn boolean(&self, h: BooleanVar) -> bool {
        self.booleans[h.0]
    }
    #[inline]
    pub fn set_boolean(&mut self, h: BooleanVar, v: bool) {
        self.booleans[h.0] = v;
    }
    pub fn string(&self, h: StringVar) -> &str {
        &self.strings[h.0]
    }
    pub fn set_string(&mut self, h: StringVar, v: &str) {
        self.strings[h.0] = v.to_string();
    }
}
