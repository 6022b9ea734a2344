//! A session's settings as checked values. Each has one constructor that
//! refuses what it cannot use, with the words every door shows (the CLI's
//! flags and Python's arguments call it; a host puts its own name for the
//! setting in front); nothing is brought into range silently.

use std::fmt;
use std::str::FromStr;

use crate::clock::{DEFAULT_MAX_GAP, MAX_GAP_LIMIT};
use crate::output::xml::Dialect;

/// Default frame rate for frames without `t`, per second.
pub const DEFAULT_RATE_HZ: f64 = 10.0;

/// The highest fixed tick rate (`--tick-rate`), per second.
pub const MAX_TICK_RATE_HZ: f64 = 1000.0;

/// A setting that cannot be used, and why: the words follow the name of
/// the setting (`--rate must be ...`, `rate must be ...`).
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigError {
    /// A frame rate that is not a positive number.
    Rate(f64),
    /// A largest time jump outside (0, 3,600] seconds (`MAX_GAP_LIMIT`).
    MaxGap(f64),
    /// A fixed tick rate outside (0, 1,000] a second (`MAX_TICK_RATE_HZ`).
    TickRate(f64),
    /// Text that is not a number, for a setting that is one.
    NotANumber(String),
    /// A dialect that is neither `bml` nor `robin`.
    Dialect(String),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Rate(hz) => write!(f, "must be a positive number of frames per second, not {hz}"),
            ConfigError::MaxGap(s) => write!(f, "must be a number of seconds in (0, {MAX_GAP_LIMIT}], not {s}"),
            ConfigError::TickRate(hz) => {
                write!(f, "must be a number of ticks per second in (0, {MAX_TICK_RATE_HZ}], not {hz}")
            }
            ConfigError::NotANumber(text) => write!(f, "must be a number, not {text:?}"),
            ConfigError::Dialect(text) => write!(f, "is \"bml\" or \"robin\", not {text:?}"),
        }
    }
}

impl std::error::Error for ConfigError {}

/// Frames per second of a stream whose frames carry no `t`: finite and
/// positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rate(f64);

impl Rate {
    /// `hz`, if it is a positive finite number.
    pub fn new(hz: f64) -> Result<Rate, ConfigError> {
        if hz.is_finite() && hz > 0.0 {
            Ok(Rate(hz))
        } else {
            Err(ConfigError::Rate(hz))
        }
    }

    /// Frames per second.
    pub fn hz(self) -> f64 {
        self.0
    }
}

impl Default for Rate {
    fn default() -> Rate {
        Rate(DEFAULT_RATE_HZ)
    }
}

/// The largest forward jump between two time stamps that is taken as
/// time passing, in seconds: within (0, 3,600] seconds (`MAX_GAP_LIMIT`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxGap(f64);

impl MaxGap {
    /// `seconds`, if it is within (0, 3,600] seconds (`MAX_GAP_LIMIT`).
    pub fn new(seconds: f64) -> Result<MaxGap, ConfigError> {
        if seconds > 0.0 && seconds <= MAX_GAP_LIMIT {
            Ok(MaxGap(seconds))
        } else {
            Err(ConfigError::MaxGap(seconds))
        }
    }

    /// Seconds.
    pub fn seconds(self) -> f64 {
        self.0
    }
}

impl Default for MaxGap {
    fn default() -> MaxGap {
        MaxGap(DEFAULT_MAX_GAP)
    }
}

/// A fixed tick rate (sample and hold): within (0, 1,000] a second (`MAX_TICK_RATE_HZ`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickRate(f64);

impl TickRate {
    /// `hz`, if it is within (0, 1,000] a second (`MAX_TICK_RATE_HZ`).
    pub fn new(hz: f64) -> Result<TickRate, ConfigError> {
        if hz.is_finite() && hz > 0.0 && hz <= MAX_TICK_RATE_HZ {
            Ok(TickRate(hz))
        } else {
            Err(ConfigError::TickRate(hz))
        }
    }

    /// Ticks per second.
    pub fn hz(self) -> f64 {
        self.0
    }
}

impl From<TickRate> for Rate {
    /// Ticks scheduled at a fixed rate: the session's rate is theirs.
    fn from(rate: TickRate) -> Rate {
        Rate(rate.0)
    }
}

/// `text` as a number, for the settings' `FromStr`.
fn number(text: &str) -> Result<f64, ConfigError> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| ConfigError::NotANumber(text.to_string()))
}

impl FromStr for Rate {
    type Err = ConfigError;
    fn from_str(text: &str) -> Result<Rate, ConfigError> {
        Rate::new(number(text)?)
    }
}

impl FromStr for MaxGap {
    type Err = ConfigError;
    fn from_str(text: &str) -> Result<MaxGap, ConfigError> {
        MaxGap::new(number(text)?)
    }
}

impl FromStr for TickRate {
    type Err = ConfigError;
    fn from_str(text: &str) -> Result<TickRate, ConfigError> {
        TickRate::new(number(text)?)
    }
}

impl FromStr for Dialect {
    type Err = ConfigError;
    fn from_str(text: &str) -> Result<Dialect, ConfigError> {
        match text {
            "bml" => Ok(Dialect::Bml),
            "robin" => Ok(Dialect::Robin),
            other => Err(ConfigError::Dialect(other.to_string())),
        }
    }
}

/// How a [`Session`](crate::Session) keeps time and chooses behaviours.
/// The XML dialect is the writer's ([`TickWriter`](crate::TickWriter)),
/// not the session's: a session writes nothing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SessionConfig {
    /// The rate of frames without `t`.
    pub rate: Rate,
    /// The largest time jump taken as time passing.
    pub max_gap: MaxGap,
    /// The behaviour choice's seed: the same seed and input, the same output.
    pub seed: u64,
}

impl SessionConfig {
    /// The defaults (10 frames a second, a 30 s largest gap) with `seed`.
    pub fn seeded(seed: u64) -> SessionConfig {
        SessionConfig {
            seed,
            ..SessionConfig::default()
        }
    }

    /// This configuration at `rate`.
    pub fn with_rate(self, rate: Rate) -> SessionConfig {
        SessionConfig { rate, ..self }
    }

    /// A configuration from bare numbers, each checked.
    pub fn new(rate_hz: f64, max_gap_seconds: f64, seed: u64) -> Result<SessionConfig, ConfigError> {
        Ok(SessionConfig {
            rate: Rate::new(rate_hz)?,
            max_gap: MaxGap::new(max_gap_seconds)?,
            seed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_setting_refuses_what_it_cannot_use() {
        for hz in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(Rate::new(hz).is_err(), "{hz}");
        }
        assert_eq!(Rate::new(30.0).map(Rate::hz), Ok(30.0));
        for s in [0.0, -1.0, f64::NAN, MAX_GAP_LIMIT + 1.0] {
            assert!(MaxGap::new(s).is_err(), "{s}");
        }
        assert_eq!(MaxGap::new(MAX_GAP_LIMIT).map(MaxGap::seconds), Ok(MAX_GAP_LIMIT));
        assert!(TickRate::new(1000.5).is_err());
        assert_eq!("robin".parse::<Dialect>(), Ok(Dialect::Robin));
        assert_eq!(
            "xml".parse::<Dialect>().unwrap_err().to_string(),
            "is \"bml\" or \"robin\", not \"xml\""
        );
        assert_eq!(
            "abc".parse::<Rate>().unwrap_err().to_string(),
            "must be a number, not \"abc\""
        );
        assert_eq!(
            Rate::new(0.0).unwrap_err().to_string(),
            "must be a positive number of frames per second, not 0"
        );
    }
}
