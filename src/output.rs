//! Files a study writes and where they come from: artifacts written atomically into a
//! folder, the check that a folder can be written before any work starts, JSON nulls
//! explained, and the provenance (version, commit, date, command line) of a run. Used by
//! the sweeps in the core library and by the report and the command line on top of it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::Error;

/// A file produced for the report (relative name, content).
#[derive(Debug, Clone)]
pub struct Artifact {
    /// File name relative to the output directory (may contain one sub-directory).
    pub name: String,
    /// Content.
    pub content: Vec<u8>,
}

impl Artifact {
    /// A text artifact.
    pub fn text(name: impl Into<String>, content: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            content: content.into().into_bytes(),
        }
    }
}

/// Check, before any work is done, that results can be written to `dir`: its parent can
/// be created and written (a probe file is created and removed) and `dir` is not a file.
/// A failure is bad input (exit 2) naming the folder.
pub fn check_writable(dir: &Path) -> Result<(), crate::error::InputError> {
    let name = dir.display().to_string();
    let bad = |reason: String| crate::error::InputError::new(&name, "--out", reason);
    if dir.as_os_str().is_empty() {
        return Err(bad("empty output folder name".into()));
    }
    if dir.exists() && !dir.is_dir() {
        return Err(bad("exists and is not a folder".into()));
    }
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| {
        bad(format!(
            "cannot create its parent folder {}: {e}",
            parent.display()
        ))
    })?;
    let probe = parent.join(format!(".raildyn-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .map_err(|e| bad(format!("cannot write into {}: {e}", parent.display())))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Write loose artifacts into `dir` (created if needed), all rendered beforehand.
pub fn write_artifacts(dir: &Path, artifacts: &[Artifact]) -> crate::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    // each file is written to a temporary name and renamed, so none is left half-written
    for a in artifacts {
        let p = dir.join(&a.name);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
        }
        let tmp = p.with_extension(format!(
            "{}.tmp",
            p.extension().and_then(|e| e.to_str()).unwrap_or("")
        ));
        std::fs::write(&tmp, &a.content).map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, &p).map_err(|e| Error::io(&p, e))?;
    }
    Ok(())
}

/// Give every `null` of a JSON output a reason: each object holding a `null` value gets a
/// `missing` object naming those keys with `reason` (a value that was not measured is
/// never printed without saying why).
pub fn explain_nulls(v: &mut serde_json::Value, reason: &str) {
    use serde_json::Value;
    match v {
        Value::Object(m) => {
            let nulls: Vec<String> = m
                .iter()
                .filter(|(_, x)| x.is_null())
                .map(|(k, _)| k.clone())
                .collect();
            for x in m.values_mut() {
                explain_nulls(x, reason);
            }
            if !nulls.is_empty() {
                let mut missing = match m.remove("missing") {
                    Some(Value::Object(o)) => o,
                    _ => serde_json::Map::new(),
                };
                for k in nulls {
                    missing.entry(k).or_insert_with(|| reason.into());
                }
                m.insert("missing".into(), Value::Object(missing));
            }
        }
        Value::Array(a) => a.iter_mut().for_each(|x| explain_nulls(x, reason)),
        _ => {}
    }
}

/// Version, commit, date and command of this run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// raildyn's version (Cargo.toml).
    pub version: String,
    /// Git commit of the build, when built from a checkout.
    pub commit: Option<String>,
    /// Date and time of the run, UTC (ISO 8601).
    pub date_utc: String,
    /// The command line.
    pub command: String,
}

impl Provenance {
    /// The provenance of this process, now.
    pub fn current() -> Self {
        let commit = option_env!("RAILDYN_GIT_COMMIT")
            .filter(|c| !c.is_empty())
            .map(str::to_string);
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        Self {
            version: env!("CARGO_PKG_VERSION").to_string(),
            commit,
            date_utc: iso8601(secs),
            command: command_line(std::env::args()),
        }
    }

    /// One line: "raildyn 0.1.0 (commit abc…), 2026-12-23T16:00:00Z".
    pub fn line(&self) -> String {
        let commit = self
            .commit
            .as_deref()
            .map_or(String::new(), |c| format!(" (commit {c})"));
        format!("raildyn {}{commit}, {}", self.version, self.date_utc)
    }
}

/// The arguments as one shell line, each quoted when it needs it.
pub fn command_line(args: impl Iterator<Item = String>) -> String {
    args.map(|a| {
        let plain = !a.is_empty()
            && a.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
        if plain {
            a
        } else {
            format!("'{}'", a.replace('\'', r"'\''"))
        }
    })
    .collect::<Vec<_>>()
    .join(" ")
}

/// Seconds since 1970-01-01 UTC as `YYYY-MM-DDThh:mm:ssZ` (the proleptic Gregorian
/// calendar; days to civil date after Hinnant, "chrono-compatible low-level date
/// algorithms").
pub fn iso8601(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a wrong calendar conversion (leap years, the epoch, month ends) and a
    /// command line that cannot be pasted back into a shell.
    #[test]
    fn dates_and_command_lines() {
        assert_eq!(iso8601(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601(1_798_761_599), "2026-12-31T23:59:59Z");
        let args = ["raildyn", "report", "--out", "my dir", "it's"].map(String::from);
        assert_eq!(
            command_line(args.into_iter()),
            r"raildyn report --out 'my dir' 'it'\''s'"
        );
    }
}
