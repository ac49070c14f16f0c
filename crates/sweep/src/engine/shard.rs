//! Shards: shard K of N runs one contiguous block of the sweep's cases.

use model::error::Error;
use std::ops::Range;

/// Shard K of N (0-based): the contiguous case range `[K*n/N, (K+1)*n/N)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard (0 <= k < n).
    pub k: u64,
    /// Number of shards.
    pub n: u64,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(s: &str) -> Result<Self, Error> {
        let bad = || {
            Error::Input(format!(
                "--shard {s}: must be K/N with whole numbers 0 <= K < N (K is 0-based)"
            ))
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: u64 = k.trim().parse().map_err(|_| bad())?;
        let n: u64 = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// This shard's cases among `n_cases`.
    pub fn range(&self, n_cases: u64) -> Range<u64> {
        let at = |k: u64| (k as u128 * n_cases as u128 / self.n as u128) as u64;
        at(self.k)..at(self.k + 1)
    }

    /// `K/N`.
    pub fn label(&self) -> String {
        format!("{}/{}", self.k, self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `K/N` parses with 0 <= K < N only, and the shards' ranges tile the cases.
    #[test]
    fn parse_and_tile() {
        for bad in ["2/2", "1/0", "a/2", "1", "-1/2"] {
            let e = Shard::parse(bad).expect_err(bad);
            assert!(e.to_string().contains(&format!("--shard {bad}")), "{e}");
        }
        let mut next = 0;
        for k in 0..3 {
            let s = Shard::parse(&format!("{k}/3")).expect("valid");
            assert_eq!(s.label(), format!("{k}/3"));
            let r = s.range(10);
            assert_eq!(r.start, next);
            next = r.end;
        }
        assert_eq!(next, 10);
    }
}
