//! Small helpers shared by tests, sweeps and the command line.

/// SplitMix64: a tiny, well-mixed PRNG for reproducible random sweeps and tests.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    seed: u64,
    state: u64,
}

impl SplitMix64 {
    /// A generator from an explicit seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { seed, state: seed }
    }

    /// A generator seeded from the clock (tests print the seed so a failure can be replayed),
    /// or from `ROTORSWEEP_SEED` when set.
    pub fn from_time() -> Self {
        if let Some(seed) = std::env::var("ROTORSWEEP_SEED")
            .ok()
            .and_then(|s| s.parse().ok())
        {
            return Self::new(seed);
        }
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0x5eed);
        Self::new(nanos)
    }

    /// The seed this generator started from.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Next 64 random bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Uniform integer in [0, n).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n.max(1)
    }
}

/// Formats a float for CSV/key=value output: shortest round-trip form, `NaN` for NaN.
pub fn fmt_f64(x: f64) -> String {
    if x.is_nan() {
        "NaN".to_string()
    } else {
        format!("{x:?}")
    }
}

/// A number in the short form of messages: plain in [1e-3, 1e6) (`0.0008`, `12039`), else in
/// exponent form (`1e300`, `5e-6`), always the shortest text that reads back as `x`.
pub fn short(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-3..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
