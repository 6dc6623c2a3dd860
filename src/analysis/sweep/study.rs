//! Study files: a sweep whose points are named cases rather than a design over value
//! paths. Each case is a critical-speed case of the stability study
//! ([`crate::analysis::stability_study::Case`]): a load case's straight-track scenario on
//! a reading of the axle-box guidance, a variant whose edits a value path cannot express
//! (elements selected by role and index, an element's kind swapped: a seized sidebearer
//! becomes a bushing, the pads' shear stiffness turns friction surfaces into friction
//! springs), the method of the point (transient search, eigenvalues with friction removed
//! or viscous, ramp-down) and its labels (table, the seed's value). The built-in study is
//! the embedded `sweeps/stability_study.toml` ([`EMBEDDED`]; `docs/stability.md` §4).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::analysis::stability_study::{Case, Method, Reading, Study, Variant};
use crate::analysis::LoadCase;
use crate::error::{fmt_num, InputError, InputErrors};

/// The built-in study's file (`raildyn stability --print-study`).
pub const EMBEDDED: &str = include_str!("../../../sweeps/stability_study.toml");

/// The name the built-in study file is known by in messages.
pub const EMBEDDED_NAME: &str = "<embedded:stability_study>";

/// Most cases one study file may have.
pub const MAX_CASES: usize = 10_000;

/// `[study]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct HeaderIn {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    reading: Reading,
}

/// One entry of a group's `case` list.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseIn {
    #[serde(default)]
    variant: Option<toml::Value>,
    #[serde(default)]
    method: Option<Method>,
    #[serde(default)]
    reading: Option<Reading>,
    #[serde(default)]
    seed_m_s: Option<f64>,
}

/// `[[group]]`: cases of one table and load.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupIn {
    study: Study,
    table: String,
    load: LoadCase,
    #[serde(default)]
    reading: Option<Reading>,
    #[serde(default)]
    method: Option<Method>,
    case: Vec<CaseIn>,
}

/// A study file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFileIn {
    study: HeaderIn,
    #[serde(default)]
    variant: BTreeMap<String, toml::Value>,
    group: Vec<GroupIn>,
}

/// One case of a study file and the part of the study (`--study`) it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub struct FileCase {
    /// The part of the study.
    pub study: Study,
    /// The case (its `index` is its position in the file).
    pub case: Case,
}

/// A study file read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyFile {
    /// The file (as named on the command line, or [`EMBEDDED_NAME`]).
    pub file: String,
    /// The study's name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Every case, in the file's order.
    pub cases: Vec<FileCase>,
}

impl StudyFile {
    /// The cases of part `study` for `loads`: the loads in the order given, each load's
    /// cases in the file's order, numbered from 0.
    pub fn select(&self, study: Study, loads: &[LoadCase]) -> Vec<Case> {
        let mut out = Vec::new();
        for &load in loads {
            out.extend(
                self.cases
                    .iter()
                    .filter(|c| c.case.load == load && (study == Study::All || c.study == study))
                    .map(|c| c.case.clone()),
            );
        }
        for (k, c) in out.iter_mut().enumerate() {
            c.index = k;
        }
        out
    }
}

/// The built-in study file, parsed.
pub fn embedded() -> Result<StudyFile, InputErrors> {
    parse(EMBEDDED, EMBEDDED_NAME)
}

/// Read and check the study file at `path`.
pub fn load(path: &Path) -> Result<StudyFile, InputErrors> {
    let name = path.display().to_string();
    let text = crate::error::read_text_file(path, &name).map_err(|e| InputErrors(vec![e]))?;
    parse(&text, &name)
}

/// Parse and check a study file's text read from `name`.
pub fn parse(text: &str, name: &str) -> Result<StudyFile, InputErrors> {
    let f: StudyFileIn = crate::error::parse_toml(text, name)?;
    let mut errors = Vec::new();
    let mut e = |field: String, reason: String| errors.push(InputError::new(name, field, reason));
    if f.study.name.trim().is_empty() || f.study.name.chars().count() > 200 {
        e(
            "study.name".into(),
            "must be a name of 1 to 200 characters".into(),
        );
    }
    // the named variants
    let mut named: BTreeMap<&str, Variant> = BTreeMap::new();
    for (key, v) in &f.variant {
        match variant_from(v, &format!("variant.{key}"), name) {
            Ok(v) => {
                named.insert(key, v);
            }
            Err(x) => errors.extend(x.0),
        }
    }
    let total: usize = f.group.iter().map(|g| g.case.len()).sum();
    if total == 0 || total > MAX_CASES {
        return Err(InputErrors(vec![InputError::new(
            name,
            "group",
            format!("{total} cases: a study file has 1 to {MAX_CASES}"),
        )]));
    }
    let mut cases = Vec::new();
    for (g, group) in f.group.iter().enumerate() {
        let at = |field: &str| format!("group[{g}].{field}");
        if group.study == Study::All {
            errors.push(InputError::new(
                name,
                at("study"),
                "`all` selects every part of a study; a group belongs to one part \
                 (friction, conicity, failure, anc, impulse, lenoir, ky, ramp, model)",
            ));
        }
        let table = group.table.trim();
        if table.is_empty() || table.chars().count() > 40 {
            errors.push(InputError::new(
                name,
                at("table"),
                "must be a table name of 1 to 40 characters",
            ));
        }
        if group.case.is_empty() {
            errors.push(InputError::new(name, at("case"), "lists no case"));
        }
        for (k, c) in group.case.iter().enumerate() {
            let field = |f: &str| format!("group[{g}].case[{k}].{f}");
            let variant = match &c.variant {
                None => Ok(Variant::default()),
                Some(toml::Value::String(key)) => {
                    named.get(key.as_str()).copied().ok_or_else(|| {
                        let known: Vec<&str> = named.keys().copied().collect();
                        InputErrors(vec![InputError::new(
                            name,
                            field("variant"),
                            format!(
                                "`{}` is not a variant of the file's [variant] table ({})",
                                short(key),
                                if known.is_empty() {
                                    "it has none".to_string()
                                } else {
                                    known.join(", ")
                                }
                            ),
                        )])
                    })
                }
                Some(v) => variant_from(v, &field("variant"), name),
            };
            if let Some(s) = c.seed_m_s {
                let max = crate::scenario::MAX_SPEED;
                if !(s.is_finite() && s > 0.0 && s <= max) {
                    errors.push(InputError::new(
                        name,
                        field("seed_m_s"),
                        format!("must be a speed in (0, {max}] m/s, got {}", fmt_num(s)),
                    ));
                }
            }
            match variant {
                Ok(variant) => cases.push(FileCase {
                    study: group.study,
                    case: Case {
                        index: cases.len(),
                        table: table.to_string(),
                        load: group.load,
                        variant,
                        method: c.method.or(group.method).unwrap_or(Method::Transient),
                        seed_m_s: c.seed_m_s,
                        reading: c.reading.or(group.reading).unwrap_or(f.study.reading),
                    },
                }),
                Err(x) => errors.extend(x.0),
            }
        }
        if errors.len() >= 20 {
            break;
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    Ok(StudyFile {
        file: name.to_string(),
        name: f.study.name.clone(),
        description: f.study.description.clone(),
        cases,
    })
}

/// A variant table at `field`, its values checked against their physical ranges.
fn variant_from(v: &toml::Value, field: &str, name: &str) -> Result<Variant, InputErrors> {
    let variant: Variant = serde_path_to_error::deserialize(v.clone()).map_err(|e| {
        let path = e.path().to_string();
        let at = if path == "." {
            field.to_string()
        } else {
            format!("{field}.{path}")
        };
        InputErrors(vec![InputError::new(
            name,
            at,
            format!(
                "{} (a variant sets: sidebearer_mu, sidebearer_chi_n_s_per_m, \
                 failed_sidebearer_mu, conicity, lateral_acceleration_m_s2, impulse_peak_n, \
                 lenoir_mu, sidebearer_shear_stiffness_n_per_m, seized_sidebearer_stiffness)",
                e.into_inner().message().trim()
            ),
        )])
    })?;
    let mut errors = Vec::new();
    let mut check = |key: &str, x: Option<f64>, lo: f64, hi: f64, open_low: bool, unit: &str| {
        if let Some(x) = x {
            let ok = x.is_finite() && x <= hi && if open_low { x > lo } else { x >= lo };
            if !ok {
                errors.push(InputError::new(
                    name,
                    format!("{field}.{key}"),
                    format!(
                        "must be in {}{}, {}]{}{unit}, got {}",
                        if open_low { "(" } else { "[" },
                        fmt_num(lo),
                        fmt_num(hi),
                        if unit.is_empty() { "" } else { " " },
                        fmt_num(x)
                    ),
                ));
            }
        }
    };
    check("sidebearer_mu", variant.sidebearer_mu, 0.0, 2.0, false, "");
    check(
        "sidebearer_chi_n_s_per_m",
        variant.sidebearer_chi,
        0.0,
        1e12,
        true,
        "N·s/m",
    );
    check(
        "failed_sidebearer_mu",
        variant.failed_sidebearer_mu,
        0.0,
        2.0,
        false,
        "",
    );
    check("conicity", variant.conicity, 0.0, 1.0, true, "");
    check(
        "lateral_acceleration_m_s2",
        variant.lateral_acceleration,
        -5.0,
        5.0,
        false,
        "m/s²",
    );
    check("impulse_peak_n", variant.impulse_peak, 0.0, 1e7, false, "N");
    check("lenoir_mu", variant.lenoir_mu, 0.0, 2.0, false, "");
    check(
        "sidebearer_shear_stiffness_n_per_m",
        variant.sidebearer_shear_stiffness,
        0.0,
        1e12,
        true,
        "N/m",
    );
    check(
        "seized_sidebearer_stiffness",
        variant.seized_sidebearer_stiffness,
        0.0,
        1e12,
        true,
        "N/m",
    );
    if errors.is_empty() {
        Ok(variant)
    } else {
        Err(InputErrors(errors))
    }
}

/// At most 60 characters of a user's text, for a message.
fn short(s: &str) -> String {
    let mut out: String = s.chars().take(60).collect();
    if s.chars().count() > 60 {
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a reader that lets through a bad study file or blames the wrong field: each
    /// edit of the built-in file must fail naming the file, the field and the problem.
    #[test]
    fn bad_study_files_are_refused_naming_the_field() {
        let bad = |from: &str, to: &str, needles: &[&str]| {
            assert!(EMBEDDED.contains(from), "{from}");
            let text = EMBEDDED.replacen(from, to, 1);
            let e = parse(&text, "my.toml").unwrap_err().to_string();
            assert!(e.contains("my.toml"), "{e}");
            for n in needles {
                assert!(e.contains(n), "{n}: {e}");
            }
        };
        bad(
            "variant = \"seized_pad\"",
            "variant = \"stuck\"",
            &["group[2].case[2].variant", "`stuck`", "seized_pad"],
        );
        bad(
            "sidebearer_mu = 0.3,",
            "sidebearer_mu = -0.3,",
            &["group[1].case[1].variant.sidebearer_mu", "[0, 2]"],
        );
        bad(
            "sidebearer_mu = 0.3,",
            "sidebearr_mu = 0.3,",
            &["group[1].case[1].variant", "sidebearr_mu"],
        );
        bad(
            "method = \"ramp_down\"",
            "method = \"ramp\"",
            &["group[5].case[0].method", "ramp"],
        );
        bad(
            "seed_m_s = 40.0",
            "seed_m_s = -40.0",
            &["group[3].case[0].seed_m_s"],
        );
        bad(
            "load = \"tare\"",
            "load = \"full\"",
            &["group[0].load", "full"],
        );
        bad("study = \"model\"", "study = \"all\"", &["group[0].study"]);
        bad(
            "seized_pad = { seized_sidebearer_stiffness = 380e3 }",
            "seized_pad = { seized_sidebearer_stiffness = 0.0 }",
            &["variant.seized_pad.seized_sidebearer_stiffness"],
        );
        assert!(parse("[study]\nname = \"x\"\ngroup = []\n", "e.toml")
            .unwrap_err()
            .to_string()
            .contains("group"));
        assert!(parse("not toml [", "e.toml").is_err());
    }
}
