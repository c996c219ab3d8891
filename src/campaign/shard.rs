//! Shards of a campaign: which case indices one of N machines (or batches) runs.

use std::fmt;
use std::str::FromStr;

/// Shard `index` of `count`: the cases `index, index + count, index + 2 count, ...`
/// (`index` from 0). Every case is in exactly one shard of a given `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard's position, from 0, below `count`.
    pub index: usize,
    /// How many shards the campaign is cut into.
    pub count: usize,
}

impl Shard {
    /// The one shard that holds every case.
    pub const ALL: Self = Self { index: 0, count: 1 };

    /// Shard `index` of `count`, or why it is none (`count` is 0 or `index >= count`).
    pub fn new(index: usize, count: usize) -> Result<Self, String> {
        if index < count {
            Ok(Self { index, count })
        } else {
            Err(format!("shard {index}/{count}: needs 0 <= K < N"))
        }
    }

    /// The case indices of this shard among `total` cases, ascending.
    pub fn indices(self, total: usize) -> impl Iterator<Item = usize> {
        (self.index..total).step_by(self.count)
    }

    /// How many of `total` cases the shard holds.
    pub fn len(self, total: usize) -> usize {
        total.saturating_sub(self.index).div_ceil(self.count)
    }

    /// Whether the shard holds none of `total` cases.
    pub fn is_empty(self, total: usize) -> bool {
        self.len(total) == 0
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `K/N`, as `ftc campaign --shard K/N` takes it.
    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("`{text}` is not K/N with 0 <= K < N");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        Self::new(k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?).map_err(|_| bad())
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_cases() {
        let total = 23;
        let mut seen = vec![0; total];
        for k in 0..5 {
            let shard: Shard = format!("{k}/5").parse().unwrap();
            assert_eq!(shard.indices(total).count(), shard.len(total));
            for i in shard.indices(total) {
                seen[i] += 1;
            }
        }
        assert!(seen.iter().all(|&n| n == 1), "{seen:?}");
        assert_eq!(Shard::ALL.indices(3).collect::<Vec<_>>(), [0, 1, 2]);
        assert_eq!("2/3".parse::<Shard>().unwrap().indices(8).collect::<Vec<_>>(), [2, 5]);
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!(Shard::new(4, 5).unwrap().len(3), 0);
        assert_eq!(Shard::new(1, 2).unwrap().to_string(), "1/2");
    }
}
