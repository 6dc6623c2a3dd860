//! The results file of a stability study, `study.json`: written by `raildyn stability
//! --study … --out DIR` and `raildyn merge`, read back by `merge` and `report --stability`
//! as strictly as a model file — its schema (every object rejects unknown keys), every
//! value against its plausible range, every case against the study's case list, and each
//! case once — with errors naming the file, the field path and the reason.
//!
//! Layout: `format` ([`FORMAT`]), `version` ([`VERSION`]), `raildyn` (the version that
//! wrote it), `settings` ([`FileSettings`]: the study, its loads and the search settings,
//! every key with its unit), optionally `provenance` (the version, commit, date and command
//! of the run that wrote it), the derived `tables`, `impulse` and `eigen` summaries
//! (recomputed from the cases when read), and `cases` (one
//! [`CaseResult`] each, its runs as objects).

use serde::{Deserialize, Serialize};

use super::stability::{DecayMeasure, MAX_ENSEMBLE, MAX_SCAN_SPEEDS};
use super::stability_study::{self as study, CaseResult, Method, Study, StudySettings};
use super::LoadCase;
use crate::error::{fmt_num, InputError, InputErrors};

/// Value of the `format` key.
pub const FORMAT: &str = "raildyn stability study";

/// Version of the layout (2: keys with units, runs as objects, the study and its loads
/// in the settings).
pub const VERSION: u32 = 2;

/// Largest `study.json` read [bytes] (a whole study with every run is about 2 MB).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// The settings of a study file: which study, which loads, and how it was searched.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileSettings {
    /// The study (`raildyn stability --study`).
    pub study: Study,
    /// Its load cases, tare first.
    pub loads: Vec<String>,
    /// The transient search.
    pub search: super::stability::SearchSettings,
    /// Speed range of the linear critical speed [m/s].
    #[serde(rename = "eigen_range_m_s")]
    pub eigen_range: (f64, f64),
    /// The study file the cases came from (`raildyn stability --study-file`; absent: the
    /// built-in study, whose case list a reader checks every case against).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study_file: Option<String>,
}

impl FileSettings {
    /// The settings of a run of the built-in study.
    pub fn new(study: Study, loads: &[LoadCase], settings: StudySettings) -> Self {
        Self {
            study,
            loads: loads.iter().map(|l| l.to_string()).collect(),
            search: settings.search,
            eigen_range: settings.eigen_range,
            study_file: None,
        }
    }

    /// The load cases (the names were checked when the file was read).
    pub fn load_cases(&self) -> Vec<LoadCase> {
        self.loads.iter().filter_map(|l| l.parse().ok()).collect()
    }

    /// The settings the cases were run with.
    pub fn study_settings(&self) -> StudySettings {
        StudySettings {
            search: self.search,
            eigen_range: self.eigen_range,
        }
    }
}

/// A study file as read (the derived summaries are recomputed, not read).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileIn {
    format: String,
    version: u32,
    raildyn: String,
    settings: serde_json::Value,
    /// Who wrote it: version, commit, date and command (optional; read by the report).
    #[serde(default)]
    provenance: Option<serde_json::Map<String, serde_json::Value>>,
    /// Which shard of the study the file holds (absent: the whole study).
    #[serde(default)]
    shard: Option<Shard>,
    #[allow(dead_code)]
    tables: serde::de::IgnoredAny,
    #[allow(dead_code)]
    impulse: serde::de::IgnoredAny,
    #[allow(dead_code)]
    eigen: serde::de::IgnoredAny,
    cases: Vec<serde_json::Value>,
}

/// Shard K of N of a study (`raildyn stability --study … --shard K/N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// K (1-based).
    pub k: usize,
    /// N.
    pub n: usize,
}

/// A study read back: its settings and cases, in case order.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyResults {
    /// The settings.
    pub settings: FileSettings,
    /// The cases.
    pub cases: Vec<CaseResult>,
    /// Which shard the file holds (`None`: the whole study, or a file that does not say).
    pub shard: Option<Shard>,
    /// Who wrote it: version, commit, date and command, when recorded.
    pub provenance: Option<serde_json::Map<String, serde_json::Value>>,
}

/// The `study.json` text of `results` run with `settings`.
pub fn to_json(settings: &FileSettings, results: &[CaseResult]) -> serde_json::Value {
    serde_json::json!({
        "format": FORMAT,
        "version": VERSION,
        "raildyn": env!("CARGO_PKG_VERSION"),
        "settings": settings,
        "tables": study::tables(results),
        "impulse": study::impulse_rows(results),
        "eigen": study::eigen_summary(results),
        "cases": results,
    })
}

/// Read and check the `study.json` at `path`.
pub fn read(path: &std::path::Path) -> Result<StudyResults, InputErrors> {
    let name = path.display().to_string();
    let one =
        |field: &str, reason: String| InputErrors(vec![InputError::new(&name, field, reason)]);
    let len = std::fs::metadata(path)
        .map_err(|e| one("", format!("cannot read: {e}")))?
        .len();
    if len > MAX_FILE_BYTES {
        return Err(one(
            "",
            format!("larger than {} MiB: not a study.json", MAX_FILE_BYTES >> 20),
        ));
    }
    let text = crate::error::read_text_file(path, &name).map_err(|e| InputErrors(vec![e]))?;
    parse(&text, &name)
}

/// Parse and check a `study.json` text read from `name`.
pub fn parse(text: &str, name: &str) -> Result<StudyResults, InputErrors> {
    let one = |field: &str, reason: String| InputErrors(vec![InputError::new(name, field, reason)]);
    // a byte-order mark is not JSON, but editors write one
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let de = &mut serde_json::Deserializer::from_str(text);
    let file: FileIn = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let field = if path == "." { String::new() } else { path };
        let what = if inner.is_syntax() || inner.is_eof() {
            "not JSON"
        } else {
            "not a study.json"
        };
        one(&field, format!("{what}: {inner}"))
    })?;
    if file.format != FORMAT {
        return Err(one(
            "format",
            format!("`{}` is not `{FORMAT}`", short(&file.format)),
        ));
    }
    if file.version != VERSION {
        return Err(one(
            "version",
            format!(
                "version {} written by raildyn {}, this raildyn reads version {VERSION}: run the study again",
                file.version,
                short(&file.raildyn)
            ),
        ));
    }
    let settings: FileSettings = typed(file.settings, "settings", name)?;
    let mut errors = check_settings(&settings, name);
    let mut cases = Vec::new();
    for (k, c) in file.cases.into_iter().enumerate() {
        match typed::<CaseResult>(c, &format!("cases[{k}]"), name) {
            Ok(c) => cases.push((k, c)),
            Err(e) => errors.extend(e.0),
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    // a study from a file of the user's is checked for consistency between its shards
    // (merge), the built-in one against its case list
    let expected = match &settings.study_file {
        None => Some(
            study::cases(settings.study, &settings.load_cases())
                .map_err(|e| one("settings", format!("the built-in study: {e}")))?,
        ),
        Some(_) => None,
    };
    let mut seen: std::collections::BTreeMap<usize, usize> = Default::default();
    for (k, c) in &cases {
        errors.extend(check_case(c, *k, &expected, &settings, name));
        if let Some(first) = seen.insert(c.case.index, *k) {
            errors.push(InputError::new(
                name,
                format!("cases[{k}].case.index"),
                format!("case {} appears twice (also cases[{first}])", c.case.index),
            ));
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    let mut cases: Vec<CaseResult> = cases.into_iter().map(|(_, c)| c).collect();
    cases.sort_by_key(|c| c.case.index);
    if let Some(sh) = file.shard {
        if !(1 <= sh.k && sh.k <= sh.n) {
            return Err(one(
                "shard",
                format!("shard {}/{} is not K/N with 1 ≤ K ≤ N", sh.k, sh.n),
            ));
        }
    }
    Ok(StudyResults {
        settings,
        cases,
        shard: file.shard,
        provenance: file.provenance,
    })
}

/// Merge the studies read from `files` (shards of one study: equal settings, each case
/// once; a case in two shards must have the same result).
pub fn merge(files: &[(String, StudyResults)]) -> Result<StudyResults, InputErrors> {
    let Some((first_name, first)) = files.first() else {
        return Err(InputErrors(vec![InputError::new(
            "<command line>",
            "DIR",
            "no study to merge",
        )]));
    };
    let mut errors = Vec::new();
    for (name, f) in &files[1..] {
        if f.settings != first.settings {
            let (path, here, there) = first_difference(
                &serde_json::to_value(&f.settings).unwrap_or_default(),
                &serde_json::to_value(&first.settings).unwrap_or_default(),
                "settings",
            );
            errors.push(InputError::new(
                name,
                path,
                format!(
                    "{here} here, {there} in {first_name}: shards of different studies (or runs) cannot be merged"
                ),
            ));
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    // one build: the version and commit recorded by each shard
    let build = |f: &StudyResults| {
        let p = f.provenance.as_ref();
        let get = |k: &str| {
            p.and_then(|p| p.get(k))
                .and_then(|v| v.as_str())
                .map(str::to_string)
        };
        (get("version"), get("commit"))
    };
    for (name, f) in &files[1..] {
        let (here, there) = (build(f), build(first));
        if here.0.is_some() && there.0.is_some() && here != there {
            let text = |b: &(Option<String>, Option<String>)| {
                format!(
                    "raildyn {}{}",
                    b.0.as_deref().unwrap_or("?"),
                    b.1.as_deref().map_or(String::new(), |c| format!(
                        " (commit {})",
                        crate::error::short_id(c)
                    ))
                )
            };
            errors.push(InputError::new(
                name,
                "provenance",
                format!(
                    "run by {}, {first_name} by {}: shards of different raildyn versions cannot be merged",
                    text(&here),
                    text(&there)
                ),
            ));
        }
    }
    // a complete shard set: every K of one N, once
    let sharded: Vec<(&str, Shard)> = files
        .iter()
        .filter_map(|(n, f)| f.shard.map(|s| (n.as_str(), s)))
        .collect();
    if !sharded.is_empty() {
        let n = sharded[0].1.n;
        for (name, f) in files {
            match f.shard {
                None => errors.push(InputError::new(
                    name,
                    "shard",
                    format!("a whole study, merged with shards of {n}: give the shards, or this file alone"),
                )),
                Some(s) if s.n != n => errors.push(InputError::new(
                    name,
                    "shard",
                    format!("shard {}/{}, but {} is shard {}/{n}: shards of different splits cannot be merged", s.k, s.n, sharded[0].0, sharded[0].1.k),
                )),
                Some(_) => {}
            }
        }
        let mut seen: std::collections::BTreeMap<usize, &str> = Default::default();
        for (name, s) in &sharded {
            if let Some(other) = seen.insert(s.k, name) {
                errors.push(InputError::new(
                    *name,
                    "shard",
                    format!("shard {}/{n} is given twice (also {other})", s.k),
                ));
            }
        }
        let missing: Vec<String> = (1..=n)
            .filter(|k| !seen.contains_key(k))
            .map(|k| format!("{k}/{n}"))
            .collect();
        if !missing.is_empty() && errors.is_empty() {
            errors.push(InputError::new(
                "<command line>",
                "DIR",
                format!(
                    "incomplete shard set: shard{} {} missing (given: {})",
                    if missing.len() > 1 { "s" } else { "" },
                    missing.join(", "),
                    seen.keys()
                        .map(|k| format!("{k}/{n}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    let mut by_index: std::collections::BTreeMap<usize, (&str, &CaseResult)> = Default::default();
    for (name, f) in files {
        for c in &f.cases {
            match by_index.get(&c.case.index) {
                None => {
                    by_index.insert(c.case.index, (name, c));
                }
                Some((other, o)) if !same_result(o, c) => errors.push(InputError::new(
                    name,
                    format!("cases (case {})", c.case.index),
                    format!(
                        "{} also in {other} with another result ({} against {}): the same case from two different runs",
                        study::describe(&c.case),
                        speed_text(c.critical_speed_m_s),
                        speed_text(o.critical_speed_m_s)
                    ),
                )),
                Some(_) => {}
            }
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    Ok(StudyResults {
        settings: first.settings.clone(),
        cases: by_index.into_values().map(|(_, c)| c.clone()).collect(),
        shard: None,
        provenance: first.provenance.clone(),
    })
}

/// Two results of one case are the same when everything but the wall time agrees.
fn same_result(a: &CaseResult, b: &CaseResult) -> bool {
    let mut a = a.clone();
    a.wall_s = b.wall_s;
    // a case run once for another one with the same computation carries a note on it
    a == *b
}

fn speed_text(v: Option<f64>) -> String {
    v.map_or("no critical speed".into(), |v| {
        format!("{} m/s", fmt_num(v))
    })
}

/// At most 60 characters of a text from the file, for a message.
fn short(s: &str) -> String {
    let t: String = s.chars().take(60).collect();
    if t.len() < s.len() {
        format!("{t}…")
    } else {
        t
    }
}

/// A JSON value as the type `T`, errors naming `prefix` and the field.
fn typed<T: serde::de::DeserializeOwned>(
    v: serde_json::Value,
    prefix: &str,
    name: &str,
) -> Result<T, InputErrors> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." {
            prefix.to_string()
        } else {
            format!("{prefix}.{path}")
        };
        InputErrors(vec![InputError::new(
            name,
            field,
            format!("not study results: {}", e.into_inner()),
        )])
    })
}

/// The first key path where `a` and `b` differ, with both values as text.
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
) -> (String, String, String) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                match y.get(k) {
                    Some(vb) if va == vb => {}
                    Some(vb) => return first_difference(va, vb, &format!("{path}.{k}")),
                    None => return (format!("{path}.{k}"), va.to_string(), "absent".into()),
                }
            }
            match y.keys().find(|k| !x.contains_key(*k)) {
                Some(k) => (format!("{path}.{k}"), "absent".into(), y[k].to_string()),
                None => (path.into(), a.to_string(), b.to_string()),
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                if va != vb {
                    return first_difference(va, vb, &format!("{path}[{i}]"));
                }
            }
            (path.into(), a.to_string(), b.to_string())
        }
        _ => (path.into(), short(&a.to_string()), short(&b.to_string())),
    }
}

/// Problems of a value against its range: `None` when `v` is finite and in [lo, hi].
fn out_of(v: f64, lo: f64, hi: f64, unit: &str) -> Option<String> {
    (!(v.is_finite() && v >= lo && v <= hi)).then(|| {
        format!(
            "{} is outside [{}, {}]{}{unit}",
            fmt_num(v),
            fmt_num(lo),
            fmt_num(hi),
            if unit.is_empty() { "" } else { " " }
        )
    })
}

/// The settings against the ranges the command line accepts.
fn check_settings(f: &FileSettings, name: &str) -> Vec<InputError> {
    let mut errors = Vec::new();
    let mut e = |field: &str, reason: String| {
        errors.push(InputError::new(name, format!("settings.{field}"), reason))
    };
    let known = ["tare", "laden"];
    if f.loads.is_empty() || f.loads.len() > 2 {
        e("loads", "must list one or both of tare, laden".into());
    }
    for (k, l) in f.loads.iter().enumerate() {
        if !known.contains(&l.as_str()) || f.loads[..k].contains(l) {
            e(
                &format!("loads[{k}]"),
                format!("`{}` is not a further load case (tare, laden)", short(l)),
            );
        }
    }
    if let Some(file) = &f.study_file {
        if file.is_empty() || file.chars().count() > MAX_NOTE_CHARS {
            e(
                "study_file",
                format!("must name a file in 1 to {MAX_NOTE_CHARS} characters"),
            );
        }
    }
    let s = &f.search;
    let vmax = crate::scenario::MAX_SPEED;
    let (lo, hi) = s.range;
    if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi && hi <= vmax) {
        e(
            "search.range_m_s",
            format!(
                "need 0 < V_MIN < V_MAX ≤ {vmax} m/s, got {} {}",
                fmt_num(lo),
                fmt_num(hi)
            ),
        );
    }
    let (elo, ehi) = f.eigen_range;
    if !(elo.is_finite() && ehi.is_finite() && 0.0 < elo && elo < ehi && ehi <= vmax) {
        e(
            "eigen_range_m_s",
            format!(
                "need 0 < V_MIN < V_MAX ≤ {vmax} m/s, got {} {}",
                fmt_num(elo),
                fmt_num(ehi)
            ),
        );
    }
    let checks: [(&str, f64, f64, f64, &str); 6] = [
        ("search.duration_s", s.duration, 0.5, 600.0, "s"),
        ("search.start_m_s", s.start, lo, hi, "m/s"),
        ("search.resolution_m_s", s.tolerance, 0.01, 10.0, "m/s"),
        ("search.step_m_s", s.step, s.tolerance, vmax, "m/s"),
        ("search.tighten_factor", s.tighten, 1.0, 1000.0, ""),
        (
            "search.criterion.dead_amplitude_m",
            s.criterion.dead_amplitude,
            1e-7,
            0.01,
            "m",
        ),
    ];
    for (field, v, lo, hi, unit) in checks {
        if let Some(p) = out_of(v, lo, hi, unit) {
            e(field, p);
        }
    }
    if let Some(p) = out_of(s.criterion.min_decay_rate, 0.0, 1.0, "1/m") {
        e("search.criterion.min_decay_rate_per_m", p);
    }
    if let Some(a) = s.criterion.hunting_amplitude {
        if let Some(p) = out_of(a, 1e-6, 0.1, "m") {
            e("search.criterion.hunting_amplitude_m", p);
        }
    }
    if let Some(f) = s.tolerance_check {
        if let Some(p) = out_of(f, 1.0, 1000.0, "") {
            e("search.tolerance_check_factor", p);
        }
    }
    if let Some(step) = s.scan {
        let n = (hi - lo) / step;
        if !(step.is_finite() && step > 0.0 && n <= MAX_SCAN_SPEEDS as f64 - 1.0) {
            e(
                "search.scan_step_m_s",
                format!(
                    "need a step > 0 giving at most {MAX_SCAN_SPEEDS} speeds over the range, got {}",
                    fmt_num(step)
                ),
            );
        }
    }
    if !(1..=MAX_ENSEMBLE).contains(&s.ensemble) {
        e(
            "search.ensemble_runs",
            format!("must be in [1, {MAX_ENSEMBLE}], got {}", s.ensemble),
        );
    }
    if !(1..=100).contains(&s.wheelset) {
        e(
            "search.wheelset",
            format!("must be a wheelset number in [1, 100], got {}", s.wheelset),
        );
    }
    errors
}

/// Largest frequency of a hunting cycle accepted in a results file [Hz].
const MAX_FREQUENCY_HZ: f64 = 100.0;
/// Largest hunting wavelength accepted [m].
const MAX_WAVELENGTH_M: f64 = 1e4;
/// Largest lateral amplitude accepted [m] (a wheelset beyond 0.1 m has left the track).
const MAX_AMPLITUDE_M: f64 = 0.1;
/// Longest note accepted [characters].
const MAX_NOTE_CHARS: usize = 4096;

/// One case of the file (at position `k`) against the study's case list and the ranges.
fn check_case(
    c: &CaseResult,
    k: usize,
    expected: &Option<Vec<study::Case>>,
    f: &FileSettings,
    name: &str,
) -> Vec<InputError> {
    let mut errors = Vec::new();
    let mut e = |field: &str, reason: String| {
        errors.push(InputError::new(name, format!("cases[{k}].{field}"), reason))
    };
    let study_name = serde_json::to_value(f.study)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    match expected.as_ref().map(|x| (x.get(c.case.index), x.len())) {
        None => {}
        Some((None, n)) => e(
            "case.index",
            format!(
                "{} is past the {} cases of the `{study_name}` study for {}",
                c.case.index,
                n,
                f.loads.join(", ")
            ),
        ),
        Some((Some(x), _)) if x != &c.case => {
            let what = if x.table != c.case.table {
                format!("table `{}`, not `{}`", x.table, short(&c.case.table))
            } else if x.load != c.case.load {
                format!("load `{}`, not `{}`", x.load, c.case.load)
            } else if x.method != c.case.method {
                format!("method {:?}, not {:?}", x.method, c.case.method).to_lowercase()
            } else if x.variant != c.case.variant {
                format!("{}, not {}", study::describe(x), study::describe(&c.case))
            } else {
                format!("the seed's value {}", speed_text(x.seed_m_s))
            };
            e(
                "case",
                format!(
                    "is not case {} of the `{study_name}` study: that case has {what}",
                    c.case.index
                ),
            );
        }
        Some((Some(_), _)) => {}
    }
    let search = &f.search;
    let (lo, hi) = if c.case.method.is_eigen() {
        f.eigen_range
    } else {
        search.range
    };
    let speeds: [(&str, Option<f64>); 3] = [
        ("critical_speed_m_s", c.critical_speed_m_s),
        ("en14363_stable_up_to_m_s", c.en14363_stable_up_to_m_s),
        ("en14363_unstable_from_m_s", c.en14363_unstable_from_m_s),
    ];
    for (field, v) in speeds {
        if let Some(p) = v.and_then(|v| out_of(v, lo, hi, "m/s")) {
            e(field, format!("{p} (the study's speed range)"));
        }
    }
    let others: [(&str, Option<f64>, f64, f64, &str); 3] = [
        ("frequency_hz", c.frequency_hz, 1e-3, MAX_FREQUENCY_HZ, "Hz"),
        ("wavelength_m", c.wavelength_m, 1e-3, MAX_WAVELENGTH_M, "m"),
        (
            "limit_cycle_amplitude_m",
            c.limit_cycle_amplitude_m,
            0.0,
            MAX_AMPLITUDE_M,
            "m",
        ),
    ];
    for (field, v, lo, hi, unit) in others {
        if let Some(p) = v.and_then(|v| out_of(v, lo, hi, unit)) {
            e(field, p);
        }
    }
    let expected_dev = match (c.critical_speed_m_s, c.case.seed_m_s) {
        (Some(v), Some(s)) => Some((v - s) / s),
        _ => None,
    };
    match (c.deviation, expected_dev) {
        (None, None) => {}
        (Some(d), Some(x)) if d.is_finite() && (d - x).abs() <= 1e-9 * x.abs().max(1.0) => {}
        (d, x) => e(
            "deviation",
            format!(
                "{} does not match the critical speed and the seed's value ({})",
                d.map_or("absent".into(), fmt_num),
                x.map_or("none".into(), fmt_num)
            ),
        ),
    }
    if c.note.chars().count() > MAX_NOTE_CHARS
        || c.note.chars().any(|ch| ch.is_control() || ch == '|')
    {
        e(
            "note",
            format!("must be one line of at most {MAX_NOTE_CHARS} characters without `|`"),
        );
    }
    if let Some(p) = out_of(c.wall_s, 0.0, 1e7, "s") {
        e("wall_s", p);
    }
    if (c.case.method.is_eigen() || c.case.method == Method::RampDown) && !c.runs.is_empty() {
        e(
            "runs",
            "an eigenvalue or ramp-down case has no transient runs".into(),
        );
    }
    for (j, (v, m)) in c.runs.iter().enumerate() {
        for (field, p) in run_problems(*v, m, (lo, hi), search.duration) {
            e(&format!("runs[{j}].{field}"), p);
        }
    }
    errors
}

/// Problems of one run's speed and measure.
fn run_problems(
    v: f64,
    m: &DecayMeasure,
    range: (f64, f64),
    duration: f64,
) -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
    if let Some(p) = out_of(v, range.0, range.1, "m/s") {
        out.push(("speed_m_s", format!("{p} (the study's speed range)")));
    }
    let required: [(&'static str, f64, f64, f64, &str); 4] = [
        (
            "peak_amplitude_m",
            m.peak_amplitude_m,
            0.0,
            MAX_AMPLITUDE_M,
            "m",
        ),
        (
            "final_amplitude_m",
            m.final_amplitude_m,
            0.0,
            MAX_AMPLITUDE_M,
            "m",
        ),
        // a search runs provisional verdicts up to 4 times longer
        ("duration_s", m.duration_s, 0.0, 4.0 * duration, "s"),
        ("impulse_scale", m.impulse_scale, 0.5, 1.5, ""),
    ];
    for (field, x, lo, hi, unit) in required {
        if let Some(p) = out_of(x, lo, hi, unit) {
            out.push((field, p));
        }
    }
    // NaN: not measured (written as null with its reason)
    let optional: [(&'static str, f64, f64, f64, &str); 7] = [
        ("final_growth", m.final_growth, 0.0, 1e6, ""),
        (
            "offset_m",
            m.offset_m,
            -MAX_AMPLITUDE_M,
            MAX_AMPLITUDE_M,
            "m",
        ),
        ("decay_rate_per_m", m.decay_rate_per_m, -10.0, 10.0, "1/m"),
        ("frequency_hz", m.frequency_hz, 0.0, MAX_FREQUENCY_HZ, "Hz"),
        ("wavelength_m", m.wavelength_m, 0.0, MAX_WAVELENGTH_M, "m"),
        ("sum_y_rms_n", m.sum_y_rms_n, 0.0, 1e7, "N"),
        ("sum_y_rms_limit_n", m.sum_y_rms_limit_n, 0.0, 1e7, "N"),
    ];
    for (field, x, lo, hi, unit) in optional {
        if !x.is_nan() {
            if let Some(p) = out_of(x, lo, hi, unit) {
                out.push((field, p));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::stability::{DecayCriterion, SearchSettings};

    fn settings() -> FileSettings {
        FileSettings {
            study: Study::Friction,
            loads: vec!["tare".into()],
            study_file: None,
            search: SearchSettings {
                wheelset: 1,
                duration: 8.0,
                range: (5.0, 100.0),
                start: 40.0,
                step: 10.0,
                tolerance: 0.25,
                criterion: DecayCriterion::hunting(4e-3),
                tolerance_check: None,
                scan: None,
                ensemble: 1,
                tighten: 1.0,
            },
            eigen_range: (5.0, 100.0),
        }
    }

    fn result(index: usize, speed: f64) -> CaseResult {
        let case = study::cases(Study::Friction, &[LoadCase::Tare]).unwrap()[index].clone();
        let deviation = case.seed_m_s.map(|s| (speed - s) / s);
        CaseResult {
            case,
            critical_speed_m_s: Some(speed),
            frequency_hz: Some(6.5),
            wavelength_m: Some(9.6),
            limit_cycle_amplitude_m: Some(5e-3),
            en14363_stable_up_to_m_s: None,
            en14363_unstable_from_m_s: None,
            deviation,
            runs: Vec::new(),
            note: "stable at 61.88, unstable at 62.12 m/s".into(),
            wall_s: 3.0,
        }
    }

    fn text(cases: &[CaseResult]) -> String {
        to_json(&settings(), cases).to_string()
    }

    /// Catches a reader that accepts what it writes only by luck, or that lets through an
    /// unknown load, table or key, an absurd speed, an inconsistent deviation or a
    /// duplicate case; and a merge that drops a conflicting duplicate or blames no key.
    #[test]
    fn study_files_round_trip_and_junk_is_refused() {
        let good = vec![result(0, 62.0), result(1, 50.0)];
        let r = parse(&text(&good), "s.json").unwrap();
        assert_eq!(r.cases, good);
        assert!(parse(&format!("\u{feff}{}", text(&good)), "s.json").is_ok());
        let bad = |edit: &dyn Fn(&mut serde_json::Value), needle: &str| {
            let mut v = to_json(&settings(), &good);
            edit(&mut v);
            let e = parse(&v.to_string(), "s.json").unwrap_err().to_string();
            assert!(e.contains("s.json") && e.contains(needle), "{needle}: {e}");
        };
        bad(
            &|v| v["cases"][0]["case"]["load"] = "xyz".into(),
            "cases[0].case",
        );
        bad(
            &|v| v["cases"][0]["case"]["load"] = "TARE".into(),
            "cases[0].case",
        );
        bad(
            &|v| v["cases"][0]["case"]["table"] = "9.9".into(),
            "table `4.4`",
        );
        bad(
            &|v| v["settings"]["loads"][0] = "xyz".into(),
            "settings.loads[0]",
        );
        bad(
            &|v| v["cases"][0]["critical_speed_m_s"] = (-5.0).into(),
            "critical_speed_m_s",
        );
        bad(
            &|v| v["cases"][0]["critical_speed_m_s"] = 1e308.into(),
            "1e308",
        );
        bad(
            &|v| v["cases"][0]["limit_cycle_amplitude_m"] = 1e308.into(),
            "limit_cycle",
        );
        bad(&|v| v["cases"][0]["deviation"] = 0.5.into(), "deviation");
        bad(
            &|v| v["cases"][0]["case"]["variant"]["sidebearer_mu"] = 1e308.into(),
            "cases[0].case",
        );
        bad(
            &|v| v["cases"][1]["case"]["index"] = 0.into(),
            "appears twice",
        );
        bad(&|v| v["cases"][0]["extra"] = 1.into(), "extra");
        bad(
            &|v| v["settings"]["search"]["duration_s"] = (-1.0).into(),
            "duration_s",
        );
        bad(&|v| v["version"] = 1.into(), "version");
        bad(
            &|v| v["settings"]["study_file"] = "x".repeat(5000).into(),
            "settings.study_file",
        );
        // shards: equal settings, a duplicate with another result is refused
        let a = parse(&text(&[result(0, 62.0)]), "a").unwrap();
        let b = parse(&text(&[result(0, 62.0), result(1, 50.0)]), "b").unwrap();
        let m = merge(&[("a".into(), a.clone()), ("b".into(), b)]).unwrap();
        assert_eq!(m.cases.len(), 2);
        let c = parse(&text(&[result(0, 61.0)]), "c").unwrap();
        let e = merge(&[("a".into(), a.clone()), ("c".into(), c)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("another result") && e.contains("61"), "{e}");
        let mut other = a.clone();
        other.settings.search.duration = 4.0;
        let e = merge(&[("a".into(), a), ("d".into(), other)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("settings.search.duration_s") && e.contains("d:"),
            "{e}"
        );
    }

    /// Catches a merge that accepts an incomplete shard set, a shard twice, shards of
    /// different splits or of different raildyn builds, or that loses a case's runs.
    #[test]
    fn merge_refuses_incomplete_and_mixed_shard_sets() {
        let shard = |cases: &[CaseResult], k: usize, n: usize, commit: &str| {
            let mut v = serde_json::from_str::<serde_json::Value>(&text(cases)).unwrap();
            v["shard"] = serde_json::json!({ "k": k, "n": n });
            v["provenance"] = serde_json::json!({ "version": "0.1.0", "commit": commit });
            parse(&v.to_string(), &format!("s{k}")).unwrap()
        };
        let mut r0 = result(0, 62.0);
        r0.runs = vec![(
            61.0,
            crate::analysis::stability::DecayMeasure {
                peak_amplitude_m: 1e-3,
                final_amplitude_m: 1e-3,
                final_growth: 1.0,
                offset_m: 0.0,
                decay_rate_per_m: -1e-4,
                frequency_hz: 2.0,
                wavelength_m: 10.0,
                stable: true,
                duration_s: 8.0,
                sum_y_rms_n: 1e3,
                sum_y_rms_limit_n: 1e4,
                impulse_scale: 1.0,
            },
        )];
        let s1 = shard(&[r0], 1, 2, "abc");
        let s2 = shard(&[result(1, 50.0)], 2, 2, "abc");
        let m = merge(&[("s1".into(), s1.clone()), ("s2".into(), s2.clone())]).unwrap();
        assert_eq!(m.cases.len(), 2);
        assert_eq!(m.cases[0].runs.len(), 1, "the runs are kept");
        let e = merge(&[("s1".into(), s1.clone())]).unwrap_err().to_string();
        assert!(e.contains("shard 2/2 missing"), "{e}");
        let e = merge(&[("s1".into(), s1.clone()), ("t".into(), s1.clone())])
            .unwrap_err()
            .to_string();
        assert!(e.contains("given twice"), "{e}");
        let s3 = shard(&[result(1, 50.0)], 2, 3, "abc");
        let e = merge(&[("s1".into(), s1.clone()), ("s3".into(), s3)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("different splits"), "{e}");
        let other = shard(&[result(1, 50.0)], 2, 2, "def");
        let e = merge(&[("s1".into(), s1), ("o".into(), other)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("different raildyn versions"), "{e}");
    }
}
