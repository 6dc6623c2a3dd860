//! The load cases of the Y25 wagon: tare and laden.

use serde::{Deserialize, Serialize};

/// Load case of the wagon (in files and JSON `"tare"` / `"laden"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum LoadCase {
    /// Empty wagon (Table 4.1).
    Tare,
    /// Loaded wagon (Table 4.2).
    Laden,
}

impl LoadCase {
    /// Both load cases, tare first.
    pub const ALL: [LoadCase; 2] = [LoadCase::Tare, LoadCase::Laden];

    /// Lower-case name ("tare", "laden"), as in files and JSON.
    pub fn name(self) -> &'static str {
        match self {
            LoadCase::Tare => "tare",
            LoadCase::Laden => "laden",
        }
    }
}

impl std::fmt::Display for LoadCase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A text that names no load case.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a load case (tare, laden)")]
pub struct UnknownLoadCase(pub String);

impl std::str::FromStr for LoadCase {
    type Err = UnknownLoadCase;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "tare" => Ok(LoadCase::Tare),
            "laden" => Ok(LoadCase::Laden),
            _ => Err(UnknownLoadCase(s.chars().take(60).collect())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a load case whose name, JSON string and parsed text disagree (a report
    /// reading "tare" back as another case), or a parser that accepts junk.
    #[test]
    fn load_case_names_round_trip() {
        for l in LoadCase::ALL {
            assert_eq!(l.to_string().parse::<LoadCase>(), Ok(l));
            assert_eq!(
                serde_json::to_string(&l).unwrap(),
                format!("\"{}\"", l.name())
            );
        }
        let e = "TARE".parse::<LoadCase>().unwrap_err().to_string();
        assert!(e.contains("`TARE`") && e.contains("tare, laden"), "{e}");
    }
}
