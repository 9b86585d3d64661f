//! A share of a campaign's trials (`--shard K/N`), so one campaign runs as many batch jobs.

use screwdriver::{Result, TaskError};
use serde::{Deserialize, Serialize};

/// The share `index`/`count` of a campaign's trials: those whose index is `index` modulo
/// `count` (`--shard K/N`, K in 0..N). Trial indices, and so seeds, are the whole campaign's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, in 0..count.
    pub index: usize,
    /// N, at least 1.
    pub count: usize,
}

impl Shard {
    /// Whether trial `trial` is this shard's.
    pub fn holds(&self, trial: usize) -> bool {
        trial % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = TaskError;

    /// `K/N` with N >= 1 and K < N.
    fn from_str(s: &str) -> Result<Self> {
        let bad = |reason: String| TaskError::Invalid {
            name: "--shard",
            reason,
        };
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| bad(format!("{s:?} is not K/N (for example 0/4)")))?;
        let parse = |v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| bad(format!("{s:?}: {v:?} is not a whole number")))
        };
        let (index, count) = (parse(k)?, parse(n)?);
        if count == 0 || index >= count {
            return Err(bad(format!("{s:?}: need N >= 1 and K in 0..N")));
        }
        Ok(Self { index, count })
    }
}
