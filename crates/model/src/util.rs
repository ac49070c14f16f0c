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

/// A number for people (stdout and stderr lines of every command, REPORT.md): at most 6
/// significant digits (`x` rounded as `{:.5e}` prints it), in the [`short`] form, so that
/// `11817.3828125` prints as `11817.4`, `0.8500000000000001` as `0.85` and `12039.0` as
/// `12039`. Files (CSV, JSON, TOML) and the `key=value` metric lines of `simulate` and
/// `linear` keep full precision ([`fmt_f64`]).
pub fn sig(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return short(x);
    }
    let rounded: f64 = format!("{x:.5e}").parse().unwrap_or(x);
    short(rounded)
}

/// A value as a file writes it (a `cases.csv` cell), for people: a number through [`sig`],
/// any other text (a word, `NaN` as written) as it is.
pub fn sig_text(s: &str) -> String {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() => sig(x),
        _ => s.to_string(),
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

#[cfg(test)]
mod tests {
    use super::sig;

    /// People's numbers: 6 significant digits, no float noise, the short form.
    #[test]
    fn sig_drops_float_noise() {
        for (x, want) in [
            (11817.3828125, "11817.4"),
            (11817.9931640625, "11818"),
            (0.8500000000000001, "0.85"),
            (0.1 + 0.2, "0.3"),
            (12039.0, "12039"),
            (148000.0, "148000"),
            (1234567.0, "1.23457e6"),
            (-20.0, "-20"),
            (5.2e-5, "5.2e-5"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
        ] {
            println!("{x:?} -> {} (want {want})", sig(x));
            assert_eq!(sig(x), want);
        }
    }
}
