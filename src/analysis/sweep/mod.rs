//! Parameter sweeps as data: a TOML sweep file names a base scenario, fixed values
//! (`[set]`), the parameters to vary (`[[parameter]]`: any scenario or vehicle model value
//! by its path, several paths at once, entry names with `*` wildcards), how their values
//! combine (grid, zipped lists, an explicit list of points, a seeded Latin hypercube) and
//! the analysis of each point (a run, a critical-speed search, an eigen analysis). Every
//! point is resolved — the scenario and vehicle documents edited and validated — before
//! anything runs, and hashed ([`hash::content_hash`] over its resolved documents and the
//! analysis), so that identical points are computed once (`docs/sweeps.md`).

pub mod hash;
pub mod results;
pub mod run;
pub mod study;

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{fmt_num, toml_error, InputError, InputErrors};
use crate::model::compose::{self, Source};
use crate::scenario::Scenario;

/// Most points one sweep may have.
pub const MAX_POINTS: usize = 100_000;

/// The top-level keys of a scenario file: a path starting with one of them edits the
/// scenario, any other path the vehicle model.
pub const SCENARIO_KEYS: &[&str] = &[
    "name",
    "description",
    "vehicle",
    "track",
    "start",
    "speed",
    "acceleration",
    "duration",
    "programme",
    "initial",
    "contact",
    "irregularities",
    "impulse",
    "field",
    "solver",
    "output",
];

/// How the parameters' values combine into points.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Design {
    /// Every combination (the last parameter varies fastest).
    #[default]
    Grid,
    /// The k-th values of every parameter together (lists of equal length).
    Zip,
    /// The `[[point]]` tables, each a set of path = value.
    List,
    /// A Latin hypercube of `samples` points over every parameter's `range`, from `seed`.
    Lhs,
}

/// `[sweep]`: name, base scenario and design.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    name: String,
    #[serde(default)]
    description: String,
    scenario: String,
    #[serde(default)]
    design: Design,
    #[serde(default)]
    samples: Option<usize>,
    #[serde(default)]
    seed: Option<u64>,
}

/// One path or several set to the same value.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum Paths {
    One(String),
    Many(Vec<String>),
}

/// `[[parameter]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParameterIn {
    path: Paths,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    values: Option<Vec<toml::Value>>,
    #[serde(default)]
    range: Option<[f64; 2]>,
    #[serde(default)]
    count: Option<usize>,
}

/// A sweep file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFileIn {
    sweep: Header,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    parameter: Vec<ParameterIn>,
    #[serde(default)]
    point: Vec<toml::Table>,
    analysis: run::Analysis,
}

/// One value set at one path, and where the sweep file gave it (for messages).
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// Dotted path (`speed`, `contact.conicity`, `sidebearer_friction_*.mu`).
    pub path: String,
    /// The value.
    pub value: toml::Value,
    /// The sweep file's field that gave it (`parameter[0].values`, `set.duration`).
    pub origin: String,
}

/// A point of the sweep, resolved: what it varies, its documents and its hash.
#[derive(Debug, Clone)]
pub struct Point {
    /// Position in the sweep (0-based).
    pub index: usize,
    /// The varied values by column name (the fixed `[set]` values are not listed).
    pub values: serde_json::Map<String, serde_json::Value>,
    /// The edited scenario document (TOML text).
    pub scenario_text: String,
    /// The edited, composed vehicle model document.
    pub model: toml::Table,
    /// Where the vehicle came from (for messages).
    pub model_source: String,
    /// Content hash of the resolved point (model, scenario, analysis).
    pub hash: String,
}

/// A sweep read and resolved: every point checked and hashed.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep file (as named on the command line).
    pub file: String,
    /// Its name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The base scenario's source.
    pub scenario: Source,
    /// The design.
    pub design: Design,
    /// The varied columns, in the file's order.
    pub columns: Vec<String>,
    /// The analysis of each point.
    pub analysis: run::Analysis,
    /// Every point, in sweep order.
    pub points: Vec<Point>,
    /// Hash of the whole sweep: its name, analysis and every point's values and hash.
    pub hash: String,
}

impl Sweep {
    /// The distinct point hashes in first-seen order (what is computed).
    pub fn unique_hashes(&self) -> Vec<String> {
        let mut seen = std::collections::BTreeSet::new();
        self.points
            .iter()
            .filter(|p| seen.insert(p.hash.clone()))
            .map(|p| p.hash.clone())
            .collect()
    }

    /// The distinct points of shard `k` of `n` (1-based): every n-th distinct point,
    /// so that a point shared by several grid positions is computed by one shard only.
    pub fn shard(&self, k: usize, n: usize) -> Vec<&Point> {
        let mut seen = std::collections::BTreeSet::new();
        self.points
            .iter()
            .filter(|p| seen.insert(p.hash.clone()))
            .enumerate()
            .filter(|(i, _)| i % n == k - 1)
            .map(|(_, p)| p)
            .collect()
    }

    /// The scenario of a point, built (its vehicle assembled, its track loaded).
    pub fn scenario(&self, p: &Point) -> Result<Scenario, InputErrors> {
        let model = crate::model::from_table(p.model.clone(), &p.model_source)?;
        crate::scenario::parse_with_vehicle(&p.scenario_text, &self.scenario, model)
    }
}

/// A scenario with values set at paths as a sweep's `[set]` sets them (a scenario key
/// edits the scenario, any other path the vehicle model, `ENTRY.FIELD` with `*` wildcards),
/// then built and checked. `text` is the scenario document of `source`; `vehicle` replaces
/// the vehicle the scenario names; an error on an assignment names its origin as the field
/// of `origin_file` (the caller's name for messages).
pub fn edit_scenario(
    source: &Source,
    text: &str,
    vehicle: Option<&Source>,
    assigns: &[Assignment],
    origin_file: &str,
) -> Result<Scenario, InputErrors> {
    let base: toml::Table =
        toml::from_str(text).map_err(|e| toml_error(&source.display(), text, &e, ""))?;
    let mut resolver = Resolver {
        vehicle: vehicle.cloned(),
        ..Resolver::default()
    };
    let r = resolver.resolve(
        origin_file,
        source,
        &base,
        assigns,
        &serde_json::Value::Null,
    )?;
    let model = crate::model::from_table(r.model, &r.model_source)?;
    crate::scenario::parse_with_vehicle(&r.scenario_text, source, model)
}

fn one(file: &str, field: impl Into<String>, reason: impl Into<String>) -> InputErrors {
    InputErrors(vec![InputError::new(file, field, reason)])
}

/// Read and resolve the sweep file at `path`.
pub fn load(path: &Path) -> Result<Sweep, InputErrors> {
    let name = path.display().to_string();
    let text = crate::error::read_text_file(path, &name).map_err(|e| InputErrors(vec![e]))?;
    parse(&text, &name, path.parent().unwrap_or(Path::new(".")))
}

/// Parse and resolve a sweep file's text read from `name`; its scenario file is looked
/// up relative to `dir` (or is an embedded scenario).
pub fn parse(text: &str, name: &str, dir: &Path) -> Result<Sweep, InputErrors> {
    if let Ok(t) = toml::from_str::<toml::Table>(text) {
        if t.contains_key("study") && !t.contains_key("sweep") {
            return Err(one(
                name,
                "study",
                "this is a study file (a [study] table and its [[group]]s of cases), not a \
                 sweep: run it with `raildyn stability --study-file FILE` (docs/stability.md §4)",
            ));
        }
    }
    let f: SweepFileIn = crate::error::parse_toml(text, name)?;
    let h = &f.sweep;
    if h.name.trim().is_empty() || h.name.chars().count() > 200 {
        return Err(one(
            name,
            "sweep.name",
            "must be a name of 1 to 200 characters",
        ));
    }
    f.analysis.check(name)?;
    // the base scenario: a file next to the sweep file, or an embedded one
    let stem = h.scenario.strip_suffix(".toml").unwrap_or(&h.scenario);
    let candidate = dir.join(&h.scenario);
    let embedded = crate::scenario::EMBEDDED.iter().find(|(n, _)| *n == stem);
    let (source, base_text) = if candidate.is_file() {
        let t = crate::error::read_text_file(&candidate, &candidate.display().to_string())
            .map_err(|e| InputErrors(vec![e]))?;
        (Source::File(candidate), t)
    } else if let Some((n, t)) = embedded {
        (Source::Embedded(n.to_string()), t.to_string())
    } else {
        let known: Vec<&str> = crate::scenario::EMBEDDED.iter().map(|(n, _)| *n).collect();
        return Err(one(
            name,
            "sweep.scenario",
            format!(
                "`{}` is neither a file next to the sweep file nor a built-in scenario ({})",
                h.scenario,
                known.join(", ")
            ),
        ));
    };
    let base: toml::Table = toml::from_str(&base_text)
        .map_err(|e| toml_error(&source.display(), &base_text, &e, ""))?;
    let fixed = flatten(&f.set, "set", "");
    let (columns, combos) = design(&f, name)?;
    if combos.len() > MAX_POINTS {
        return Err(one(
            name,
            "sweep",
            format!(
                "{} points, more than the {MAX_POINTS} a sweep may have",
                combos.len()
            ),
        ));
    }
    let analysis_json = serde_json::to_value(&f.analysis).unwrap_or_default();
    let mut resolver = Resolver::default();
    let mut points = Vec::new();
    let mut errors = Vec::new();
    let mut checked = std::collections::BTreeSet::new();
    let mut seen = std::collections::BTreeSet::new();
    let mut repeated = 0usize;
    for (index, combo) in combos.into_iter().enumerate() {
        let mut assigns = fixed.clone();
        let mut values = serde_json::Map::new();
        for (column, list) in combo {
            if let Some(first) = list.first() {
                values.insert(column, toml_to_json(&first.value));
            }
            assigns.extend(list);
        }
        match resolver.resolve(name, &source, &base, &assigns, &analysis_json) {
            Ok(r) => {
                let p = Point {
                    index,
                    values,
                    scenario_text: r.scenario_text,
                    model: r.model,
                    model_source: r.model_source,
                    hash: r.hash,
                };
                // every distinct point is built once here: a bad value fails before any run
                if !checked.insert(p.hash.clone()) {
                    points.push(p);
                } else if let Err(e) = resolver.check(&source, &p) {
                    for (key, x) in point_errors(name, &p, e, &r.touched) {
                        if seen.insert(key) {
                            errors.push(x);
                        } else {
                            repeated += 1;
                        }
                    }
                } else {
                    points.push(p);
                }
            }
            Err(e) => {
                for x in e.0 {
                    if seen.insert((x.field.clone(), x.reason.clone())) {
                        errors.push(x);
                    } else {
                        repeated += 1;
                    }
                }
            }
        }
        if errors.len() >= 20 {
            break;
        }
    }
    if !errors.is_empty() {
        if repeated > 0 {
            errors.push(InputError::new(
                name,
                "",
                format!("({repeated} more points with the same errors)"),
            ));
        }
        return Err(InputErrors(errors));
    }
    let listing: Vec<serde_json::Value> = points
        .iter()
        .map(|p| serde_json::json!({"hash": p.hash, "values": p.values}))
        .collect();
    let hash = hash::content_hash(&serde_json::json!({
        "name": h.name,
        "analysis": analysis_json,
        "points": listing,
    }));
    Ok(Sweep {
        file: name.to_string(),
        name: h.name.clone(),
        description: h.description.clone(),
        scenario: source,
        design: h.design,
        columns,
        analysis: f.analysis,
        points,
        hash,
    })
}

/// The errors of a point's scenario or vehicle as errors of the sweep file: an error on
/// a field that one of the point's values set names that value's field of the sweep
/// file; any other names the point and its values.
fn point_errors(
    file: &str,
    p: &Point,
    e: InputErrors,
    touched: &[(String, String)],
) -> Vec<((String, String), InputError)> {
    let values: Vec<String> = p.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    let here = format!("point {} ({})", p.index, values.join(", "));
    e.0.into_iter()
        .map(|x| {
            let doc = if x.file == p.model_source {
                "model"
            } else {
                "scenario"
            };
            let key = format!("{doc}:{}", x.field);
            let origin = touched.iter().find(|(t, _)| {
                !x.field.is_empty()
                    && (key == *t
                        || key.starts_with(&format!("{t}."))
                        || key.starts_with(&format!("{t}[")))
            });
            match origin {
                Some((_, origin)) => (
                    (origin.clone(), x.reason.clone()),
                    InputError::new(
                        file,
                        origin,
                        format!("{} (`{}` of {}, {here})", x.reason, x.field, x.file),
                    ),
                ),
                None => (
                    (x.field.clone(), x.reason.clone()),
                    InputError::new(
                        file,
                        &here,
                        format!("the point's scenario does not build: {x}"),
                    ),
                ),
            }
        })
        .collect()
}

/// A point's assignments by column: (column name, the assignments of that column).
type Combo = Vec<(String, Vec<Assignment>)>;

/// The columns and the points of the sweep's design.
fn design(f: &SweepFileIn, name: &str) -> Result<(Vec<String>, Vec<Combo>), InputErrors> {
    let h = &f.sweep;
    let mut errors = Vec::new();
    let mut e = |field: String, reason: String| errors.push(InputError::new(name, field, reason));
    if h.design == Design::List {
        if !f.parameter.is_empty() {
            e(
                "parameter".into(),
                "design = \"list\" takes its points from [[point]], not [[parameter]]".into(),
            );
        }
        if f.point.is_empty() {
            e(
                "point".into(),
                "design = \"list\" needs at least one [[point]]".into(),
            );
        }
    } else {
        if f.parameter.is_empty() {
            e(
                "parameter".into(),
                "needs at least one [[parameter]] (or design = \"list\" with [[point]])".into(),
            );
        }
        if !f.point.is_empty() {
            e(
                "point".into(),
                format!(
                    "[[point]] belongs to design = \"list\", the design is {:?}",
                    h.design
                )
                .to_lowercase(),
            );
        }
    }
    if h.design != Design::Lhs && (h.samples.is_some() || h.seed.is_some()) {
        e(
            "sweep.samples".into(),
            "samples and seed belong to design = \"lhs\"".into(),
        );
    }
    let mut columns = Vec::new();
    let mut lists: Vec<Vec<toml::Value>> = Vec::new();
    let mut paths: Vec<Vec<String>> = Vec::new();
    for (k, p) in f.parameter.iter().enumerate() {
        let ps = match &p.path {
            Paths::One(s) => vec![s.clone()],
            Paths::Many(v) => v.clone(),
        };
        if ps.is_empty() || ps.iter().any(|s| s.trim().is_empty()) {
            e(
                format!("parameter[{k}].path"),
                "needs a non-empty path".into(),
            );
        }
        let column = p.name.clone().unwrap_or_else(|| ps.join("+"));
        if columns.contains(&column) {
            e(
                format!("parameter[{k}].path"),
                format!("`{column}` is varied twice"),
            );
        }
        columns.push(column);
        paths.push(ps);
        let field = |s: &str| format!("parameter[{k}].{s}");
        let values = match (&p.values, p.range, p.count, h.design) {
            (Some(_), Some(_), _, _) => {
                e(
                    field("range"),
                    "give either values or range, not both".into(),
                );
                Vec::new()
            }
            (Some(v), None, None, Design::Grid | Design::Zip) => {
                if v.is_empty() {
                    e(field("values"), "needs at least one value".into());
                }
                v.clone()
            }
            (Some(_), None, Some(_), _) => {
                e(
                    field("count"),
                    "count goes with range, not with values".into(),
                );
                Vec::new()
            }
            (None, Some([lo, hi]), count, Design::Grid | Design::Zip) => {
                let Some(n) = count else {
                    e(
                        field("count"),
                        "a range needs a count (number of values, ends included)".into(),
                    );
                    continue;
                };
                if !(lo.is_finite() && hi.is_finite() && (1..=MAX_POINTS).contains(&n)) {
                    e(
                        field("range"),
                        format!(
                            "needs finite ends and a count in 1..={MAX_POINTS}, got [{}, {}] and {n}",
                            fmt_num(lo),
                            fmt_num(hi)
                        ),
                    );
                    continue;
                }
                (0..n)
                    .map(|i| {
                        let t = if n == 1 {
                            0.0
                        } else {
                            i as f64 / (n - 1) as f64
                        };
                        toml::Value::Float(lo + t * (hi - lo))
                    })
                    .collect()
            }
            (None, Some([lo, hi]), None, Design::Lhs) => {
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    e(
                        field("range"),
                        format!(
                            "needs finite ends, low first, got [{}, {}]",
                            fmt_num(lo),
                            fmt_num(hi)
                        ),
                    );
                }
                vec![toml::Value::Float(lo), toml::Value::Float(hi)]
            }
            (_, _, _, Design::Lhs) => {
                e(field("range"), "design = \"lhs\" samples each parameter's range = [low, high] (no values or count)".into());
                Vec::new()
            }
            (None, None, _, _) => {
                e(
                    field("values"),
                    "give values = [...] or range = [low, high] with count".into(),
                );
                Vec::new()
            }
            (None, Some(_), _, Design::List) | (Some(_), None, None, Design::List) => Vec::new(),
        };
        lists.push(values);
    }
    let as_assign = |k: usize, v: &toml::Value, origin: &str| -> Vec<Assignment> {
        paths[k]
            .iter()
            .map(|p| Assignment {
                path: p.clone(),
                value: v.clone(),
                origin: origin.to_string(),
            })
            .collect()
    };
    let mut combos: Vec<Combo> = Vec::new();
    match h.design {
        Design::Grid => {
            let total = lists
                .iter()
                .map(Vec::len)
                .try_fold(1usize, |a, n| a.checked_mul(n));
            if total.is_none_or(|t| t > MAX_POINTS) {
                e(
                    "parameter".into(),
                    format!("the grid has more than the {MAX_POINTS} points a sweep may have"),
                );
            } else if errors_empty(&lists) {
                let mut idx = vec![0usize; lists.len()];
                'outer: loop {
                    combos.push(
                        (0..lists.len())
                            .map(|k| {
                                let origin = format!("parameter[{k}].values[{}]", idx[k]);
                                (columns[k].clone(), as_assign(k, &lists[k][idx[k]], &origin))
                            })
                            .collect(),
                    );
                    let mut k = lists.len();
                    loop {
                        if k == 0 {
                            break 'outer;
                        }
                        k -= 1;
                        idx[k] += 1;
                        if idx[k] < lists[k].len() {
                            break;
                        }
                        idx[k] = 0;
                    }
                }
            }
        }
        Design::Zip => {
            let n = lists.first().map_or(0, Vec::len);
            for (k, l) in lists.iter().enumerate() {
                if l.len() != n {
                    e(
                        format!("parameter[{k}].values"),
                        format!(
                            "design = \"zip\" pairs the k-th values of every parameter: {} values here, {n} in parameter[0]",
                            l.len()
                        ),
                    );
                }
            }
            if lists.iter().all(|l| l.len() == n) {
                for i in 0..n {
                    combos.push(
                        (0..lists.len())
                            .map(|k| {
                                let origin = format!("parameter[{k}].values[{i}]");
                                (columns[k].clone(), as_assign(k, &lists[k][i], &origin))
                            })
                            .collect(),
                    );
                }
            }
        }
        Design::Lhs => {
            let n = h.samples.unwrap_or(0);
            if !(1..=MAX_POINTS).contains(&n) {
                e(
                    "sweep.samples".into(),
                    format!("design = \"lhs\" needs samples in 1..={MAX_POINTS}"),
                );
            } else if lists.iter().all(|l| l.len() == 2) {
                let mut rng = crate::track::rng::Xoshiro256::seed_from_u64(h.seed.unwrap_or(0));
                // one stratified permutation per parameter, a uniform draw in each stratum
                let mut cols: Vec<Vec<f64>> = Vec::new();
                for l in &lists {
                    let (lo, hi) = (
                        l[0].as_float().unwrap_or(0.0),
                        l[1].as_float().unwrap_or(0.0),
                    );
                    let mut perm: Vec<usize> = (0..n).collect();
                    for i in (1..n).rev() {
                        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
                        perm.swap(i, j);
                    }
                    cols.push(
                        perm.iter()
                            .map(|&s| lo + (s as f64 + rng.next_f64()) / n as f64 * (hi - lo))
                            .collect(),
                    );
                }
                for i in 0..n {
                    combos.push(
                        cols.iter()
                            .enumerate()
                            .map(|(k, col)| {
                                let origin = format!("parameter[{k}].range (sample {i})");
                                (
                                    columns[k].clone(),
                                    as_assign(k, &toml::Value::Float(col[i]), &origin),
                                )
                            })
                            .collect(),
                    );
                }
            }
        }
        Design::List => {
            for (i, t) in f.point.iter().enumerate() {
                let flat = flatten(t, &format!("point[{i}]"), "");
                if flat.is_empty() {
                    e(format!("point[{i}]"), "sets no value".into());
                }
                let mut combo = Vec::new();
                for a in flat {
                    if !columns.contains(&a.path) {
                        columns.push(a.path.clone());
                    }
                    combo.push((a.path.clone(), vec![a]));
                }
                combos.push(combo);
            }
        }
    }
    if !errors.is_empty() {
        return Err(InputErrors(errors));
    }
    Ok((columns, combos))
}

fn errors_empty(lists: &[Vec<toml::Value>]) -> bool {
    lists.iter().all(|l| !l.is_empty())
}

/// A table of values as assignments at dotted paths (nested tables are paths).
fn flatten(t: &toml::Table, origin: &str, prefix: &str) -> Vec<Assignment> {
    let mut out = Vec::new();
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(inner) => out.extend(flatten(inner, origin, &path)),
            _ => out.push(Assignment {
                path: path.clone(),
                value: v.clone(),
                origin: format!("{origin}.{path}"),
            }),
        }
    }
    out
}

/// A TOML value as JSON (dates as their text).
pub fn toml_to_json(v: &toml::Value) -> serde_json::Value {
    match v {
        toml::Value::String(s) => s.clone().into(),
        toml::Value::Integer(i) => (*i).into(),
        toml::Value::Float(f) => serde_json::Number::from_f64(*f)
            .map_or(serde_json::Value::Null, serde_json::Value::Number),
        toml::Value::Boolean(b) => (*b).into(),
        toml::Value::Datetime(d) => d.to_string().into(),
        toml::Value::Array(a) => a.iter().map(toml_to_json).collect(),
        toml::Value::Table(t) => t
            .iter()
            .map(|(k, v)| (k.clone(), toml_to_json(v)))
            .collect::<serde_json::Map<_, _>>()
            .into(),
    }
}

/// A point's documents after its assignments, its hash, and which document fields the
/// assignments set (`scenario:PATH` or `model:PATH`, serde's path form) with their origin.
struct Resolved {
    scenario_text: String,
    model: toml::Table,
    model_source: String,
    hash: String,
    touched: Vec<(String, String)>,
}

/// Composes each vehicle once, and applies a point's assignments.
#[derive(Default)]
struct Resolver {
    models: BTreeMap<String, toml::Table>,
    /// The vehicle instead of the one the scenario's `vehicle` names.
    vehicle: Option<Source>,
}

impl Resolver {
    /// The edited scenario text, the edited vehicle document, its source and the hash.
    fn resolve(
        &mut self,
        file: &str,
        source: &Source,
        base: &toml::Table,
        assigns: &[Assignment],
        analysis: &serde_json::Value,
    ) -> Result<Resolved, InputErrors> {
        let mut errors = Vec::new();
        let mut touched: Vec<(String, String)> = Vec::new();
        let mut scenario = base.clone();
        let (scen, model): (Vec<&Assignment>, Vec<&Assignment>) = assigns
            .iter()
            .partition(|a| SCENARIO_KEYS.contains(&a.path.split('.').next().unwrap_or_default()));
        for a in scen {
            let segs: Vec<&str> = a.path.split('.').collect();
            let mut t = Vec::new();
            if let Err(r) = set_path(&mut scenario, &segs, &a.value, "the scenario", &mut t) {
                errors.push(InputError::new(
                    file,
                    &a.origin,
                    format!("`{}`: {r}", a.path),
                ));
            }
            touched.extend(
                t.into_iter()
                    .map(|d| (format!("scenario:{d}"), a.origin.clone())),
            );
        }
        let reference = match scenario.get("vehicle") {
            Some(toml::Value::String(s)) => s.clone(),
            _ => return Err(one(file, "sweep.scenario", "the scenario names no vehicle")),
        };
        let vsrc = match &self.vehicle {
            Some(v) => v.clone(),
            None => crate::scenario::vehicle_source(source, &reference)?,
        };
        let key = vsrc.display();
        if !self.models.contains_key(&key) {
            let c = compose::compose(&vsrc)?;
            self.models.insert(key.clone(), c.table);
        }
        let mut m = self.models[&key].clone();
        for a in model {
            let mut t = Vec::new();
            if let Err(r) = set_model_path(&mut m, &a.path, &a.value, &key, &mut t) {
                errors.push(InputError::new(
                    file,
                    &a.origin,
                    format!("`{}`: {r}", a.path),
                ));
            }
            touched.extend(
                t.into_iter()
                    .map(|d| (format!("model:{d}"), a.origin.clone())),
            );
        }
        if !errors.is_empty() {
            return Err(InputErrors(errors));
        }
        let text = toml::to_string(&scenario)
            .map_err(|e| one(file, "", format!("cannot write the point's scenario: {e}")))?;
        let mut scen_json = toml_to_json(&toml::Value::Table(scenario));
        if let Some(o) = scen_json.as_object_mut() {
            // what the point computes, not what it is called
            o.remove("vehicle");
            o.remove("name");
            o.remove("description");
        }
        let mut model_json = toml_to_json(&toml::Value::Table(m.clone()));
        if let Some(o) = model_json.get_mut("model").and_then(|x| x.as_object_mut()) {
            o.remove("name");
            o.remove("description");
        }
        let hash = hash::content_hash(&serde_json::json!({
            "format": "raildyn sweep point 1",
            "scenario": scen_json,
            "model": model_json,
            "analysis": analysis,
        }));
        Ok(Resolved {
            scenario_text: text,
            model: m,
            model_source: key,
            hash,
            touched,
        })
    }

    /// Build a point's scenario once (every error before any run).
    fn check(&self, source: &Source, p: &Point) -> Result<(), InputErrors> {
        let model = crate::model::from_table(p.model.clone(), &p.model_source)?;
        crate::scenario::parse_with_vehicle(&p.scenario_text, source, model).map(|_| ())
    }
}

/// The TOML type of a value, for messages.
fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// Set `value` at the path `segs` in `table` (numeric segments index arrays); `what`
/// names the document in messages. An existing value keeps its type (an integer may
/// become a number and a number an integer).
fn set_path(
    table: &mut toml::Table,
    segs: &[&str],
    value: &toml::Value,
    what: &str,
    touched: &mut Vec<String>,
) -> Result<(), String> {
    set_in_table(table, segs, value, what, "", "", touched)
}

fn set_in_table(
    table: &mut toml::Table,
    segs: &[&str],
    value: &toml::Value,
    what: &str,
    prefix: &str,
    doc: &str,
    touched: &mut Vec<String>,
) -> Result<(), String> {
    let (first, rest) = segs.split_first().ok_or("empty path")?;
    let at = if prefix.is_empty() {
        first.to_string()
    } else {
        format!("{prefix}.{first}")
    };
    let doc = if doc.is_empty() {
        first.to_string()
    } else {
        format!("{doc}.{first}")
    };
    if first.is_empty() {
        return Err("an empty segment in the path".into());
    }
    if rest.is_empty() {
        let v = coerce(table.get(*first), value, &at, what)?;
        table.insert(first.to_string(), v);
        touched.push(doc);
        return Ok(());
    }
    let slot = table
        .entry(first.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    set_in_value(slot, rest, value, what, &at, &doc, touched)
}

fn set_in_value(
    slot: &mut toml::Value,
    segs: &[&str],
    value: &toml::Value,
    what: &str,
    at: &str,
    doc: &str,
    touched: &mut Vec<String>,
) -> Result<(), String> {
    match slot {
        toml::Value::Table(t) => set_in_table(t, segs, value, what, at, doc, touched),
        toml::Value::Array(a) => {
            let (first, rest) = segs.split_first().ok_or("empty path")?;
            let i: usize = first.parse().map_err(|_| {
                format!(
                    "`{at}` in {what} is an array: index it by number (`{at}.0`), not `{first}`"
                )
            })?;
            let len = a.len();
            let item = a
                .get_mut(i)
                .ok_or_else(|| format!("`{at}` in {what} has {len} entries, no index {i}"))?;
            let here = format!("{at}.{i}");
            let doc = format!("{doc}[{i}]");
            if rest.is_empty() {
                *item = coerce(Some(item), value, &here, what)?;
                touched.push(doc);
                Ok(())
            } else {
                set_in_value(item, rest, value, what, &here, &doc, touched)
            }
        }
        other => Err(format!(
            "`{at}` in {what} is {}, not a table with a `{}`",
            type_name(other),
            segs[0]
        )),
    }
}

/// `value` to replace `old`: the same TOML type (integers and numbers interchange).
fn coerce(
    old: Option<&toml::Value>,
    value: &toml::Value,
    at: &str,
    what: &str,
) -> Result<toml::Value, String> {
    use toml::Value as V;
    match (old, value) {
        (None, v) => Ok(v.clone()),
        (Some(V::Float(_)), V::Integer(i)) => Ok(V::Float(*i as f64)),
        (Some(V::Integer(_)), V::Float(f)) if f.fract() == 0.0 && f.abs() < 9e15 => {
            Ok(V::Integer(*f as i64))
        }
        (Some(o), v) if std::mem::discriminant(o) == std::mem::discriminant(v) => Ok(v.clone()),
        (Some(o), v) => Err(format!(
            "`{at}` in {what} is {} ({o}), the sweep gives {} ({v})",
            type_name(o),
            type_name(v)
        )),
    }
}

/// Set a vehicle model value: a path into the model document (`model.gravity`,
/// `friction_surface_type.sidebearer.mu`, `body.0.mass`), or `ENTRY.FIELD…` where ENTRY
/// is the name of an entry of any of its arrays (a body, a wheelset, an element; `*`
/// matches any text, every matching entry is set).
fn set_model_path(
    model: &mut toml::Table,
    path: &str,
    value: &toml::Value,
    source: &str,
    touched: &mut Vec<String>,
) -> Result<(), String> {
    let what = format!("vehicle {source}");
    let segs: Vec<&str> = path.split('.').collect();
    let first = segs[0];
    if model.contains_key(first) {
        return set_in_table(model, &segs, value, &what, "", "", touched);
    }
    let rest = &segs[1..];
    let mut names = Vec::new();
    let mut hits = 0;
    for (key, v) in model.iter_mut() {
        let toml::Value::Array(entries) = v else {
            continue;
        };
        for (i, e) in entries.iter_mut().enumerate() {
            let Some(name) = e.get("name").and_then(|n| n.as_str()).map(str::to_string) else {
                continue;
            };
            if glob(first, &name) {
                if rest.is_empty() {
                    return Err(format!(
                        "names the entry `{name}` ({key}) of {what}: add the field to set, e.g. `{name}.mu`"
                    ));
                }
                set_in_value(
                    e,
                    rest,
                    value,
                    &what,
                    &format!("{key}.{i} ({name})"),
                    &format!("{key}[{i}]"),
                    touched,
                )?;
                hits += 1;
            } else {
                names.push(name);
            }
        }
    }
    if hits == 0 {
        names.sort();
        let shown: Vec<&str> = names.iter().take(12).map(String::as_str).collect();
        return Err(format!(
            "no scenario key ({}), no key of {what} and no entry of it named `{first}` (entries: {}{})",
            SCENARIO_KEYS.join(", "),
            shown.join(", "),
            if names.len() > shown.len() { ", …" } else { "" }
        ));
    }
    Ok(())
}

/// Whether `name` matches `pattern` (`*` any text, `?` one character).
pub fn glob(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    let (mut i, mut j) = (0, 0);
    let (mut star, mut mark) = (None, 0);
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some(i);
            mark = j;
            i += 1;
        } else if let Some(s) = star {
            i = s + 1;
            mark += 1;
            j = mark;
        } else {
            return false;
        }
    }
    while i < p.len() && p[i] == '*' {
        i += 1;
    }
    i == p.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a wildcard that matches too much or too little.
    #[test]
    fn globs_match_entry_names() {
        assert!(glob("sidebearer_friction_*", "sidebearer_friction_11"));
        assert!(glob("*_11", "sidebearer_friction_11"));
        assert!(glob("side?earer*", "sidebearer_friction_11"));
        assert!(!glob("sidebearer_friction_1", "sidebearer_friction_11"));
        assert!(!glob("*_12", "sidebearer_friction_11"));
    }

    const GRID: &str = r#"
[sweep]
name = "grid"
scenario = "y25_tare_straight"
[set]
duration = 0.05
contact.level = "conicity"
[[parameter]]
path = "sidebearer_friction_*.mu"
name = "mu"
values = [0.1, 0.1, 0.3]
[[parameter]]
path = "speed"
range = [10.0, 20.0]
count = 2
[analysis]
kind = "run"
"#;

    /// Catches a design that drops or reorders points, an edit that misses its element,
    /// and identical points that would be computed twice.
    #[test]
    fn grid_points_edit_the_named_values() {
        let s = parse(GRID, "grid.toml", Path::new(".")).unwrap();
        assert_eq!(s.points.len(), 6);
        assert_eq!(s.columns, ["mu", "speed"]);
        let v: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| {
                (
                    p.values["mu"].as_f64().unwrap(),
                    p.values["speed"].as_f64().unwrap(),
                )
            })
            .collect();
        assert_eq!(
            v,
            [
                (0.1, 10.0),
                (0.1, 20.0),
                (0.1, 10.0),
                (0.1, 20.0),
                (0.3, 10.0),
                (0.3, 20.0)
            ]
        );
        // the repeated μ = 0.1 gives the same points: four distinct computations
        assert_eq!(s.unique_hashes().len(), 4);
        assert_eq!(s.points[0].hash, s.points[2].hash);
        let total: usize = (1..=3).map(|k| s.shard(k, 3).len()).sum();
        assert_eq!(total, 4);
        let sc = s.scenario(&s.points[4]).unwrap();
        let mus: Vec<f64> = sc
            .vehicle
            .system
            .elements
            .iter()
            .filter_map(|e| match &e.element {
                crate::elements::Element::FrictionSurface(f) if e.name.contains("sidebearer") => {
                    Some(f.law.mu)
                }
                _ => None,
            })
            .collect();
        assert_eq!(mus, [0.3; 4]);
        assert_eq!(sc.initial_speed(), 10.0);
        assert_eq!(sc.duration, 0.05);
    }

    /// Catches a bad path or value that is accepted, or an error that does not name the
    /// sweep file's field.
    #[test]
    fn bad_paths_and_values_name_the_field() {
        let bad = GRID.replace("sidebearer_friction_*.mu", "no_such_element.mu");
        let e = parse(&bad, "grid.toml", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("grid.toml") && e.contains("parameter[0]") && e.contains("no_such_element"),
            "{e}"
        );
        let bad = GRID.replace("values = [0.1, 0.1, 0.3]", "values = [\"high\"]");
        let e = parse(&bad, "grid.toml", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("parameter[0].values[0]") && e.contains("string"),
            "{e}"
        );
        let bad = GRID.replace("range = [10.0, 20.0]", "range = [10.0, 400.0]");
        let e = parse(&bad, "grid.toml", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("point 1") && e.contains("speed"), "{e}");
        let bad = GRID.replace("path = \"speed\"", "path = \"contact.no_such_key\"");
        let e = parse(&bad, "grid.toml", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("no_such_key"), "{e}");
    }

    /// Catches a Latin hypercube that leaves a stratum empty or changes with the run.
    #[test]
    fn latin_hypercube_fills_every_stratum() {
        let lhs = GRID
            .replace(
                "name = \"grid\"",
                "name = \"lhs\"\ndesign = \"lhs\"\nsamples = 5\nseed = 7",
            )
            .replace("values = [0.1, 0.1, 0.3]", "range = [0.0, 0.5]")
            .replace("count = 2\n", "");
        let a = parse(&lhs, "lhs.toml", Path::new(".")).unwrap();
        let b = parse(&lhs, "lhs.toml", Path::new(".")).unwrap();
        assert_eq!(a.hash, b.hash);
        let mut strata: Vec<usize> = a
            .points
            .iter()
            .map(|p| (p.values["speed"].as_f64().unwrap() - 10.0) / 2.0)
            .map(|x| x.floor() as usize)
            .collect();
        strata.sort();
        assert_eq!(strata, [0, 1, 2, 3, 4]);
        let other = parse(
            &lhs.replace("seed = 7", "seed = 8"),
            "lhs.toml",
            Path::new("."),
        )
        .unwrap();
        assert_ne!(other.hash, a.hash);
    }
}
