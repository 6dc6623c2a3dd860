//! The study's running-stability tables (seed §4.2, Tables 4.3–4.7, Fig. 4.3): cases as
//! variants of a load case's straight-track scenario, each a critical-speed search by
//! transient runs (or an eigenvalue analysis), run in parallel; results beside the seed's
//! values (`docs/stability.md` §4). The seed's tables run on the eq. (15) reading of the
//! axle-box guidance ([`Reading::Eq15`], the reading that reproduces the study's baselines);
//! the default model's baselines form a table of their own (`model`).

use serde::{Deserialize, Serialize};

use super::eigen::{linear_critical_speed, FrictionTreatment};
use super::stability::{scenario_critical_speed, DecayMeasure, SearchSettings, SpeedSearch};
use crate::analysis::LoadCase;
use crate::error::Error;
use crate::scenario::Scenario;

/// Which part of the study to run (also the values of `raildyn stability --study`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum Study {
    /// Every table and Fig. 4.3.
    All,
    /// Tables 4.3/4.4: sidebearer μ and χ, and the Linear column.
    Friction,
    /// Table 4.5: equivalent conicity.
    Conicity,
    /// Table 4.6: failure of one sidebearer.
    Failure,
    /// Table 4.7: a steady lateral acceleration of 1 m/s².
    Anc,
    /// Fig. 4.3: critical speed against the impulse peak.
    Impulse,
    /// The Lenoir-link friction coefficient (the seed: "no influence").
    Lenoir,
    /// The sidebearer pad's shear stiffness K_y = 380 kN/m in series with its friction.
    Ky,
    /// The ramp-down method on the baseline (from the top of the search range to its bottom).
    Ramp,
    /// The default model's baselines (its rigid axle-box guide): transient and Linear.
    Model,
}

/// How a case finds its critical speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Transient runs after the impulse, bracket and bisect.
    Transient,
    /// Eigenvalues, friction removed.
    EigenRemoved,
    /// Eigenvalues, friction as viscous dampers of slope χ.
    EigenViscous,
    /// Ramp-down: hunting at the top of the speed range, decelerating at
    /// [`RAMP_DECELERATION`] until the hunting dies.
    RampDown,
}

impl Method {
    /// Whether the case is an eigenvalue analysis (no transient runs).
    pub fn is_eigen(self) -> bool {
        matches!(self, Method::EigenRemoved | Method::EigenViscous)
    }
}

/// Deceleration of the ramp-down cases [m/s²].
pub const RAMP_DECELERATION: f64 = 0.5;

/// What a case changes in its load case's scenario (`None`: as the scenario).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Friction coefficient of every sidebearer friction element [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sidebearer_mu: Option<f64>,
    /// χ of every sidebearer friction element [N·s/m].
    #[serde(rename = "sidebearer_chi_n_s_per_m")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sidebearer_chi: Option<f64>,
    /// Friction coefficient of the first sidebearer only (a failed one) [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed_sidebearer_mu: Option<f64>,
    /// Equivalent conicity of the contact [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub conicity: Option<f64>,
    /// Steady lateral acceleration on straight track [m/s²].
    #[serde(rename = "lateral_acceleration_m_s2")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lateral_acceleration: Option<f64>,
    /// Peak of the lateral impulse [N].
    #[serde(rename = "impulse_peak_n")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impulse_peak: Option<f64>,
    /// Friction coefficient of the Lenoir axle boxes' faces [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lenoir_mu: Option<f64>,
    /// Shear stiffness of the sidebearer pads in series with their friction [N/m]: each
    /// sidebearer `friction_surface` becomes a `friction_spring` (Table 3.4 K_y).
    #[serde(rename = "sidebearer_shear_stiffness_n_per_m")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sidebearer_shear_stiffness: Option<f64>,
    /// A seized first sidebearer (Table 4.6, failure mode 2 as a stuck pad): its friction
    /// never slips, so the pad acts through its shear stiffness alone [N/m] (a `bushing`
    /// of this stiffness in x and y replaces its friction element).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seized_sidebearer_stiffness: Option<f64>,
}

/// Table 3.4: the sidebearer's K_y [N/m].
pub const SIDEBEARER_KY: f64 = 380e3;

/// Which reading of the Y25 axle boxes' longitudinal guidance a case runs on
/// (`docs/axlebox.md` §2.1): the default model's rigid guide, or the seed's eq. (15) read
/// as written (`y25_<load>_eq15`), the reading under the study's stability tables.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reading {
    /// The vehicle of the load case's scenario (the default model).
    #[default]
    Default,
    /// The eq. (15) guidance (`models/y25_<load>_eq15.toml`).
    Eq15,
}

impl Reading {
    /// The key of a load case's scenario on this reading ("tare", "tare_eq15", …).
    pub fn key(self, load: LoadCase) -> &'static str {
        match (self, load) {
            (Reading::Default, LoadCase::Tare) => "tare",
            (Reading::Default, LoadCase::Laden) => "laden",
            (Reading::Eq15, LoadCase::Tare) => "tare_eq15",
            (Reading::Eq15, LoadCase::Laden) => "laden_eq15",
        }
    }
}

/// One case of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Position in the whole study's case list (kept through `--shard`, for `merge`).
    pub index: usize,
    /// Table (or figure) name: "4.3", …, "fig4.3", "lenoir", "ky", "ramp".
    pub table: String,
    /// Load case.
    pub load: LoadCase,
    /// What the case changes.
    pub variant: Variant,
    /// Method.
    pub method: Method,
    /// The seed's critical speed for this case [m/s] (None: not printed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed_m_s: Option<f64>,
    /// The axle-box guidance reading the case runs on.
    #[serde(default)]
    pub reading: Reading,
}

impl Case {
    /// The key of the case's base scenario (its load on its reading).
    pub fn scenario_key(&self) -> &'static str {
        self.reading.key(self.load)
    }
}

/// The cases of a study for the given loads: the built-in study file's
/// (`sweeps/stability_study.toml`, [`crate::analysis::sweep::study`]), the loads in the
/// order given, each load's cases in the file's order.
pub fn cases(study: Study, loads: &[LoadCase]) -> Result<Vec<Case>, Error> {
    Ok(crate::analysis::sweep::study::embedded()?.select(study, loads))
}

/// The scenario of a case: `base` with the variant applied. Fails when the variant names
/// something the vehicle does not have (no sidebearer or Lenoir friction elements).
pub fn apply(base: &Scenario, v: &Variant) -> Result<Scenario, Error> {
    let fail = |reason: String| Error::analysis("study variant", reason);
    use crate::elements::spec::roles;
    let mut s = base.clone();
    // the run re-assembles the vehicle from its model data: edit the entries (their own
    // values win over their parameter sets), sidebearers in name order
    let spec = &mut s.vehicle.spec;
    if let Some(k) = v.sidebearer_shear_stiffness {
        let (pads, rest): (Vec<_>, Vec<_>) = std::mem::take(&mut spec.friction_surface)
            .into_iter()
            .partition(|e| roles::is(&e.role, roles::SIDEBEARER));
        if pads.is_empty() {
            return Err(fail(format!(
                "vehicle {} has no friction_surface with role = \"sidebearer\" to give a shear stiffness",
                s.vehicle.source
            )));
        }
        spec.friction_surface = rest;
        for e in pads {
            let set = e
                .type_name
                .as_ref()
                .and_then(|t| spec.friction_surface_type.get(t))
                .cloned()
                .unwrap_or_default();
            spec.friction_spring
                .push(crate::elements::FrictionSpringSpec {
                    name: e.name,
                    i: e.i,
                    j: e.j,
                    point: e.point,
                    point_j: e.point_j,
                    axis: e.axis,
                    x_axis: e.x_axis,
                    type_name: None,
                    role: e.role,
                    stiffness: Some(k),
                    mu: e.mu.or(set.mu),
                    chi: e.chi.or(set.chi),
                    normal_element: e.normal_element.or(set.normal_element),
                    normal_scale: e.normal_scale.or(set.normal_scale),
                    normal_force: e.normal_force.or(set.normal_force),
                });
        }
    }
    if let Some(k) = v.seized_sidebearer_stiffness {
        let first = spec
            .friction_surface
            .iter()
            .enumerate()
            .filter(|(_, e)| roles::is(&e.role, roles::SIDEBEARER))
            .min_by(|a, b| a.1.name.cmp(&b.1.name))
            .map(|(n, _)| n);
        let Some(n) = first else {
            return Err(fail(format!(
                "vehicle {} has no friction_surface with role = \"sidebearer\" to seize",
                s.vehicle.source
            )));
        };
        let pad = spec.friction_surface.remove(n);
        spec.bushing.push(crate::elements::BushingSpec {
            name: pad.name,
            i: pad.i,
            j: pad.j,
            point: pad.point,
            point_j: pad.point_j,
            axis: pad.axis,
            x_axis: pad.x_axis,
            type_name: None,
            role: pad.role,
            stiffness: Some([k, k, 0.0]),
            damping: None,
            rot_stiffness: None,
            rot_damping: None,
            preload: None,
        });
    }
    let mut sidebearers: Vec<(String, &mut Option<f64>, &mut Option<f64>)> = Vec::new();
    for e in spec.friction_surface.iter_mut() {
        if roles::is(&e.role, roles::SIDEBEARER) {
            sidebearers.push((e.name.clone(), &mut e.mu, &mut e.chi));
        }
    }
    for e in spec.friction_spring.iter_mut() {
        if roles::is(&e.role, roles::SIDEBEARER) {
            sidebearers.push((e.name.clone(), &mut e.mu, &mut e.chi));
        }
    }
    sidebearers.sort_by(|a, b| a.0.cmp(&b.0));
    let wants_sidebearer =
        v.sidebearer_mu.is_some() || v.sidebearer_chi.is_some() || v.failed_sidebearer_mu.is_some();
    if wants_sidebearer && sidebearers.is_empty() {
        return Err(fail(format!(
            "vehicle {} has no sidebearer friction element (a friction_surface or \
             friction_spring with role = \"sidebearer\")",
            s.vehicle.source
        )));
    }
    for (n, (_, mu, chi)) in sidebearers.into_iter().enumerate() {
        if let Some(m) = v.sidebearer_mu {
            *mu = Some(m);
        }
        if let Some(c) = v.sidebearer_chi {
            *chi = Some(c);
        }
        if n == 0 {
            if let Some(m) = v.failed_sidebearer_mu {
                *mu = Some(m);
            }
        }
    }
    if let Some(m) = v.lenoir_mu {
        if spec.axlebox_lenoir.is_empty() {
            return Err(fail(format!(
                "vehicle {} has no Lenoir axle box",
                s.vehicle.source
            )));
        }
        for e in spec.axlebox_lenoir.iter_mut() {
            e.mu = Some(m);
        }
    }
    // keep the assembled system in step with the edited data
    s.vehicle.system = crate::model::validate::assemble(&s.vehicle.spec, &s.vehicle.source)?;
    if let Some(c) = v.conicity {
        if s.contact.level.as_deref() == Some("profile") {
            return Err(fail(format!(
                "equivalent conicity λ = {c} is a parameter of the linear and conicity levels; \
                 on the profile level the wheel and rail profiles set it (Table 4.5 needs other \
                 profiles there)"
            )));
        }
        s.contact.conicity = Some(c);
    }
    if let Some(a) = v.lateral_acceleration {
        s.lateral_acceleration = a;
    }
    if let Some(p) = v.impulse_peak {
        match &mut s.impulse {
            Some(i) => i.peak = p,
            None => return Err(fail("the scenario has no impulse to scale".into())),
        }
    }
    Ok(s)
}

/// The result of one case (a case of a `study.json`; `crate::analysis::study_file`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// Critical speed [m/s] (None: not found; see `note`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_speed_m_s: Option<f64>,
    /// Hunting frequency: of the lowest unstable run, or the eigenvalue's [Hz].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Hunting wavelength of the lowest unstable run [m].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wavelength_m: Option<f64>,
    /// Limit-cycle amplitude of the lowest unstable run (its final amplitude) [m].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_cycle_amplitude_m: Option<f64>,
    /// EN 14363: the highest run speed below every run failing the ΣY-rms criterion [m/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub en14363_stable_up_to_m_s: Option<f64>,
    /// EN 14363: the lowest run speed failing the ΣY-rms criterion [m/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub en14363_unstable_from_m_s: Option<f64>,
    /// Deviation from the seed's value, (ours − seed)/seed [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation: Option<f64>,
    /// Every transient run: speed and measure.
    #[serde(with = "super::stability::runs_json")]
    pub runs: Vec<(f64, DecayMeasure)>,
    /// What was found when there is no critical speed, or how it was found.
    pub note: String,
    /// Wall time of the case [s].
    pub wall_s: f64,
}

/// Settings of the study: the transient search (per load case, its criterion) and the
/// eigenvalue speed range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySettings {
    /// Transient search.
    pub search: SearchSettings,
    /// Speed range of the linear critical speed [m/s].
    #[serde(rename = "eigen_range_m_s")]
    pub eigen_range: (f64, f64),
}

fn from_search(case: Case, r: Result<SpeedSearch, String>) -> CaseResult {
    let mut out = CaseResult {
        case,
        critical_speed_m_s: None,
        frequency_hz: None,
        wavelength_m: None,
        limit_cycle_amplitude_m: None,
        en14363_stable_up_to_m_s: None,
        en14363_unstable_from_m_s: None,
        deviation: None,
        runs: Vec::new(),
        note: String::new(),
        wall_s: 0.0,
    };
    match r {
        Err(e) => out.note = e,
        Ok(found) => {
            out.critical_speed_m_s = Some(found.critical_speed);
            let finite = |x: f64| x.is_finite().then_some(x);
            if let Some((_, m)) = found.runs.iter().find(|(v, _)| *v >= found.bracket.1) {
                out.frequency_hz = finite(m.frequency_hz);
                out.wavelength_m = finite(m.wavelength_m);
                out.limit_cycle_amplitude_m = finite(m.final_amplitude_m);
            }
            let first_fail = found
                .runs
                .iter()
                .find(|(_, m)| m.en14363_stable() == Some(false))
                .map(|(v, _)| *v);
            out.en14363_unstable_from_m_s = first_fail;
            out.en14363_stable_up_to_m_s = found
                .runs
                .iter()
                .filter(|(v, m)| {
                    m.en14363_stable() == Some(true) && first_fail.is_none_or(|f| *v < f)
                })
                .map(|(v, _)| *v)
                .next_back();
            out.note = format!(
                "stable at {:.2}, unstable at {:.2} m/s",
                found.bracket.0, found.bracket.1
            );
            out.runs = found.runs;
        }
    }
    out
}

/// The note for a search with a provisional stable run at or below the bracket
/// ([`DecayMeasure::provisional`]; the lowest such speed): a longer run may hunt there, and
/// the critical speed then be lower.
pub fn provisional_note(found: &SpeedSearch, hunting: Option<f64>) -> Option<String> {
    let a = hunting?;
    let (v, m) = found
        .runs
        .iter()
        .find(|(v, m)| *v <= found.bracket.0 && m.provisional(a))?;
    Some(format!(
        "; provisional: the stable run at {v:.2} m/s ends at {:.2} mm, still growing \
         (×{:.2} over the last 10 % of the run): a longer run may hunt there",
        m.final_amplitude_m * 1e3,
        m.final_growth
    ))
}

/// Run one case on its load case's scenario.
pub fn run_case(base: &Scenario, case: &Case, st: &StudySettings) -> CaseResult {
    match apply(base, &case.variant) {
        Ok(s) => run_applied(&s, case, st),
        Err(e) => from_search(case.clone(), Err(e.to_string())),
    }
}

/// Run one case on its scenario, the variant already applied.
fn run_applied(s: &Scenario, case: &Case, st: &StudySettings) -> CaseResult {
    let r = match case.method {
        Method::Transient => {
            let mut note = String::new();
            let found = match st.search.scan {
                // a scan names its windows; its lowest onset is the critical speed
                Some(step) => super::stability::scenario_scan(s, &st.search, step, &|_, _| {})
                    .and_then(|scan| {
                        note = format!("; {}", scan.windows_text());
                        scan.as_search()
                    }),
                None => scenario_critical_speed(s, &st.search, false, &|_, _| {}),
            }
            .map_err(|e| e.to_string());
            note += &found
                .as_ref()
                .ok()
                .and_then(|f| provisional_note(f, st.search.criterion.hunting_amplitude))
                .unwrap_or_default();
            if let (Ok(f), Some(factor)) = (&found, st.search.tolerance_check) {
                note += &match super::stability::tolerance_check(s, &st.search, f, factor) {
                    Ok(c) => c.note().unwrap_or_else(|| {
                        format!("; both verdicts hold with {factor}× tighter tolerances")
                    }),
                    Err(e) => format!("; tolerance check failed: {e}"),
                };
            }
            let mut out = from_search(case.clone(), found);
            out.note += &note;
            out
        }
        Method::RampDown => {
            let mut out = from_search(case.clone(), Err(String::new()));
            let amplitude = st
                .search
                .criterion
                .hunting_amplitude
                .unwrap_or(super::stability::HUNTING_AMPLITUDE);
            match super::stability::ramp_down(
                &super::stability::tightened(s, st.search.tighten),
                st.search.wheelset,
                st.search.range.1,
                st.search.range.0,
                RAMP_DECELERATION,
                amplitude,
            ) {
                Ok(r) => {
                    out.critical_speed_m_s = r.critical_speed_m_s;
                    out.note = format!(
                        "from {:.1} m/s at −{} m/s²: {}",
                        r.speed_start_m_s, r.deceleration_m_s2, r.note
                    );
                }
                Err(e) => out.note = e.to_string(),
            }
            out
        }
        Method::EigenRemoved | Method::EigenViscous => {
            let friction = if case.method == Method::EigenRemoved {
                FrictionTreatment::Removed
            } else {
                FrictionTreatment::Viscous
            };
            let mut out = from_search(case.clone(), Err(String::new()));
            match linear_critical_speed(s, friction, st.eigen_range.0, st.eigen_range.1) {
                Ok(c) => {
                    out.critical_speed_m_s = c.speed_m_s;
                    out.frequency_hz = c.frequency_hz;
                    out.note = c.note;
                }
                Err(e) => out.note = e.to_string(),
            }
            out
        }
    };
    with_case(r, case)
}

/// `r` as the result of `case` (a case sharing its scenario): the case and its
/// deviation from the seed.
fn with_case(mut r: CaseResult, case: &Case) -> CaseResult {
    r.case = case.clone();
    r.deviation = match (r.critical_speed_m_s, r.case.seed_m_s) {
        (Some(v), Some(seed)) => Some((v - seed) / seed),
        _ => None,
    };
    r
}

/// A 128-bit fingerprint of what a case computes: its method, the system its runs
/// integrate (the vehicle as assembled on the track with the scenario's contact, impulse
/// and field) and the scenario's other inputs (track, irregularities, start, speed,
/// duration, integrator, sampling), from their whole `Debug` text, which prints every
/// field, hashed as it is written. Names and sources, which change no figure, are left
/// out, so a variant that sets a value to what the model already had (the tables'
/// μ = 0.4, χ = 3.5e6 rows, λ = 0.2) matches the baseline. `None` when the system does
/// not build (the case then runs, and reports the error itself).
fn fingerprint(method: Method, s: &Scenario) -> Option<u128> {
    use std::hash::Hasher;
    struct Feed([std::collections::hash_map::DefaultHasher; 2]);
    impl std::fmt::Write for Feed {
        fn write_str(&mut self, text: &str) -> std::fmt::Result {
            self.0[0].write(text.as_bytes());
            self.0[1].write(text.as_bytes());
            Ok(())
        }
    }
    let built = super::running::build(s).ok()?;
    let mut feed = Feed([Default::default(), Default::default()]);
    feed.0[1].write_u64(0x9e37_79b9_7f4a_7c15); // a second, independent stream
    std::fmt::write(
        &mut feed,
        format_args!(
            "{method:?}{built:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}",
            s.geometry,
            s.irregularities,
            s.start,
            s.speed,
            s.duration,
            s.contact,
            s.impulse,
            s.lateral_acceleration,
            s.ode,
            s.sample_interval
        ),
    )
    .ok()?;
    Some((u128::from(feed.0[0].finish()) << 64) | u128::from(feed.0[1].finish()))
}

/// Expected cost rank of a case, most expensive first: a ramp-down is one run of some
/// 200 s simulated, a transient search about ten runs of 8 s, an eigenvalue search a
/// few steady solves and linearisations.
fn cost_rank(c: &Case) -> u8 {
    match c.method {
        Method::RampDown => 0,
        Method::Transient => 1,
        Method::EigenRemoved | Method::EigenViscous => 2,
    }
}

/// Run every case in parallel on rayon's threads; `base(load)` gives a load case's
/// scenario and `done` is called after each case (from any thread). A case whose method
/// and scenario equal an earlier one's (the baseline appears in five tables) is not run
/// again: it gets that case's result, noted. The threads take the cases from one queue,
/// most expensive first (longest-processing-time-first: the long ramp-down runs do not
/// start last and leave one core idle at the end); the results are in case order.
pub fn run_cases(
    cases: &[Case],
    base: &(dyn Fn(&str) -> Result<Scenario, Error> + Sync),
    st: &StudySettings,
    done: &(dyn Fn(&CaseResult) + Sync),
) -> Vec<CaseResult> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    let scenarios: Vec<Result<Scenario, Error>> = cases
        .iter()
        .map(|c| base(c.scenario_key()).and_then(|s| apply(&s, &c.variant)))
        .collect();
    // same_as[k]: the first case with case k's fingerprint
    let mut first: std::collections::BTreeMap<u128, usize> = Default::default();
    let same_as: Vec<usize> = scenarios
        .iter()
        .zip(cases)
        .enumerate()
        .map(
            |(k, (s, c))| match s.as_ref().ok().and_then(|s| fingerprint(c.method, s)) {
                Some(f) => *first.entry(f).or_insert(k),
                None => k,
            },
        )
        .collect();
    let mut order: Vec<usize> = (0..cases.len()).filter(|&k| same_as[k] == k).collect();
    order.sort_by_key(|&k| cost_rank(&cases[k])); // stable: case order within a rank
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<CaseResult>>> = Mutex::new(vec![None; cases.len()]);
    let workers = rayon::current_num_threads().clamp(1, order.len().max(1));
    rayon::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|_| {
                while let Some(&k) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let c = &cases[k];
                    let clock = std::time::Instant::now();
                    let mut r = match &scenarios[k] {
                        Ok(s) => run_applied(s, c, st),
                        Err(e) => from_search(c.clone(), Err(e.to_string())),
                    };
                    r.wall_s = clock.elapsed().as_secs_f64();
                    done(&r);
                    if let Ok(mut all) = results.lock() {
                        all[k] = Some(r);
                    }
                }
            });
        }
    });
    let mut all = results.into_inner().unwrap_or_else(|e| e.into_inner());
    for k in 0..cases.len() {
        let j = same_as[k];
        if j != k {
            let r = all[j].clone().map(|r| {
                let mut r = with_case(r, &cases[k]);
                r.note = format!(
                    "{} (the same computation as Table {} {}, {}: run once)",
                    r.note,
                    cases[j].table,
                    cases[j].load,
                    describe(&cases[j])
                );
                r.wall_s = 0.0;
                r
            });
            if let Some(r) = &r {
                done(r);
            }
            all[k] = r;
        }
    }
    all.into_iter()
        .zip(cases)
        .map(|(r, c)| r.unwrap_or_else(|| from_search(c.clone(), Err("not run".into()))))
        .collect()
}

/// Merge the results of shards: every case once (the first seen), in study order.
pub fn merge(parts: Vec<Vec<CaseResult>>) -> Vec<CaseResult> {
    let mut all: Vec<CaseResult> = parts.into_iter().flatten().collect();
    all.sort_by_key(|r| r.case.index);
    all.dedup_by(|a, b| a.case.index == b.case.index && a.case == b.case);
    all
}

/// Cases `k`, `k + n`, `k + 2n`, … of a list (shard `k` of `n`, 1-based).
pub fn shard(cases: Vec<Case>, k: usize, n: usize) -> Vec<Case> {
    cases
        .into_iter()
        .enumerate()
        .filter(|(i, _)| i % n == k - 1)
        .map(|(_, c)| c)
        .collect()
}

/// One row of a table in the JSON output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Sidebearer χ [N·s/m] (the model's when the case leaves it).
    #[serde(rename = "chi_n_s_per_m")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chi: Option<f64>,
    /// Sidebearer μ [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// What else the case changes (conicity, failure, acceleration), as text.
    pub case: String,
    /// Our critical speed [m/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_speed_m_s: Option<f64>,
    /// The seed's [m/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed_m_s: Option<f64>,
    /// Method.
    pub method: Method,
}

/// A table of the JSON output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// "4.3", …
    pub name: String,
    /// Load case.
    pub load: LoadCase,
    /// Rows in case order.
    pub rows: Vec<Row>,
}

/// Short text of what a case changes.
pub fn describe(c: &Case) -> String {
    let v = &c.variant;
    let mut parts = Vec::new();
    if let Some(mu) = v.sidebearer_mu {
        parts.push(format!("μ = {mu}"));
    }
    if let Some(chi) = v.sidebearer_chi {
        parts.push(format!("χ = {chi:.2e}"));
    }
    if let Some(mu) = v.failed_sidebearer_mu {
        parts.push(format!("one sidebearer μ = {mu}"));
    }
    if let Some(l) = v.conicity {
        parts.push(format!("λ = {l}"));
    }
    if let Some(a) = v.lateral_acceleration {
        parts.push(format!("a_y = {a} m/s²"));
    }
    if let Some(p) = v.impulse_peak {
        parts.push(format!("impulse {:.0} kN", p / 1e3));
    }
    if let Some(mu) = v.lenoir_mu {
        parts.push(format!("Lenoir μ = {mu}"));
    }
    if let Some(k) = v.sidebearer_shear_stiffness {
        parts.push(format!("sidebearer K_y = {:.0} kN/m in series", k / 1e3));
    }
    if let Some(k) = v.seized_sidebearer_stiffness {
        parts.push(format!(
            "one sidebearer seized (stuck pad, K_y = {:.0} kN/m)",
            k / 1e3
        ));
    }
    match c.method {
        Method::Transient => {}
        Method::EigenRemoved => parts.push("Linear: eigenvalues, friction removed".into()),
        Method::RampDown => parts.push("baseline, ramp-down method".into()),
        Method::EigenViscous => parts.push("Linear: eigenvalues, friction as χ dampers".into()),
    }
    if parts.is_empty() {
        "baseline".into()
    } else {
        parts.join(", ")
    }
}

/// The results grouped into the study's tables (Fig. 4.3 and the Lenoir check apart).
pub fn tables(results: &[CaseResult]) -> Vec<Table> {
    let mut out: Vec<Table> = Vec::new();
    for r in results.iter().filter(|r| r.case.table.starts_with('4')) {
        let row = Row {
            chi: r.case.variant.sidebearer_chi,
            mu: r.case.variant.sidebearer_mu,
            case: describe(&r.case),
            critical_speed_m_s: r.critical_speed_m_s,
            seed_m_s: r.case.seed_m_s,
            method: r.case.method,
        };
        match out
            .iter_mut()
            .find(|t| t.name == r.case.table && t.load == r.case.load)
        {
            Some(t) => t.rows.push(row),
            None => out.push(Table {
                name: r.case.table.clone(),
                load: r.case.load,
                rows: vec![row],
            }),
        }
    }
    out
}

/// Fig. 4.3 rows: load, impulse peak [N], critical speed [m/s].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpulseRow {
    /// Load case.
    pub load: LoadCase,
    /// Impulse peak [N].
    pub impulse_n: f64,
    /// Critical speed [m/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_speed_m_s: Option<f64>,
}

/// The Fig. 4.3 cases as rows.
pub fn impulse_rows(results: &[CaseResult]) -> Vec<ImpulseRow> {
    results
        .iter()
        .filter(|r| r.case.table == "fig4.3")
        .map(|r| ImpulseRow {
            load: r.case.load,
            impulse_n: r.case.variant.impulse_peak.unwrap_or(f64::NAN),
            critical_speed_m_s: r.critical_speed_m_s,
        })
        .collect()
}

/// The linear critical speed of one load case (the JSON's `eigen` object).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct EigenSummary {
    /// Friction removed (μ = 0, the seed's "Linear" column) [m/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_speed_m_s: Option<f64>,
    /// Hunting frequency at it [Hz].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Friction as viscous dampers of slope χ [m/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscous_critical_speed_m_s: Option<f64>,
    /// Hunting frequency at it [Hz].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscous_frequency_hz: Option<f64>,
}

/// The baseline eigenvalue cases by load ("tare", "laden"), in case order.
pub fn eigen_summary(results: &[CaseResult]) -> std::collections::BTreeMap<String, EigenSummary> {
    let mut out = std::collections::BTreeMap::new();
    for r in results
        .iter()
        .filter(|r| r.case.variant == Variant::default() && r.case.method.is_eigen())
    {
        let key = match r.case.reading {
            Reading::Eq15 => r.case.load.to_string(),
            Reading::Default => format!("{} (default model)", r.case.load),
        };
        let e: &mut EigenSummary = out.entry(key).or_default();
        match r.case.method {
            Method::EigenRemoved => {
                e.critical_speed_m_s = r.critical_speed_m_s;
                e.frequency_hz = r.frequency_hz;
            }
            Method::EigenViscous => {
                e.viscous_critical_speed_m_s = r.critical_speed_m_s;
                e.viscous_frequency_hz = r.frequency_hz;
            }
            Method::Transient | Method::RampDown => {}
        }
    }
    out
}

/// Every case as Markdown tables, one per table and load, ours beside the seed's.
pub fn markdown(results: &[CaseResult]) -> String {
    let mut s = String::new();
    let mut groups: Vec<(&str, LoadCase)> = Vec::new();
    for r in results {
        let g = (r.case.table.as_str(), r.case.load);
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let opt = |x: Option<f64>, scale: f64, prec: usize| {
        x.map_or("—".to_string(), |v| format!("{:.*}", prec, v * scale))
    };
    for (table, load) in groups {
        let title = match table {
            "fig4.3" => "Fig. 4.3: critical speed against the impulse peak".to_string(),
            "lenoir" => "Lenoir-link friction (seed §4.2: \"no influence\")".to_string(),
            "ky" => "Sidebearer pad shear stiffness K_y (Table 3.4) in series".to_string(),
            "ramp" => "Ramp-down method, baseline".to_string(),
            "model" => "The default model (rigid axle-box guide): baselines".to_string(),
            t => format!("Table {t}"),
        };
        s += &format!("\n### {title}, {load}\n\n");
        s += "| case | critical speed [m/s] | seed [m/s] | deviation | f [Hz] | wavelength [m] | limit cycle [mm] | EN 14363 ΣY rms: stable to / unstable from [m/s] | note |\n";
        s += "|---|---|---|---|---|---|---|---|---|\n";
        for r in results
            .iter()
            .filter(|r| r.case.table == table && r.case.load == load)
        {
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} / {} | {} |\n",
                describe(&r.case),
                opt(r.critical_speed_m_s, 1.0, 2),
                opt(r.case.seed_m_s, 1.0, 2),
                r.deviation
                    .map_or("—".to_string(), |d| format!("{:+.1} %", 100.0 * d)),
                opt(r.frequency_hz, 1.0, 2),
                opt(r.wavelength_m, 1.0, 1),
                opt(r.limit_cycle_amplitude_m, 1e3, 2),
                opt(r.en14363_stable_up_to_m_s, 1.0, 2),
                opt(r.en14363_unstable_from_m_s, 1.0, 2),
                r.note
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::Element;

    // Seed Tables 4.3 (laden) and 4.4 (tare): critical speed [m/s] for χ = 3.5e6 and 7.5e5
    // against μ = 0.4, 0.3, 0.1, 0.05, 0; the Linear column (laden 23.55, tare 25). The
    // printed header repeats 0.4; the six columns are μ = 0.4, 0.3, 0.1, 0.05, 0, Linear.
    const FRICTION_MU: [f64; 5] = [0.4, 0.3, 0.1, 0.05, 0.0];
    const SEED_43: [[f64; 5]; 2] = [
        [61.0, 54.0, 30.0, 26.0, 22.5],
        [53.0, 44.0, 29.0, 25.0, 22.5],
    ];
    const SEED_44: [[f64; 5]; 2] = [
        [65.0, 59.0, 37.0, 32.0, 24.0],
        [58.0, 49.0, 35.0, 31.0, 24.0],
    ];
    const CHI: [f64; 2] = [3.5e6, 7.5e5];

    /// The study's case list as it was written in code before it became the built-in study
    /// file: the reference the file must reproduce.
    fn reference_cases(study: Study, loads: &[LoadCase]) -> Vec<Case> {
        let mut out = Vec::new();
        let want = |s: Study| study == Study::All || study == s;
        // the seed's tables on the reading that reproduces its baselines (eq. 15), the default
        // model's baselines in a table of their own
        let case = |table: &str, load: LoadCase, variant, method, seed| Case {
            index: 0,
            table: table.to_string(),
            load,
            variant,
            method,
            seed_m_s: seed,
            reading: Reading::Eq15,
        };
        for &load in loads {
            let laden = load == LoadCase::Laden;
            if want(Study::Model) {
                let (seed, linear) = if laden {
                    (SEED_43[0][0], 23.55)
                } else {
                    (SEED_44[0][0], 25.0)
                };
                for (method, seed) in [
                    (Method::Transient, seed),
                    (Method::EigenRemoved, linear),
                    (Method::EigenViscous, linear),
                ] {
                    out.push(Case {
                        reading: Reading::Default,
                        ..case("model", load, Variant::default(), method, Some(seed))
                    });
                }
            }
            if want(Study::Friction) {
                let (table, seed, linear) = if laden {
                    ("4.3", SEED_43, 23.55)
                } else {
                    ("4.4", SEED_44, 25.0)
                };
                for (c, chi) in CHI.iter().enumerate() {
                    for (k, mu) in FRICTION_MU.iter().enumerate() {
                        let v = Variant {
                            sidebearer_mu: Some(*mu),
                            sidebearer_chi: Some(*chi),
                            ..Variant::default()
                        };
                        out.push(case(table, load, v, Method::Transient, Some(seed[c][k])));
                    }
                }
                for m in [Method::EigenRemoved, Method::EigenViscous] {
                    out.push(case(table, load, Variant::default(), m, Some(linear)));
                }
            }
            if want(Study::Conicity) && laden {
                for (lambda, seed) in [(0.05, 69.0), (0.2, 61.0), (0.35, 57.0)] {
                    let v = Variant {
                        conicity: Some(lambda),
                        ..Variant::default()
                    };
                    out.push(case("4.5", load, v, Method::Transient, Some(seed)));
                }
            }
            if want(Study::Failure) {
                let seeds = if laden {
                    [47.0, 49.0, 61.0]
                } else {
                    [53.0, 57.0, 65.0]
                };
                for (mu, seized, seed) in [
                    (Some(0.01), None, seeds[0]),
                    (Some(0.7), None, seeds[1]),
                    (None, Some(SIDEBEARER_KY), seeds[1]),
                    (None, None, seeds[2]),
                ] {
                    let v = Variant {
                        failed_sidebearer_mu: mu,
                        seized_sidebearer_stiffness: seized,
                        ..Variant::default()
                    };
                    out.push(case("4.6", load, v, Method::Transient, Some(seed)));
                }
            }
            if want(Study::Anc) {
                let seeds = if laden { [29.0, 61.0] } else { [40.0, 65.0] };
                for (a, seed) in [(1.0, seeds[0]), (0.0, seeds[1])] {
                    let v = Variant {
                        lateral_acceleration: Some(a),
                        ..Variant::default()
                    };
                    out.push(case("4.7", load, v, Method::Transient, Some(seed)));
                }
            }
            if want(Study::Impulse) {
                for peak_kn in [5.0, 10.0, 25.0, 50.0, 75.0, 100.0, 150.0] {
                    let v = Variant {
                        impulse_peak: Some(peak_kn * 1e3),
                        ..Variant::default()
                    };
                    out.push(case("fig4.3", load, v, Method::Transient, None));
                }
            }
            if want(Study::Ramp) {
                // the ramp-down estimate of the baseline (μ = 0.4, χ = 3.5e6)
                let seed = if laden { SEED_43[0][0] } else { SEED_44[0][0] };
                out.push(case(
                    "ramp",
                    load,
                    Variant::default(),
                    Method::RampDown,
                    Some(seed),
                ));
            }
            if want(Study::Ky) {
                for k in [None, Some(SIDEBEARER_KY)] {
                    let v = Variant {
                        sidebearer_shear_stiffness: k,
                        ..Variant::default()
                    };
                    out.push(case("ky", load, v, Method::Transient, None));
                }
            }
            if want(Study::Lenoir) {
                for mu in [0.0, 0.15, 0.3, 0.45] {
                    let v = Variant {
                        lenoir_mu: Some(mu),
                        ..Variant::default()
                    };
                    out.push(case("lenoir", load, v, Method::Transient, None));
                }
                // no friction anywhere: the transient counterpart of the Linear column's
                // "friction removed" (the same model, run nonlinearly)
                let v = Variant {
                    sidebearer_mu: Some(0.0),
                    lenoir_mu: Some(0.0),
                    ..Variant::default()
                };
                out.push(case("lenoir", load, v, Method::Transient, None));
            }
        }
        for (k, c) in out.iter_mut().enumerate() {
            c.index = k;
        }
        out
    }

    /// Catches a built-in study file that drifts from the study's case list: for every
    /// part of the study and every choice of loads, the cases read from
    /// `sweeps/stability_study.toml` equal the reference list field by field (table, load,
    /// variant, method, seed, reading, index), so `--study` runs the same computations
    /// and compares them with the same seed values.
    #[test]
    fn study_file_reproduces_the_case_list() {
        use LoadCase::{Laden, Tare};
        let parts = [
            Study::All,
            Study::Friction,
            Study::Conicity,
            Study::Failure,
            Study::Anc,
            Study::Impulse,
            Study::Lenoir,
            Study::Ky,
            Study::Ramp,
            Study::Model,
        ];
        let mut total = 0;
        for study in parts {
            for loads in [&[Tare][..], &[Laden], &[Tare, Laden], &[Laden, Tare]] {
                let want = reference_cases(study, loads);
                let got = cases(study, loads).unwrap();
                assert_eq!(got.len(), want.len(), "{study:?} {loads:?}");
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(g, w, "{study:?} {loads:?} case {}", w.index);
                }
                total += got.len();
            }
        }
        assert!(total > 0);
    }

    /// Catches a table losing or duplicating a column of the seed's.
    #[test]
    fn case_lists_match_the_seed_tables() {
        use LoadCase::{Laden, Tare};
        let all = cases(Study::All, &LoadCase::ALL).unwrap();
        let n = |t: &str, l| all.iter().filter(|c| c.table == t && c.load == l).count();
        assert_eq!(n("4.3", Laden), 12);
        assert_eq!(n("4.4", Tare), 12);
        assert_eq!(n("ramp", Tare), 1);
        assert_eq!(n("ky", Laden), 2);
        assert_eq!(n("4.5", Laden), 3);
        assert_eq!(n("4.5", Tare), 0);
        assert_eq!(n("4.6", Tare), 4);
        assert_eq!(n("4.7", Laden), 2);
        assert_eq!(n("model", Tare), 3);
        // the seed's tables on the eq. (15) reading, the model table on the default one
        assert!(all
            .iter()
            .all(|c| (c.table == "model") == (c.reading == Reading::Default)));
        // sharding partitions the list, and merging the shards restores it
        let total: usize = (1..=3).map(|k| shard(all.clone(), k, 3).len()).sum();
        assert_eq!(total, all.len());
        let results = |cs: Vec<Case>| -> Vec<CaseResult> {
            cs.into_iter()
                .map(|c| from_search(c, Err("not run".into())))
                .collect()
        };
        let parts: Vec<Vec<CaseResult>> =
            (1..=3).map(|k| results(shard(all.clone(), k, 3))).collect();
        let mut parts_twice = parts.clone();
        parts_twice.push(parts[0].clone());
        let merged = merge(parts_twice);
        assert_eq!(merged.len(), all.len());
        assert!(merged.iter().zip(&all).all(|(r, c)| r.case == *c));
        // and survive the JSON round trip
        let text = serde_json::to_string(&merged).unwrap();
        let back: Vec<CaseResult> = serde_json::from_str(&text).unwrap();
        assert_eq!(back.len(), merged.len());
    }

    /// Catches sidebearers found by their names instead of their role: renamed pads with
    /// the role get the variant, pads without the role are refused with the role named.
    #[test]
    fn sidebearers_are_found_by_role_not_by_name() {
        let base = crate::scenario::embedded("y25_tare_straight").unwrap();
        let v = Variant {
            failed_sidebearer_mu: Some(0.7),
            ..Variant::default()
        };
        let mut renamed = base.clone();
        for e in &mut renamed.vehicle.spec.friction_surface {
            e.name = e.name.replace("sidebearer_friction", "pad");
        }
        let s = apply(&renamed, &v).unwrap();
        let failed = s
            .vehicle
            .spec
            .friction_surface
            .iter()
            .filter(|e| e.mu == Some(0.7))
            .count();
        assert_eq!(failed, 1);
        let mut unmarked = base;
        for e in &mut unmarked.vehicle.spec.friction_surface {
            e.role = None;
        }
        let err = apply(&unmarked, &v).unwrap_err().to_string();
        assert!(err.contains("role = \"sidebearer\""), "{err}");
    }

    /// Catches a variant that does not reach the elements it names.
    #[test]
    fn variants_change_the_named_elements() {
        let base = crate::scenario::embedded("y25_tare_straight").unwrap();
        let v = Variant {
            sidebearer_mu: Some(0.1),
            failed_sidebearer_mu: Some(0.7),
            lenoir_mu: Some(0.2),
            conicity: Some(0.35),
            ..Variant::default()
        };
        let s = apply(&base, &v).unwrap();
        let mus: Vec<f64> = s
            .vehicle
            .system
            .elements
            .iter()
            .filter_map(|e| match &e.element {
                Element::FrictionSurface(f) if e.name.contains("sidebearer") => Some(f.law.mu),
                _ => None,
            })
            .collect();
        assert_eq!(mus.len(), 4);
        assert_eq!(mus.iter().filter(|m| **m == 0.7).count(), 1);
        assert_eq!(mus.iter().filter(|m| **m == 0.1).count(), 3);
        assert!(s.vehicle.system.elements.iter().all(|e| match &e.element {
            Element::AxleboxLenoir(a) => a.friction.mu == 0.2,
            _ => true,
        }));
        assert_eq!(s.contact.conicity, Some(0.35));
        // on the profile level λ is the profiles' and cannot be set
        let mut profile = base.clone();
        profile.contact.set_level("profile");
        let e = apply(&profile, &v).unwrap_err().to_string();
        assert!(e.contains("profile level"), "{e}");
        // K_y: the four sidebearer surfaces become friction springs with their μ, χ
        let k = apply(
            &base,
            &Variant {
                sidebearer_shear_stiffness: Some(SIDEBEARER_KY),
                sidebearer_mu: Some(0.3),
                ..Variant::default()
            },
        )
        .unwrap();
        let springs: Vec<_> = k
            .vehicle
            .system
            .elements
            .iter()
            .filter_map(|e| match &e.element {
                Element::FrictionSpring(f) => Some(f),
                _ => None,
            })
            .collect();
        assert_eq!(springs.len(), 4);
        assert!(springs
            .iter()
            .all(|f| f.law.mu == 0.3 && f.law.chi == 3.5e6));
        assert!(!k
            .vehicle
            .system
            .elements
            .iter()
            .any(|e| matches!(e.element, Element::FrictionSurface(_))));
    }

    /// Catches a study that runs one computation twice, or shares a result between cases
    /// that differ: the baseline's duplicates (μ = 0.4 and χ = 3.5e6 set to the model's
    /// values, no failure, a_y = 0, the 25 kN impulse, no K_y, the model's Lenoir μ) share
    /// one fingerprint, while μ = 0.3, another impulse and the eigenvalue method differ;
    /// a duplicate's result is the first case's, under its own case and seed deviation.
    #[test]
    fn identical_cases_run_once() {
        let base = crate::scenario::embedded("y25_tare_eq15_straight").unwrap();
        let all: Vec<Case> = cases(Study::All, &[LoadCase::Tare])
            .unwrap()
            .into_iter()
            .filter(|c| c.reading == Reading::Eq15)
            .collect();
        let print = |c: &Case| fingerprint(c.method, &apply(&base, &c.variant).unwrap());
        let baseline = print(&all[0]);
        assert!(baseline.is_some());
        let same: Vec<&Case> = all.iter().filter(|c| print(c) == baseline).collect();
        let tables: Vec<&str> = same.iter().map(|c| c.table.as_str()).collect();
        assert_eq!(tables, ["4.4", "4.6", "4.7", "fig4.3", "ky", "lenoir"]);
        let mu03 = all
            .iter()
            .find(|c| c.variant.sidebearer_mu == Some(0.3))
            .unwrap();
        let eigen = all.iter().find(|c| c.method.is_eigen()).unwrap();
        let peak = all
            .iter()
            .find(|c| c.variant.impulse_peak == Some(50e3))
            .unwrap();
        for c in [mu03, eigen, peak] {
            assert_ne!(print(c), baseline, "{}", describe(c));
        }
        // two cases, one scenario: run once, the second gets the first's result
        let pair = vec![all[0].clone(), same[1].clone()];
        let st = StudySettings {
            search: crate::analysis::stability::SearchSettings {
                wheelset: 1,
                duration: 0.6,
                range: (5.0, 6.0),
                start: 5.0,
                step: 1.0,
                tolerance: 0.25,
                criterion: crate::analysis::stability::DecayCriterion::default(),
                tolerance_check: None,
                scan: None,
                ensemble: 1,
                tighten: 1.0,
            },
            eigen_range: (5.0, 6.0),
        };
        let out = run_cases(&pair, &|_| Ok(base.clone()), &st, &|_| {});
        assert_eq!(out.len(), 2);
        assert_eq!(out[1].case, pair[1]);
        assert_eq!(out[1].runs, out[0].runs);
        assert!(out[0].wall_s > 0.0 && out[1].wall_s == 0.0);
        assert!(out[1].note.contains("run once"), "{}", out[1].note);
        assert_eq!(out[1].case.seed_m_s, pair[1].seed_m_s);
    }

    /// Catches a seized sidebearer that still slides, or is stiffer or softer than its pad:
    /// the stuck pad is a shear spring K_y in the pad plane, so the body yawing by δ about
    /// the pivot meets the moment K_y·y_sb²·δ from it (y_sb = 0.85 m), and its friction
    /// element is gone while the other three pads keep theirs.
    #[test]
    fn seized_sidebearer_is_a_stuck_pad() {
        use crate::bodies::MarkerState;
        use crate::elements::{ElementInput, ForceElement};
        use crate::math::Vec3;
        let base = crate::scenario::embedded("y25_tare_straight").unwrap();
        let v = Variant {
            seized_sidebearer_stiffness: Some(SIDEBEARER_KY),
            ..Variant::default()
        };
        let s = apply(&base, &v).unwrap();
        let sys = &s.vehicle.system;
        let pad = sys
            .elements
            .iter()
            .find(|e| e.name == "sidebearer_friction_11")
            .unwrap();
        assert_eq!(pad.element.kind(), "bushing");
        let sliding = sys
            .elements
            .iter()
            .filter(|e| matches!(e.element, Element::FrictionSurface(_)))
            .filter(|e| e.name.contains("sidebearer"))
            .count();
        assert_eq!(sliding, 3);
        let (pivot, at) = (Vec3::new(4.6, 0.0, 0.8), Vec3::new(4.6, -0.85, 0.8));
        let delta = 1e-4;
        let rz = nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), delta).into_inner();
        let i = MarkerState {
            position: pivot + rz * (at - pivot),
            axes: rz,
            ..MarkerState::default()
        };
        let j = MarkerState {
            position: at,
            ..MarkerState::default()
        };
        let out = pad.element.evaluate(&ElementInput::new(0.0, &i, &j, &[]));
        let moment = (out.point - pivot).cross(&out.force) + out.torque;
        let want = -SIDEBEARER_KY * 0.85 * 0.85 * delta;
        assert!(
            (moment[2] - want).abs() < 1e-3 * want.abs(),
            "yaw moment {} against {want}",
            moment[2]
        );
    }
}
