//! The typed values of `zupt montecarlo`'s flags: comma-separated lists, the stance source and
//! the shard, parsed at the edge (clap calls their `FromStr`), so that the experiment is built
//! from checked values and an error names the flag and the value.

use serde::{Deserialize, Serialize};
use std::str::FromStr;
use zupt_core::detector::DetectorKind;

/// A comma-separated list of values (`--variants 1,2,4`, `--rate 250,1000`).
///
/// ```
/// use zupt::montecarlo::List;
/// let l: List<f64> = "250, 1000".parse().unwrap();
/// assert_eq!(l.0, [250.0, 1000.0]);
/// assert_eq!("1,x".parse::<List<u8>>().unwrap_err(), "`x` is not valid");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct List<T>(pub Vec<T>);

impl<T: FromStr> FromStr for List<T> {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        s.split(',')
            .map(|x| {
                let x = x.trim();
                x.parse::<T>().map_err(|_| format!("`{x}` is not valid"))
            })
            .collect::<Result<Vec<T>, String>>()
            .map(List)
    }
}

/// Where a Monte Carlo trial's stance comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum McStance {
    /// The estimator's default detector (`--stance adaptive`).
    #[default]
    Adaptive,
    /// The paper's SHOE at the experiment's `detector_threshold`.
    Shoe,
    /// The simulator's foot-flat truth.
    Truth,
}

impl McStance {
    /// The estimator's detector for it.
    pub fn detector(self) -> DetectorKind {
        match self {
            McStance::Adaptive => DetectorKind::Adaptive,
            McStance::Shoe => DetectorKind::Shoe,
            McStance::Truth => DetectorKind::External,
        }
    }

    /// Its name in flags, TOML and `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            McStance::Adaptive => "adaptive",
            McStance::Shoe => "shoe",
            McStance::Truth => "truth",
        }
    }
}

impl std::fmt::Display for McStance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for McStance {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "adaptive" => Ok(McStance::Adaptive),
            "shoe" => Ok(McStance::Shoe),
            "truth" => Ok(McStance::Truth),
            _ => Err(format!("`{s}`: adaptive, shoe or truth")),
        }
    }
}

/// One shard `I/N` of an experiment: the trials with index ≡ I (mod N).
///
/// ```
/// use zupt::montecarlo::Shard;
/// assert_eq!("1/4".parse::<Shard>().unwrap(), Shard::new(1, 4).unwrap());
/// assert_eq!("3/2".parse::<Shard>().unwrap_err(), "need 0 <= I < N");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// The whole experiment (`0/1`).
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// Unless 0 ≤ `index` < `count`.
    pub fn new(index: usize, count: usize) -> Result<Self, String> {
        if count == 0 || index >= count {
            return Err("need 0 <= I < N".into());
        }
        Ok(Shard { index, count })
    }
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (i, n) = s.split_once('/').ok_or("I/N, two whole numbers")?;
        let num = |x: &str| {
            x.trim()
                .parse::<usize>()
                .map_err(|_| "I/N, two whole numbers".to_string())
        };
        Shard::new(num(i)?, num(n)?)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// As `I/N`, the form `run.json` has always had.
impl Serialize for Shard {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}
