//! `raildyn stability`: the critical speed of the vehicle by transient runs after the
//! scenario's lateral impulse (`docs/stability.md` §1).

use std::process::ExitCode;

use anyhow::Result;

use super::run::{scenario_for, Args as RunArgs, ContactArg};
use crate::analysis::eigen::{linear_critical_speed, FrictionTreatment};
use crate::analysis::stability::{
    scenario_critical_speed, scenario_scan, tolerance_check, DecayCriterion, SearchSettings,
    HUNTING_AMPLITUDE, MAX_ENSEMBLE, MAX_SCAN_SPEEDS,
};
use crate::analysis::stability_study::{self as study, Study, StudySettings};
use crate::analysis::study_file::{self, FileSettings};
use crate::analysis::LoadCase;
use crate::error::InputError;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Flags of `raildyn stability`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (default: the embedded `y25_<load>_straight`, with its impulse).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<std::path::PathBuf>,
    /// Load case(s) of the embedded default scenario (default: tare for one search, both
    /// for `--study`; `--loads` is accepted as an alias).
    #[arg(long, value_enum, alias = "loads")]
    pub load: Option<LoadsArg>,
    /// Method: transient runs after the impulse, the eigenvalues' linear critical speed
    /// (friction removed and as χ dampers), or both (default: transient for one search,
    /// both for `--study`).
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Vehicle model file instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    pub model: Option<std::path::PathBuf>,
    /// Contact level instead of the scenario's.
    #[arg(long, value_enum)]
    pub contact: Option<ContactArg>,
    /// Simulated time of each run [s].
    #[arg(
        long,
        value_name = "S",
        default_value_t = 8.0,
        allow_negative_numbers = true
    )]
    pub duration: f64,
    /// Speed range of the search [m/s].
    #[arg(long, num_args = 2, value_names = ["V_MIN", "V_MAX"], default_values_t = [5.0, 100.0], allow_negative_numbers = true)]
    pub range: Vec<f64>,
    /// First speed and bracketing step [m/s] (default: 40 m/s, or the middle of --range
    /// when 40 m/s lies outside it, and 10 m/s or half the range, whichever is smaller;
    /// STEP at least --resolution).
    #[arg(long, num_args = 2, value_names = ["V_START", "STEP"], allow_negative_numbers = true)]
    pub start: Option<Vec<f64>>,
    /// Bisection resolution: the search stops when the bracket is this narrow [m/s].
    #[arg(
        long,
        value_name = "M_S",
        default_value_t = 0.25,
        allow_negative_numbers = true
    )]
    pub resolution: f64,
    /// After each search, run the bracket's two speeds again with 10× tighter integrator
    /// tolerances and report whether their verdicts hold (docs/stability.md §1).
    #[arg(long)]
    pub tolerance_check: bool,
    /// Scan the whole range on a grid of this step instead of bracketing from
    /// `--start`, and bisect every change of verdict: every stability window, where the
    /// verdict is not monotone in speed; the critical speed is the lowest onset [m/s].
    #[arg(long, value_name = "STEP", allow_negative_numbers = true)]
    pub scan: Option<f64>,
    /// Runs per speed: a stable verdict is confirmed by K − 1 more runs with the impulse
    /// peak scaled by 1 ± 2 %, 1 ± 4 %, …, and the speed is unstable when any of them hunts
    /// (the lower edge of a band where the verdict depends on small perturbations).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 1,
        allow_negative_numbers = true
    )]
    pub ensemble: u32,
    /// Divide every integrator tolerance of the scenario by this factor for every run (a
    /// convergence check of a whole search or study; 1: the scenario's tolerances).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub tighten: f64,
    /// Stability criterion of the transient runs.
    #[arg(long, value_enum, default_value = "hunting")]
    pub criterion: CriterionArg,
    /// Final amplitude that counts as hunting, (0, 100] mm (criterion `hunting` only;
    /// default 4 mm, 80 % of the conicity level's flangeway clearance).
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub hunting_amplitude: Option<f64>,
    /// Run the study's tables instead of one search (seed Tables 4.3–4.7, Fig. 4.3).
    #[arg(long, value_enum)]
    pub study: Option<Study>,
    /// Run the cases of this study file instead of the built-in study's (the format of
    /// `--print-study`; with `--study`, only that part of it).
    #[arg(long, value_name = "FILE")]
    pub study_file: Option<std::path::PathBuf>,
    /// Print the built-in study file (its case list, to copy and edit for --study-file).
    #[arg(long)]
    pub print_study: bool,
    /// Run only every N-th case of the study, starting at the K-th (K/N, 1-based; with
    /// --study or --study-file).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Write the study's results (study.json, tables.md, Fig. 4.3) into this directory
    /// (with --study or --study-file).
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Stability criterion (`docs/stability.md` §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CriterionArg {
    /// Unstable when the final amplitude reaches `--hunting-amplitude` (flange-to-flange).
    Hunting,
    /// Unstable unless the oscillation dies out or still decays (linear onset).
    Decay,
}

/// Load cases of a search or a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LoadsArg {
    /// Tare only.
    Tare,
    /// Laden only.
    Laden,
    /// Both.
    Both,
}

impl LoadsArg {
    /// The load cases, tare first.
    fn loads(self) -> &'static [LoadCase] {
        match self {
            LoadsArg::Tare => &[LoadCase::Tare],
            LoadsArg::Laden => &[LoadCase::Laden],
            LoadsArg::Both => &LoadCase::ALL,
        }
    }
}

/// How the critical speed is found (`docs/stability.md` §1, §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Nonlinear transient runs after the lateral impulse (and, in a study, the ramp-down).
    Transient,
    /// Eigenvalues of the linearised vehicle: friction removed and as χ dampers.
    Eigen,
    /// Both.
    Both,
}

impl MethodArg {
    fn transient(self) -> bool {
        self != MethodArg::Eigen
    }
    fn eigen(self) -> bool {
        self != MethodArg::Transient
    }
}

const CLI: &str = "<command line>";

impl Args {
    /// The `raildyn run` flags that give this command's scenario for `load`.
    fn run_args(&self, load: LoadCase) -> RunArgs {
        RunArgs {
            scenario: self.scenario.clone(),
            load,
            model: self.model.clone(),
            speed: None,
            contact: self.contact,
            duration: Some(self.duration),
            json: false,
            out: None,
        }
    }
}

fn criterion(a: &Args) -> Result<DecayCriterion> {
    if let Some(mm) = a.hunting_amplitude {
        if !(mm.is_finite() && mm > 0.0 && mm <= 100.0) {
            return Err(InputError::new(
                CLI,
                "--hunting-amplitude",
                format!("must be in (0, 100] mm, got {}", super::fmt_num(mm)),
            )
            .into());
        }
        if a.criterion == CriterionArg::Decay {
            return Err(InputError::new(
                CLI,
                "--hunting-amplitude",
                "is the threshold of --criterion hunting; --criterion decay has none",
            )
            .into());
        }
    }
    Ok(match a.criterion {
        CriterionArg::Decay => DecayCriterion::default(),
        CriterionArg::Hunting => DecayCriterion::hunting(
            a.hunting_amplitude
                .map_or(HUNTING_AMPLITUDE, |mm| mm * 1e-3),
        ),
    })
}

pub(crate) fn parse_shard(text: &str) -> Result<(usize, usize)> {
    let bad = || {
        InputError::new(
            CLI,
            "--shard",
            format!("must be K/N with 1 ≤ K ≤ N ≤ 10000, got {text:?}"),
        )
    };
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if !(1 <= k && k <= n && n <= 10_000) {
        return Err(bad().into());
    }
    Ok((k, n))
}

/// The name of a study as on the command line.
fn study_name(which: Study) -> String {
    clap::ValueEnum::to_possible_value(&which)
        .map(|v| v.get_name().to_string())
        .unwrap_or_default()
}

/// `--study`: the study's cases in parallel, tables beside the seed's values.
fn run_study(a: &Args, which: Study, search: SearchSettings) -> Result<ExitCode> {
    if a.scenario.is_some() {
        return Err(InputError::new(
            CLI,
            "--scenario",
            "--study runs the embedded y25_<load>_straight scenarios (use --model for another vehicle)",
        )
        .into());
    }
    let loads = a.load.unwrap_or(LoadsArg::Both).loads();
    let method = a.method.unwrap_or(MethodArg::Both);
    let load_cases: Vec<LoadCase> = loads.to_vec();
    let names: Vec<&str> = load_cases.iter().map(|l| l.name()).collect();
    let (all, from) = match &a.study_file {
        Some(path) => (
            crate::analysis::sweep::study::load(path)?.select(which, &load_cases),
            path.display().to_string(),
        ),
        None => (
            study::cases(which, &load_cases)?,
            "the built-in study".to_string(),
        ),
    };
    if all.is_empty() {
        return Err(InputError::new(
            CLI,
            "--load",
            format!(
                "the `{}` part of {from} has no {} cases",
                study_name(which),
                names.join(" or ")
            ),
        )
        .into());
    }
    let mut cases = all.clone();
    cases.retain(|c| {
        if c.method.is_eigen() {
            method.eigen()
        } else {
            method.transient()
        }
    });
    if cases.is_empty() {
        return Err(InputError::new(
            CLI,
            "--method",
            format!(
                "the `{}` study has no {} cases for {}",
                study_name(which),
                if method.eigen() {
                    "eigenvalue"
                } else {
                    "transient"
                },
                names.join(" and ")
            ),
        )
        .into());
    }
    if let Some(sh) = &a.shard {
        let (k, n) = parse_shard(sh)?;
        cases = study::shard(cases, k, n);
    }
    if let Some(dir) = &a.out {
        super::output::check_out(dir, "--out")?;
    }
    // each load case's scenario, built once and checked before the parallel runs
    let mut bases = Vec::new();
    for &load in loads {
        bases.push((load.name(), scenario_for(&a.run_args(load))?));
        // the eq. (15) reading of the axle-box guidance, under the study's tables
        if a.model.is_none() {
            let key = study::Reading::Eq15.key(load);
            let name = format!("y25_{key}_straight");
            bases.push((key, super::run::scenario_named(&a.run_args(load), &name)?));
        }
    }
    let lookup = super::scenario_lookup(&bases);
    let base = |key: &str| lookup(key);
    let settings = StudySettings {
        search,
        eigen_range: (search.range.0, search.range.1),
    };
    let bars = super::progress::Bars::new();
    let pb = bars.cases("stability study", cases.len());
    let results = study::run_cases(&cases, &base, &settings, &|r| {
        pb.done(&format!(
            "{} {} {}: {}",
            r.case.table,
            r.case.load,
            study::describe(&r.case),
            r.critical_speed_m_s
                .map_or("no critical speed".to_string(), |v| format!("{v:.2} m/s"))
        ))
    });
    pb.finish();
    let mut file = FileSettings::new(which, &load_cases, settings);
    file.study_file = a.study_file.as_ref().map(|p| p.display().to_string());
    let shard = match &a.shard {
        Some(sh) => Some(parse_shard(sh)?),
        None => None,
    };
    emit(&results, &file, shard, a.json, a.out.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// Examples shown by `raildyn stability --help`.
pub const EXAMPLES: &str = "Examples:
  raildyn stability                                  critical speed of the tare wagon
  raildyn stability --load laden --range 40 80 --json
  raildyn stability --scan 5 --criterion decay       every stability window over 5–100 m/s
  raildyn stability --study all --out study/         the study's Tables 4.3–4.7, Fig. 4.3
  raildyn stability --study all --shard 1/2 --out s1 one half of it (then `raildyn merge`)
  raildyn stability --print-study > my_study.toml    the study's case list, to edit
  raildyn stability --study-file my_study.toml --out mine/";

/// The default first speed and step of a search in [lo, hi] (40 and 10 m/s where they fit).
fn default_start(lo: f64, hi: f64) -> (f64, f64) {
    let v0 = if (lo..=hi).contains(&40.0) {
        40.0
    } else {
        0.5 * (lo + hi)
    };
    (v0, 10.0_f64.min(0.5 * (hi - lo)))
}

/// Run `raildyn stability`.
pub fn run_cmd(a: Args) -> Result<ExitCode> {
    use super::fmt_num;
    if a.print_study {
        super::print_out(crate::analysis::sweep::study::EMBEDDED)?;
        return Ok(ExitCode::SUCCESS);
    }
    for (given, flag) in [(a.shard.is_some(), "--shard"), (a.out.is_some(), "--out")] {
        if given && a.study.is_none() && a.study_file.is_none() {
            return Err(InputError::new(
                CLI,
                flag,
                "belongs to a study: give --study or --study-file",
            )
            .into());
        }
    }
    let (lo, hi) = (a.range[0], a.range[1]);
    if !(lo.is_finite()
        && hi.is_finite()
        && 0.0 < lo
        && lo < hi
        && hi <= crate::scenario::MAX_SPEED)
    {
        return Err(InputError::new(
            CLI,
            "--range",
            format!(
                "need 0 < V_MIN < V_MAX ≤ {} m/s, got {} {}",
                crate::scenario::MAX_SPEED,
                fmt_num(lo),
                fmt_num(hi)
            ),
        )
        .into());
    }
    if !(a.resolution.is_finite() && (0.01..=10.0).contains(&a.resolution)) {
        return Err(InputError::new(
            CLI,
            "--resolution",
            format!("must be in [0.01, 10] m/s, got {}", fmt_num(a.resolution)),
        )
        .into());
    }
    let (v0, step) = match &a.start {
        Some(v) => (v[0], v[1]),
        None => {
            let (v0, step) = default_start(lo, hi);
            (v0, step.max(a.resolution))
        }
    };
    if !(v0.is_finite() && (lo..=hi).contains(&v0)) {
        return Err(InputError::new(
            CLI,
            "--start",
            format!(
                "need V_MIN ≤ V_START ≤ V_MAX ({} … {} m/s), got {}",
                fmt_num(lo),
                fmt_num(hi),
                fmt_num(v0)
            ),
        )
        .into());
    }
    if !(step.is_finite() && step >= a.resolution && step <= crate::scenario::MAX_SPEED) {
        return Err(InputError::new(
            CLI,
            "--start",
            format!(
                "need a STEP from the --resolution ({} m/s) to {} m/s, got {}",
                fmt_num(a.resolution),
                crate::scenario::MAX_SPEED,
                fmt_num(step)
            ),
        )
        .into());
    }
    if !(a.duration.is_finite() && a.duration > 0.5 && a.duration <= 600.0) {
        return Err(InputError::new(
            CLI,
            "--duration",
            format!("must be in (0.5, 600] s, got {}", fmt_num(a.duration)),
        )
        .into());
    }
    if !(a.tighten.is_finite() && (1.0..=1000.0).contains(&a.tighten)) {
        return Err(InputError::new(
            CLI,
            "--tighten",
            format!("must be in [1, 1000], got {}", fmt_num(a.tighten)),
        )
        .into());
    }
    if !(1..=MAX_ENSEMBLE).contains(&a.ensemble) {
        return Err(InputError::new(
            CLI,
            "--ensemble",
            format!("must be in [1, {MAX_ENSEMBLE}], got {}", a.ensemble),
        )
        .into());
    }
    if let Some(step) = a.scan {
        let n = (hi - lo) / step;
        if !(step.is_finite() && step >= a.resolution && n <= MAX_SCAN_SPEEDS as f64 - 1.0) {
            return Err(InputError::new(
                CLI,
                "--scan",
                format!(
                    "need a step of at least the --resolution ({} m/s) giving at most {MAX_SCAN_SPEEDS} speeds over the range, got {}",
                    fmt_num(a.resolution),
                    fmt_num(step)
                ),
            )
            .into());
        }
    }
    let criterion = criterion(&a)?;
    let search_settings = |s: &crate::scenario::Scenario| SearchSettings {
        wheelset: s.impulse.as_ref().map(|i| i.wheelset).unwrap_or(1),
        duration: a.duration,
        range: (lo, hi),
        start: v0,
        step,
        tolerance: a.resolution,
        criterion,
        tolerance_check: a.tolerance_check.then_some(TOLERANCE_CHECK_FACTOR),
        scan: a.scan,
        ensemble: a.ensemble,
        tighten: a.tighten,
    };
    if a.study.is_some() || a.study_file.is_some() {
        let which = a.study.unwrap_or(Study::All);
        let first = a.load.unwrap_or(LoadsArg::Both).loads()[0];
        let st = search_settings(&scenario_for(&a.run_args(first))?);
        return run_study(&a, which, st);
    }
    let loads = a.load.unwrap_or(LoadsArg::Tare).loads();
    if a.scenario.is_some() && loads.len() > 1 {
        return Err(InputError::new(
            CLI,
            "--load",
            "both load cases need the embedded y25_<load>_straight scenarios, not --scenario",
        )
        .into());
    }
    let method = a.method.unwrap_or(MethodArg::Transient);
    // every load case's scenario checked before the first run
    let mut scenarios = Vec::new();
    for &load in loads {
        scenarios.push((load, scenario_for(&a.run_args(load))?));
    }
    let mut objects = Vec::new();
    let mut text = String::new();
    for (load, s) in &scenarios {
        let st = search_settings(s);
        let label = &s.name;
        let mut j = serde_json::json!({ "load": load.name(), "scenario": s.name, "settings": st });
        if method.transient() {
            let bars = super::progress::Bars::new();
            let found = if let Some(step) = a.scan {
                let n = ((hi - lo) / step).floor() as usize + 1;
                let pb = bars.bar(&format!("stability scan, {}", load.name()));
                let seen = AtomicUsize::new(0);
                let scan = scenario_scan(s, &st, step, &|v, m| {
                    let k = seen.fetch_add(1, Ordering::Relaxed) + 1;
                    // the grid first, then the bisections of its verdict changes
                    pb.set(0.8 * (k as f64 / n as f64).min(1.0), &format!("{k} runs"));
                    pb.note(&format!("run {k} at {v:.2} m/s: {}", verdict(m)));
                });
                pb.finish();
                let scan =
                    scan.map_err(|e| anyhow::anyhow!("stability scan failed ({label}): {e}"))?;
                text += &scan_text(&s.name, &scan);
                j["scan"] = serde_json::to_value(&scan)?;
                if let Some(v) = scan.critical_speed() {
                    j["critical_speed_m_s"] = v.into();
                }
                // no onset in the range is a result of the scan, not a failure
                scan.as_search().ok()
            } else {
                let pb = bars.bar(&format!("critical speed, {}", load.name()));
                let progress = SearchProgress::new(step, a.resolution);
                // both cores on the one search: the next run it may need is made beside each
                let found = scenario_critical_speed(s, &st, true, &|v, m| {
                    let (f, msg) = progress.run(v, m.stable);
                    pb.set(f, &msg);
                    pb.note(&format!("run at {v:.2} m/s: {}; {msg}", verdict(m)));
                });
                pb.finish();
                let found = found
                    .map_err(|e| anyhow::anyhow!("critical-speed search failed ({label}): {e}"))?;
                text += &search_text(&s.name, &found);
                Some(found)
            };
            if let Some(found) = found {
                let provisional = crate::analysis::stability_study::provisional_note(
                    &found,
                    st.criterion.hunting_amplitude,
                )
                .map(|n| n.trim_start_matches("; ").to_string());
                if let Some(n) = &provisional {
                    text += &format!("  {n}\n");
                    j["provisional"] = n.clone().into();
                }
                j["search"] = serde_json::to_value(&found)?;
                if let Some(factor) = st.tolerance_check {
                    let c = tolerance_check(s, &st, &found, factor)
                        .map_err(|e| anyhow::anyhow!("tolerance check failed ({label}): {e}"))?;
                    text += &match c.note() {
                        Some(n) => format!("  {}\n", n.trim_start_matches("; ")),
                        None => format!(
                            "  both verdicts hold with {factor}× tighter tolerances ({:.2} stable, {:.2} unstable)\n",
                            c.stable_speed_m_s, c.unstable_speed_m_s
                        ),
                    };
                    j["tolerance_check"] = serde_json::to_value(c)?;
                }
            }
        }
        if method.eigen() {
            let mut e = serde_json::Map::new();
            for friction in [FrictionTreatment::Removed, FrictionTreatment::Viscous] {
                let c = linear_critical_speed(s, friction, lo, hi)
                    .map_err(|e| anyhow::anyhow!("eigenvalue analysis failed ({label}): {e}"))?;
                text += &format!(
                    "{}: linear critical speed, friction {}: {} ({})\n",
                    s.name,
                    friction.name(),
                    match (c.speed_m_s, c.frequency_hz) {
                        (Some(v), Some(f)) => format!("{v:.2} m/s, hunting at {f:.3} Hz"),
                        (Some(v), None) => format!("{v:.2} m/s"),
                        _ => "none in the range".to_string(),
                    },
                    c.note
                );
                e.insert(friction.name().to_string(), serde_json::to_value(&c)?);
            }
            j["eigen"] = serde_json::Value::Object(e);
        }
        objects.push(j);
    }
    if a.json {
        let j = match objects.len() {
            1 => objects.remove(0),
            _ => serde_json::json!({ "loads": objects }),
        };
        super::print_out(&(serde_json::to_string_pretty(&j)? + "\n"))?;
    } else {
        super::print_out(&text)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn verdict(m: &crate::analysis::stability::DecayMeasure) -> String {
    format!(
        "{}, final amplitude {:.2} mm",
        if m.stable { "stable" } else { "unstable" },
        m.final_amplitude_m * 1e3
    )
}

/// Progress of one bracket-and-bisect search from the verdicts seen so far: the
/// bracketing is the first 30 %, the bisection the rest, in halvings of the bracket
/// (log₂ of the first bracket's width over the resolution).
struct SearchProgress {
    step: f64,
    resolution: f64,
    runs: std::sync::Mutex<Vec<(f64, bool)>>,
}

impl SearchProgress {
    fn new(step: f64, resolution: f64) -> Self {
        Self {
            step,
            resolution,
            runs: std::sync::Mutex::new(Vec::new()),
        }
    }

    /// Record a run; the fraction done and a message.
    fn run(&self, v: f64, stable: bool) -> (f64, String) {
        let Ok(mut runs) = self.runs.lock() else {
            return (0.0, String::new());
        };
        runs.push((v, stable));
        let hi = runs
            .iter()
            .filter(|r| !r.1)
            .map(|r| r.0)
            .fold(f64::INFINITY, f64::min);
        let lo = runs
            .iter()
            .filter(|r| r.1 && r.0 < hi)
            .map(|r| r.0)
            .fold(f64::NEG_INFINITY, f64::max);
        let n = runs.len();
        if !(lo.is_finite() && hi.is_finite()) {
            return (
                0.3 * n as f64 / (n as f64 + 2.0),
                format!("bracketing, {n} runs"),
            );
        }
        let total = (self.step / self.resolution).log2().max(1.0);
        let done = (self.step / (hi - lo).max(self.resolution)).log2().max(0.0);
        (
            0.3 + 0.7 * (done / total).min(1.0),
            format!("bracket {lo:.2}–{hi:.2} m/s, {n} runs"),
        )
    }
}

/// Factor of `--tolerance-check`: every integrator tolerance divided by it.
const TOLERANCE_CHECK_FACTOR: f64 = 10.0;

/// One scan as text: its windows, the lowest speed of hunting and every run's measure.
fn scan_text(name: &str, found: &crate::analysis::stability::SpeedScan) -> String {
    let mut t = format!(
        "{name}: {}; lowest speed of hunting {}\n",
        found.windows_text(),
        found
            .critical_speed()
            .map_or("none in the range".to_string(), |v| format!("{v:.2} m/s"))
    );
    t += &runs_text(&found.runs);
    t
}

/// One search as text: the critical speed and every run's measure.
fn search_text(name: &str, found: &crate::analysis::stability::SpeedSearch) -> String {
    let mut t = format!(
        "{}: critical speed {:.2} m/s (stable at {:.2}, unstable at {:.2})\n",
        name, found.critical_speed, found.bracket.0, found.bracket.1
    );
    t += &runs_text(&found.runs);
    t
}

/// A measured value in a text column, `—` where it was not measured (NaN).
fn cell(v: f64, width: usize, precision: usize) -> String {
    if v.is_finite() {
        format!("{v:>width$.precision$}")
    } else {
        format!("{:>width$}", "—")
    }
}

/// The runs' table: speed, verdict and the measure of each (`—`: not measured, see
/// `docs/stability.md` §1).
fn runs_text(runs: &[(f64, crate::analysis::stability::DecayMeasure)]) -> String {
    let mut t =
        "  V [m/s]  verdict   decay [1/km]  peak mm  final mm  growth  f [Hz]  wavelength m\n"
            .to_string();
    for (v, m) in runs {
        t += &format!(
            "{v:>9.3}  {:<8} {} {} {} {} {} {}\n",
            if m.stable { "stable" } else { "unstable" },
            cell(m.decay_rate_per_m * 1e3, 12, 3),
            cell(m.peak_amplitude_m * 1e3, 8, 3),
            cell(m.final_amplitude_m * 1e3, 9, 3),
            cell(m.final_growth, 7, 2),
            cell(m.frequency_hz, 7, 3),
            cell(m.wavelength_m, 13, 2)
        );
    }
    t
}

/// Print (and with `out`, write) a study's results: tables, Fig. 4.3, every case.
fn emit(
    results: &[study::CaseResult],
    settings: &FileSettings,
    shard: Option<(usize, usize)>,
    json: bool,
    out: Option<&std::path::Path>,
) -> Result<()> {
    use crate::report::document::{write_artifacts, Artifact};
    let mut j = study_file::to_json(settings, results);
    j["provenance"] = serde_json::to_value(crate::report::provenance::Provenance::current())?;
    if let Some((k, n)) = shard {
        j["shard"] = serde_json::json!({ "k": k, "n": n });
    }
    if let Some(dir) = out {
        let mut files = vec![
            Artifact::text("study.json", serde_json::to_string_pretty(&j)? + "\n"),
            Artifact::text("tables.md", study::markdown(results)),
        ];
        let rows = study::impulse_rows(results);
        if !rows.is_empty() {
            let mut c = crate::report::plot::Chart::new(
                "Fig. 4.3: critical speed against the impulse peak (transient runs)",
                "impulse peak [kN]",
                "critical speed [m/s]",
            );
            for load in LoadCase::ALL {
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.load == load)
                    .filter_map(|r| r.critical_speed_m_s.map(|v| (r.impulse_n / 1e3, v)))
                    .collect();
                if !pts.is_empty() {
                    c = c.with(crate::report::plot::Series::line(
                        format!("raildyn, {load}"),
                        pts,
                    ));
                }
            }
            // the seed's chosen impulses and its critical speeds at them (Tables 4.3/4.4)
            c = c.with(crate::report::plot::Series::crosses(
                "seed: laden 100 kN, tare 25 kN",
                vec![(100.0, 61.0), (25.0, 65.0)],
            ));
            files.push(Artifact::text("fig4_3_impulse.svg", c.to_svg()?));
        }
        write_artifacts(dir, &files)
            .map_err(|e| anyhow::anyhow!("writing the study into {}: {e:#}", dir.display()))?;
    }
    if json {
        super::print_out(&(serde_json::to_string_pretty(&j)? + "\n"))?;
    } else {
        super::print_out(&study::markdown(results))?;
    }
    let failed = results
        .iter()
        .filter(|r| r.critical_speed_m_s.is_none())
        .count();
    if failed > 0 {
        eprintln!(
            "raildyn: note: {failed} of {} cases found no critical speed (see their notes)",
            results.len()
        );
    }
    Ok(())
}

/// Flags of `raildyn merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Directories written by `raildyn stability --study … --shard K/N --out DIR`, or by
    /// `raildyn sweep FILE --shard K/N --out DIR` (every shard of one sweep).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<std::path::PathBuf>,
    /// Write the merged results (study.json, tables.md, Fig. 4.3) into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Examples shown by `raildyn merge --help`.
pub const MERGE_EXAMPLES: &str = "Examples:
  raildyn stability --study all --shard 1/2 --out s1
  raildyn stability --study all --shard 2/2 --out s2
  raildyn merge s1 s2 --out study/";

/// Run `raildyn merge`: the shards of a study combined into its tables.
pub fn merge_cmd(a: MergeArgs) -> Result<ExitCode> {
    if let Some(dir) = &a.out {
        super::output::check_out(dir, "--out")?;
    }
    let sweeps = a
        .dirs
        .iter()
        .filter(|d| d.join(crate::analysis::sweep::results::MANIFEST).is_file())
        .count();
    if sweeps == a.dirs.len() {
        return super::sweep::merge_cmd(&a.dirs, a.out.as_deref(), a.json);
    }
    if sweeps > 0 {
        return Err(InputError::new(
            CLI,
            "DIR",
            "some directories hold sweep shards (sweep.json), others a stability study (study.json): merge one kind at a time",
        )
        .into());
    }
    let mut files = Vec::new();
    let mut errors = Vec::new();
    for dir in &a.dirs {
        let path = dir.join("study.json");
        match study_file::read(&path) {
            Ok(r) => files.push((path.display().to_string(), r)),
            Err(e) => errors.extend(e.0),
        }
    }
    if !errors.is_empty() {
        return Err(crate::error::InputErrors(errors).into());
    }
    let merged = study_file::merge(&files)?;
    emit(
        &merged.cases,
        &merged.settings,
        None,
        a.json,
        a.out.as_deref(),
    )?;
    Ok(ExitCode::SUCCESS)
}
