//! The files of a sweep: a shard's `sweep.json` (what it is: the sweep's name and hash,
//! every point's hash and values, the shard K/N, the raildyn version and commit, start
//! and end times) and `points.jsonl` (one line per finished point, appended as each
//! finishes, so a stopped shard resumes where it stopped); merging the shards of a sweep
//! into `results.json`, `points.csv`, `tables.md` and a chart, refusing incomplete shard
//! sets, shards of other sweeps or of other raildyn versions (`docs/sweeps.md`).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{InputError, InputErrors};

/// `format` of a shard's `sweep.json`.
pub const SHARD_FORMAT: &str = "raildyn sweep shard";
/// `format` of a merged `results.json`.
pub const RESULTS_FORMAT: &str = "raildyn sweep results";
/// Version of both layouts.
pub const VERSION: u32 = 1;
/// The shard's description file.
pub const MANIFEST: &str = "sweep.json";
/// The shard's finished points, one JSON object a line.
pub const POINTS: &str = "points.jsonl";

/// Shard K of N.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardId {
    /// K (1-based).
    pub k: usize,
    /// N.
    pub n: usize,
}

/// A point of the sweep as listed in every shard's `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointRef {
    /// Position in the sweep.
    pub index: usize,
    /// Content hash.
    pub hash: String,
    /// The varied values by column.
    pub values: serde_json::Map<String, serde_json::Value>,
}

/// A shard's `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`SHARD_FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The raildyn version that ran it.
    pub raildyn: String,
    /// Its git commit (when built from a checkout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commit: Option<String>,
    /// The sweep's name.
    pub sweep: String,
    /// The sweep's hash (name, analysis, every point's values and hash).
    pub sweep_hash: String,
    /// The sweep file as named on the command line.
    pub sweep_file: String,
    /// The sweep's description.
    pub description: String,
    /// The analysis of each point.
    pub analysis: serde_json::Value,
    /// The varied columns.
    pub columns: Vec<String>,
    /// Which shard.
    pub shard: ShardId,
    /// The command line.
    pub command: String,
    /// When the shard started, UTC (ISO 8601).
    pub started_utc: String,
    /// When it finished (absent while running or when stopped).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finished_utc: Option<String>,
    /// Every point of the sweep.
    pub points: Vec<PointRef>,
    /// The distinct points this shard computes, by hash.
    pub shard_hashes: Vec<String>,
}

/// One finished point (a line of `points.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Record {
    /// Content hash of the point.
    pub hash: String,
    /// `ok` or `failed`.
    pub status: String,
    /// The analysis's figures.
    pub result: serde_json::Value,
    /// Wall time of the point [s].
    pub wall_s: f64,
    /// When it finished, UTC.
    pub finished_utc: String,
}

/// Now as ISO 8601 UTC.
pub fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    crate::output::iso8601(secs)
}

/// The manifest of shard `shard` of `sweep`, started now.
pub fn manifest(sweep: &super::Sweep, shard: ShardId) -> Manifest {
    let p = crate::output::Provenance::current();
    Manifest {
        format: SHARD_FORMAT.into(),
        version: VERSION,
        raildyn: p.version,
        commit: p.commit,
        sweep: sweep.name.clone(),
        sweep_hash: sweep.hash.clone(),
        sweep_file: sweep.file.clone(),
        description: sweep.description.clone(),
        analysis: serde_json::to_value(&sweep.analysis).unwrap_or_default(),
        columns: sweep.columns.clone(),
        shard,
        command: p.command,
        started_utc: now_utc(),
        finished_utc: None,
        points: sweep
            .points
            .iter()
            .map(|p| PointRef {
                index: p.index,
                hash: p.hash.clone(),
                values: p.values.clone(),
            })
            .collect(),
        shard_hashes: sweep
            .shard(shard.k, shard.n)
            .iter()
            .map(|p| p.hash.clone())
            .collect(),
    }
}

/// Write `text` to `path` through a temporary file and a rename (never half-written).
pub fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}

/// Write a shard's manifest into `dir`.
pub fn write_manifest(dir: &Path, m: &Manifest) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(m).map_err(std::io::Error::other)? + "\n";
    write_atomic(&dir.join(MANIFEST), &text)
}

/// Read a shard's manifest from `dir`.
pub fn read_manifest(dir: &Path) -> Result<Manifest, InputErrors> {
    let path = dir.join(MANIFEST);
    let name = path.display().to_string();
    let one = |field: &str, r: String| InputErrors(vec![InputError::new(&name, field, r)]);
    if !path.is_file() {
        return Err(one(
            "",
            format!(
                "no {MANIFEST}: {} is not the output of `raildyn sweep`",
                dir.display()
            ),
        ));
    }
    let text = crate::error::read_text_file(&path, &name).map_err(|e| InputErrors(vec![e]))?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    let m: Manifest = serde_path_to_error::deserialize(de).map_err(|e| {
        let p = e.path().to_string();
        one(
            if p == "." { "" } else { &p },
            format!("not a sweep shard: {}", e.into_inner()),
        )
    })?;
    if m.format != SHARD_FORMAT {
        return Err(one(
            "format",
            format!("`{}` is not `{SHARD_FORMAT}`", m.format),
        ));
    }
    if m.version != VERSION {
        return Err(one(
            "version",
            format!(
                "layout version {} (raildyn {}), this raildyn reads version {VERSION}: run the shard again",
                m.version, m.raildyn
            ),
        ));
    }
    if !(1..=m.shard.n).contains(&m.shard.k) {
        return Err(one(
            "shard",
            format!(
                "shard {}/{} is not K/N with 1 ≤ K ≤ N",
                m.shard.k, m.shard.n
            ),
        ));
    }
    // a sweep writes its values from TOML, which has no null: a null is an edit
    for (i, p) in m.points.iter().enumerate() {
        if let Some((column, _)) = p.values.iter().find(|(_, v)| holds_null(v)) {
            return Err(one(
                &format!("points[{i}].values.{column}"),
                "null is not a value a sweep writes (the file was edited): run the shard again"
                    .into(),
            ));
        }
    }
    Ok(m)
}

/// Whether `v` is or holds a JSON null.
fn holds_null(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Null => true,
        serde_json::Value::Array(a) => a.iter().any(holds_null),
        serde_json::Value::Object(o) => o.values().any(holds_null),
        _ => false,
    }
}

/// The finished points of the shard in `dir` by hash, and the length of the file's
/// complete lines (a shard stopped while writing leaves a partial last line, dropped).
pub fn read_records(dir: &Path) -> Result<(BTreeMap<String, Record>, u64), InputErrors> {
    let path = dir.join(POINTS);
    let name = path.display().to_string();
    if !path.exists() {
        return Ok((BTreeMap::new(), 0));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| {
        InputErrors(vec![InputError::new(
            &name,
            "",
            format!("cannot read: {e}"),
        )])
    })?;
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let mut out = BTreeMap::new();
    for (k, line) in text[..complete].lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let r: Record = serde_json::from_str(line).map_err(|e| {
            InputErrors(vec![InputError::new(
                &name,
                format!("line {}", k + 1),
                format!("not a finished sweep point: {e}"),
            )])
        })?;
        out.entry(r.hash.clone()).or_insert(r);
    }
    Ok((out, complete as u64))
}

/// Appends finished points to a shard's `points.jsonl`, one whole line at a time.
pub struct RecordWriter {
    file: std::sync::Mutex<std::fs::File>,
}

impl RecordWriter {
    /// Open `dir`'s `points.jsonl` for appending, cut to `keep` bytes (its complete lines).
    pub fn open(dir: &Path, keep: u64) -> std::io::Result<Self> {
        let f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(dir.join(POINTS))?;
        f.set_len(keep)?;
        Ok(Self {
            file: std::sync::Mutex::new(f),
        })
    }

    /// Append one record and flush it to the file.
    pub fn append(&self, r: &Record) -> std::io::Result<()> {
        let line = serde_json::to_string(r).map_err(std::io::Error::other)? + "\n";
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(line.as_bytes())?;
        f.flush()?;
        f.sync_data()
    }
}

/// A merged point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MergedPoint {
    /// Position in the sweep.
    pub index: usize,
    /// Content hash.
    pub hash: String,
    /// The varied values.
    pub values: serde_json::Map<String, serde_json::Value>,
    /// `ok` or `failed`.
    pub status: String,
    /// The analysis's figures.
    pub result: serde_json::Value,
    /// Wall time [s] (0 for a point that repeats an earlier one's computation).
    pub wall_s: f64,
    /// The shard that computed it.
    pub shard: usize,
}

/// A shard as it enters a merge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardInfo {
    /// Which shard.
    pub shard: ShardId,
    /// Its directory.
    pub dir: String,
    /// Its commit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commit: Option<String>,
    /// Its command line.
    pub command: String,
    /// Start, UTC.
    pub started_utc: String,
    /// End, UTC.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finished_utc: Option<String>,
}

/// The merged results of a sweep (`results.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Merged {
    /// [`RESULTS_FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// raildyn version of the shards.
    pub raildyn: String,
    /// Their commit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commit: Option<String>,
    /// Sweep name.
    pub sweep: String,
    /// Sweep hash.
    pub sweep_hash: String,
    /// Sweep file.
    pub sweep_file: String,
    /// Description.
    pub description: String,
    /// Analysis.
    pub analysis: serde_json::Value,
    /// Varied columns.
    pub columns: Vec<String>,
    /// The shards, K order.
    pub shards: Vec<ShardInfo>,
    /// Earliest shard start, UTC.
    pub started_utc: String,
    /// Latest shard end, UTC.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finished_utc: Option<String>,
    /// Every point, sweep order.
    pub points: Vec<MergedPoint>,
}

/// Merge the shards in `dirs`: one sweep, one raildyn version and commit, every shard
/// 1..N once and complete; each point gets the record of its hash.
pub fn merge(dirs: &[PathBuf]) -> Result<Merged, InputErrors> {
    let mut errors = Vec::new();
    let mut shards: Vec<(PathBuf, Manifest, BTreeMap<String, Record>)> = Vec::new();
    for d in dirs {
        match read_manifest(d).and_then(|m| read_records(d).map(|(r, _)| (m, r))) {
            Ok((m, r)) => shards.push((d.clone(), m, r)),
            Err(e) => errors.extend(e.0),
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    shards.sort_by_key(|(_, m, _)| m.shard.k);
    let Some((d0, first, _)) = shards.first() else {
        return Err(InputErrors(vec![InputError::new(
            "<command line>",
            "DIR",
            "no shard to merge",
        )]));
    };
    let name0 = d0.join(MANIFEST).display().to_string();
    for (d, m, _) in &shards[1..] {
        let name = d.join(MANIFEST).display().to_string();
        let mut e = |field: &str, r: String| errors.push(InputError::new(&name, field, r));
        if m.sweep_hash != first.sweep_hash {
            e(
                "sweep_hash",
                format!(
                    "a shard of sweep `{}` (hash {}), not of `{}` (hash {}) as {name0}: shards of different sweeps cannot be merged",
                    m.sweep,
                    crate::error::short_id(&m.sweep_hash),
                    first.sweep,
                    crate::error::short_id(&first.sweep_hash)
                ),
            );
        } else if m.raildyn != first.raildyn || m.commit != first.commit {
            let v = |m: &Manifest| {
                format!(
                    "raildyn {}{}",
                    m.raildyn,
                    m.commit.as_deref().map_or(String::new(), |c| format!(
                        " (commit {})",
                        crate::error::short_id(c)
                    ))
                )
            };
            e(
                "raildyn",
                format!(
                    "run by {}, {name0} by {}: shards of different raildyn versions cannot be merged (rerun one set with one build)",
                    v(m),
                    v(first)
                ),
            );
        } else if m.shard.n != first.shard.n {
            e(
                "shard",
                format!(
                    "shard {}/{}, but {name0} is shard {}/{}: shards of one sweep split in different numbers cannot be merged",
                    m.shard.k, m.shard.n, first.shard.k, first.shard.n
                ),
            );
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    let n = first.shard.n;
    let mut by_k: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    for (d, m, _) in &shards {
        if let Some(other) = by_k.insert(m.shard.k, d) {
            errors.push(InputError::new(
                d.join(MANIFEST).display().to_string(),
                "shard",
                format!(
                    "shard {}/{n} is given twice (also {})",
                    m.shard.k,
                    other.display()
                ),
            ));
        }
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| !by_k.contains_key(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        errors.push(InputError::new(
            "<command line>",
            "DIR",
            format!(
                "incomplete shard set of sweep `{}`: shard{} {} missing (given: {})",
                first.sweep,
                if missing.len() > 1 { "s" } else { "" },
                missing.join(", "),
                by_k.keys()
                    .map(|k| format!("{k}/{n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    for (d, m, r) in &shards {
        let absent = m
            .shard_hashes
            .iter()
            .filter(|h| !r.contains_key(*h))
            .count();
        if absent > 0 {
            errors.push(InputError::new(
                d.join(POINTS).display().to_string(),
                "",
                format!(
                    "shard {}/{n} is incomplete: {absent} of its {} points have no result ({}; finish it with `raildyn sweep … --shard {}/{n} --out {} --resume`)",
                    m.shard.k,
                    m.shard_hashes.len(),
                    if m.finished_utc.is_none() { "it was stopped before its end" } else { "its file lost lines" },
                    m.shard.k,
                    d.display()
                ),
            ));
        }
        let foreign = r.keys().filter(|h| !m.shard_hashes.contains(h)).count();
        if foreign > 0 {
            errors.push(InputError::new(
                d.join(POINTS).display().to_string(),
                "",
                format!("{foreign} results of points that are not this shard's: the file belongs to another sweep or shard"),
            ));
        }
    }
    let mut owner: BTreeMap<&str, (usize, &Record)> = BTreeMap::new();
    for (_, m, r) in &shards {
        for (h, rec) in r {
            owner.entry(h.as_str()).or_insert((m.shard.k, rec));
        }
    }
    // a point list edited apart from the shards' hashes names a point no shard ran
    for (i, p) in first.points.iter().enumerate() {
        if !owner.contains_key(p.hash.as_str()) {
            errors.push(InputError::new(
                &name0,
                format!("points[{i}].hash"),
                format!(
                    "point {} (hash {}) has no result in any shard: the point list does not match the shards' points (an edited file, or one of another sweep)",
                    p.index,
                    crate::error::short_id(&p.hash)
                ),
            ));
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    let mut seen = std::collections::BTreeSet::new();
    let points = first
        .points
        .iter()
        .map(|p| {
            let (k, rec) = owner[p.hash.as_str()];
            let repeat = !seen.insert(p.hash.clone());
            MergedPoint {
                index: p.index,
                hash: p.hash.clone(),
                values: p.values.clone(),
                status: rec.status.clone(),
                result: rec.result.clone(),
                wall_s: if repeat { 0.0 } else { rec.wall_s },
                shard: k,
            }
        })
        .collect();
    let finished = shards
        .iter()
        .map(|(_, m, _)| m.finished_utc.clone())
        .collect::<Option<Vec<_>>>();
    Ok(Merged {
        format: RESULTS_FORMAT.into(),
        version: VERSION,
        raildyn: first.raildyn.clone(),
        commit: first.commit.clone(),
        sweep: first.sweep.clone(),
        sweep_hash: first.sweep_hash.clone(),
        sweep_file: first.sweep_file.clone(),
        description: first.description.clone(),
        analysis: first.analysis.clone(),
        columns: first.columns.clone(),
        shards: shards
            .iter()
            .map(|(d, m, _)| ShardInfo {
                shard: m.shard,
                dir: d.display().to_string(),
                commit: m.commit.clone(),
                command: m.command.clone(),
                started_utc: m.started_utc.clone(),
                finished_utc: m.finished_utc.clone(),
            })
            .collect(),
        started_utc: shards
            .iter()
            .map(|(_, m, _)| m.started_utc.clone())
            .min()
            .unwrap_or_default(),
        finished_utc: finished.and_then(|f| f.into_iter().max()),
        points,
    })
}

/// The scalar figures of a result as (dotted key, value), in the result's order; long
/// lists (runs, modes) are left to `results.json`.
pub fn flatten(v: &serde_json::Value) -> Vec<(String, serde_json::Value)> {
    fn walk(v: &serde_json::Value, prefix: &str, out: &mut Vec<(String, serde_json::Value)>) {
        use serde_json::Value;
        let key = |k: &str| {
            if prefix.is_empty() {
                k.to_string()
            } else {
                format!("{prefix}.{k}")
            }
        };
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    if [
                        "runs",
                        "modes",
                        "missing",
                        "dominant",
                        "solver",
                        "equilibrium",
                        "programme",
                    ]
                    .contains(&k.as_str())
                    {
                        continue;
                    }
                    walk(x, &key(k), out);
                }
            }
            Value::Array(a) if a.len() <= 16 => {
                for (i, x) in a.iter().enumerate() {
                    walk(x, &key(&(i + 1).to_string()), out);
                }
            }
            Value::Array(_) => {}
            other => out.push((prefix.to_string(), other.clone())),
        }
    }
    let mut out = Vec::new();
    walk(v, "", &mut out);
    out
}

/// The headline figure of an analysis: (key in the flattened result, label, scale).
pub fn headline(analysis: &serde_json::Value) -> (&'static str, &'static str, f64) {
    match analysis.get("kind").and_then(|k| k.as_str()) {
        Some("critical_speed") => ("critical_speed_m_s", "critical speed [m/s]", 1.0),
        Some("curving") => ("wheels.1.max_y_over_q", "first wheel max Y/Q [-]", 1.0),
        Some("slant") => (
            "dq_total_ratio.1",
            "first wheel ΔQ/Q0 (twist and Q_anc) [-]",
            1.0,
        ),
        Some("eigen")
            if analysis
                .get("critical_range_m_s")
                .is_some_and(|r| !r.is_null()) =>
        {
            ("critical.speed_m_s", "linear critical speed [m/s]", 1.0)
        }
        Some("eigen") => (
            "hunting.damping_ratio",
            "hunting mode damping ratio [-]",
            1.0,
        ),
        _ => (
            "wheelsets.1.max_abs_y_m",
            "wheelset 1 peak lateral displacement [mm]",
            1e3,
        ),
    }
}

fn cell(v: Option<&serde_json::Value>) -> String {
    match v {
        None | Some(serde_json::Value::Null) => String::new(),
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(x) => x.to_string(),
    }
}

/// Every point as CSV: index, hash, status, the varied columns, every scalar figure.
pub fn csv(m: &Merged) -> String {
    let flat: Vec<Vec<(String, serde_json::Value)>> =
        m.points.iter().map(|p| flatten(&p.result)).collect();
    let mut keys: Vec<String> = Vec::new();
    for f in &flat {
        for (k, _) in f {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["index".to_string(), "hash".into(), "status".into()];
    header.extend(m.columns.iter().cloned());
    header.extend(keys.iter().cloned());
    let _ = w.write_record(&header);
    for (p, f) in m.points.iter().zip(&flat) {
        let map: BTreeMap<&str, &serde_json::Value> =
            f.iter().map(|(k, v)| (k.as_str(), v)).collect();
        let mut row = vec![p.index.to_string(), p.hash.clone(), p.status.clone()];
        row.extend(m.columns.iter().map(|c| cell(p.values.get(c))));
        row.extend(keys.iter().map(|k| cell(map.get(k.as_str()).copied())));
        let _ = w.write_record(&row);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// The sweep as a Markdown table: the varied values and the headline figure per point.
pub fn markdown(m: &Merged) -> String {
    let (key, label, scale) = headline(&m.analysis);
    let mut s = format!(
        "# Sweep `{}`\n\n{}{}raildyn {}{}, {} shard(s), {} points ({} distinct), analysis `{}`\n\n",
        m.sweep,
        m.description,
        if m.description.is_empty() { "" } else { "\n\n" },
        m.raildyn,
        m.commit.as_deref().map_or(String::new(), |c| format!(
            " (commit {})",
            crate::error::short_id(c)
        )),
        m.shards.len(),
        m.points.len(),
        m.points
            .iter()
            .map(|p| &p.hash)
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        m.analysis
            .get("kind")
            .and_then(|k| k.as_str())
            .unwrap_or("?"),
    );
    s += "| point |";
    for c in &m.columns {
        s += &format!(" {c} |");
    }
    s += &format!(" {label} | status |\n|---|");
    for _ in &m.columns {
        s += "---|";
    }
    s += "---|---|\n";
    for p in &m.points {
        s += &format!("| {} |", p.index);
        for c in &m.columns {
            s += &format!(" {} |", cell(p.values.get(c)));
        }
        let f = flatten(&p.result);
        let v = f
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| v.as_f64());
        let note = if p.status == "ok" {
            "ok".to_string()
        } else {
            cell(p.result.get("error")).replace('|', "/")
        };
        s += &format!(
            " {} | {note} |\n",
            v.map_or("—".into(), |v| format!("{:.4}", v * scale))
        );
    }
    s
}

/// The headline figure against the first varied column, one line per combination of the
/// others (`None`: the first column is not numeric or no point has the figure).
#[cfg(feature = "report")]
pub fn chart(m: &Merged) -> Option<String> {
    use crate::report::plot::{Chart, Series};
    let (key, label, scale) = headline(&m.analysis);
    let x_col = m.columns.first()?;
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for p in &m.points {
        let x = p.values.get(x_col)?.as_f64()?;
        let f = flatten(&p.result);
        let Some(y) = f
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| v.as_f64())
        else {
            continue;
        };
        let rest: Vec<String> = m.columns[1..]
            .iter()
            .map(|c| format!("{c} = {}", cell(p.values.get(c))))
            .collect();
        let name = if rest.is_empty() {
            m.sweep.clone()
        } else {
            rest.join(", ")
        };
        match series.iter_mut().find(|(n, _)| *n == name) {
            Some((_, pts)) => pts.push((x, y * scale)),
            None => series.push((name, vec![(x, y * scale)])),
        }
    }
    if series.iter().all(|(_, p)| p.is_empty()) || series.len() > 40 {
        return None;
    }
    let mut c = Chart::new(format!("Sweep {}: {label}", m.sweep), x_col.clone(), label);
    for (name, mut pts) in series {
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        c = c.with(Series::line(name, pts));
    }
    c.to_svg().ok()
}

/// No chart without the `report` feature (it draws the charts).
#[cfg(not(feature = "report"))]
pub fn chart(_m: &Merged) -> Option<String> {
    None
}

/// Write the merged results into `dir`: `results.json`, `points.csv`, `tables.md` and
/// `chart.svg` (when there is a chart).
pub fn write_merged(dir: &Path, m: &Merged) -> crate::Result<()> {
    use crate::output::{write_artifacts, Artifact};
    let json = serde_json::to_string_pretty(m)
        .map_err(|e| crate::Error::analysis("sweep results.json", e))?;
    let mut files = vec![
        Artifact::text("results.json", json + "\n"),
        Artifact::text("points.csv", csv(m)),
        Artifact::text("tables.md", markdown(m)),
    ];
    if let Some(svg) = chart(m) {
        files.push(Artifact::text("chart.svg", svg));
    }
    write_artifacts(dir, &files)
}
