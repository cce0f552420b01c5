//! The benchmark's one random-number generator: the Dryden gust fields (environment::wind) and
//! the sensor errors (sensors) draw from it, each from its own seeded stream, so a seed gives the
//! same values on every machine and release (the stream is part of the contract, published in the
//! plant's documentation).

/// xoshiro256** seeded by SplitMix64 (Blackman & Vigna): our own reproducible generator.
#[derive(Debug, Clone, PartialEq)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    pub fn new(seed: u64) -> Rng {
        let mut z = seed;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^ (x >> 31)
        };
        Rng { s: [next(), next(), next(), next()] }
    }
    /// The generator's state, for an FMU state to save and restore.
    pub fn state(&self) -> [u64; 4] {
        self.s
    }
    /// The generator at a saved state (`None`: the all-zero state, which xoshiro never leaves).
    pub fn from_state(s: [u64; 4]) -> Option<Rng> {
        (s != [0; 4]).then_some(Rng { s })
    }
    pub fn next_u64(&mut self) -> u64 {
        let r = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        r
    }
    /// Uniform in (0, 1].
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }
    /// Standard normal variate (Box–Muller, cosine branch).
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The first five standard normal variates of `Rng::new(1)`, computed by an independent Python
/// port of SplitMix64 + xoshiro256** + Box–Muller (documented for users who regenerate fields).
pub const FIRST_FIVE_SEED_1: [f64; 5] = [-0.8327414344656705, -0.8173209811151119, 0.526584783936069, -1.688119449439721, -0.5059954248886155];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_variates_have_unit_variance() {
        let mut r = Rng::new(42);
        let xs: Vec<f64> = (0..200_000).map(|_| r.normal()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.01, "{mean} {var}");
    }

    /// The generator's stream is part of the benchmark's contract (same seed → same gusts on
    /// every machine and release): the first normal variates of seed 1, published in the docs.
    #[test]
    fn published_stream_of_seed_1() {
        let mut r = Rng::new(1);
        let first: Vec<f64> = (0..5).map(|_| r.normal()).collect();
        let published = [FIRST_FIVE_SEED_1[0], FIRST_FIVE_SEED_1[1], FIRST_FIVE_SEED_1[2], FIRST_FIVE_SEED_1[3], FIRST_FIVE_SEED_1[4]];
        assert_eq!(first, published);
    }

    #[test]
    fn a_saved_state_continues_the_stream() {
        let mut r = Rng::new(7);
        r.normal();
        let mut copy = Rng::from_state(r.state()).unwrap();
        assert_eq!((0..10).map(|_| r.next_u64()).collect::<Vec<_>>(), (0..10).map(|_| copy.next_u64()).collect::<Vec<_>>());
        assert!(Rng::from_state([0; 4]).is_none());
    }
}
