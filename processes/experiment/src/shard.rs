//! Shares of one experiment for machines that run apart (a Slurm job array, a Kubernetes
//! Indexed Job): `--shard K/N` runs every N-th trial of the plan from the K-th on, so the shares
//! are disjoint, cover the plan, and deal objects, methods and the study's long runs evenly.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// The K-th of N shares of a plan (1-based, as job arrays count).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// Which share, 1..=count.
    pub index: u32,
    /// How many shares.
    pub count: u32,
}

impl Shard {
    /// Whether the trial at `position` (0-based, in plan order) belongs to this share.
    pub fn holds(&self, position: usize) -> bool {
        position % self.count as usize == (self.index - 1) as usize
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `K/N` with 1 <= K <= N.
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not K/N (e.g. 3/8)"))?;
        let number = |part: &str, what| {
            part.trim()
                .parse::<u32>()
                .map_err(|_| format!("`{s}`: {what} `{part}` is not a whole number"))
        };
        let (index, count) = (number(k, "K")?, number(n, "N")?);
        if count == 0 || index == 0 || index > count {
            return Err(format!(
                "`{s}`: K must be between 1 and N, and N at least 1"
            ));
        }
        Ok(Self { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_k_of_n_and_refuses_what_is_not_one() {
        assert_eq!("2/5".parse(), Ok(Shard { index: 2, count: 5 }));
        assert_eq!(Shard { index: 2, count: 5 }.to_string(), "2/5");
        for bad in ["3", "0/2", "3/2", "1/0", "a/2", "1/b", "-1/2"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn the_shares_are_disjoint_and_cover_every_position() {
        let count = 3;
        for position in 0..20 {
            let owners = (1..=count)
                .filter(|&index| Shard { index, count }.holds(position))
                .count();
            assert_eq!(owners, 1, "position {position}");
        }
    }
}
