//! Synthesis of irregularities from one-sided PSDs as a sum of harmonics with random
//! phases (Shinozuka & Jan, J. Sound Vib. 25(1), 1972):
//! z(s) = Σ_k √(2·G(Ω_k)·ΔΩ)·cos(Ω_k·s + θ_k), with the band [Ω_min, Ω_max] cut into N
//! equal bins of width ΔΩ, Ω_k drawn uniformly inside bin k (so the signal does not repeat
//! with period 2π/ΔΩ) and θ_k uniform in [0, 2π), all from one seeded
//! [`Xoshiro256`]: the same seed gives bit-identical irregularities. The four channels are
//! independent processes, drawn in the order alignment, level, cross level, gauge.
//! The harmonics are summed on a uniform grid by a rotation recurrence (only + and ×
//! after the first sample) and the result is a spline-interpolated
//! [`IrregularityProfile`].

use serde::Deserialize;

use super::irregularity::IrregularityProfile;
use super::psd::{Channel, PsdParams, SpectrumLevel};
use super::rng::Xoshiro256;
use crate::error::{fmt_num, InputError, InputErrors};

/// How to synthesise irregularities (a `[irregularity]` table of a scenario).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SynthesisSpec {
    /// A named spectrum; give this or `psd`.
    pub spectrum: Option<SpectrumLevel>,
    /// Custom spectrum parameters; give this or `spectrum`.
    pub psd: Option<PsdParams>,
    /// Random seed.
    pub seed: u64,
    /// First s of the synthesised stretch [m].
    #[serde(default)]
    pub s_start: f64,
    /// Length of the synthesised stretch [m].
    pub length: f64,
    /// Sample spacing [m].
    #[serde(default = "default_step")]
    pub step: f64,
    /// Shortest wavelength [m].
    #[serde(default = "default_wavelength_min")]
    pub wavelength_min: f64,
    /// Longest wavelength [m].
    #[serde(default = "default_wavelength_max")]
    pub wavelength_max: f64,
    /// Number of harmonics per channel (default: one per 2π/length of the band).
    pub harmonics: Option<usize>,
    /// Channels to synthesise (default all four); the others are zero.
    pub channels: Option<Vec<ChannelName>>,
    /// Length over which the irregularities rise from zero at `s_start` by a raised cosine,
    /// so a run starting there meets no step [m] (default 0: none).
    #[serde(default)]
    pub fade_in: f64,
}

/// A channel as named in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChannelName {
    /// Lateral alignment.
    Alignment,
    /// Vertical level.
    Level,
    /// Cross level.
    CrossLevel,
    /// Gauge deviation.
    Gauge,
}

impl From<ChannelName> for Channel {
    fn from(c: ChannelName) -> Self {
        match c {
            ChannelName::Alignment => Channel::Alignment,
            ChannelName::Level => Channel::Level,
            ChannelName::CrossLevel => Channel::CrossLevel,
            ChannelName::Gauge => Channel::Gauge,
        }
    }
}

/// Default sample spacing of a synthesis [m].
pub const DEFAULT_STEP: f64 = 0.25;
/// Default shortest wavelength [m].
pub const DEFAULT_WAVELENGTH_MIN: f64 = 3.0;
/// Default longest wavelength [m] (the D1–D3 bands of EN 13848 together).
pub const DEFAULT_WAVELENGTH_MAX: f64 = 150.0;

fn default_step() -> f64 {
    DEFAULT_STEP
}
fn default_wavelength_min() -> f64 {
    DEFAULT_WAVELENGTH_MIN
}
fn default_wavelength_max() -> f64 {
    DEFAULT_WAVELENGTH_MAX
}

/// Most samples per channel a synthesis may produce (4e6: 1000 km at the default 0.25 m
/// step; the four channels and their spline take about 0.5 GB).
pub const MAX_SAMPLES: usize = 4_000_000;

/// Finest sample step of a synthesis [m] (1 mm).
pub const MIN_STEP: f64 = 1e-3;

/// Most harmonics per channel.
pub const MAX_HARMONICS: usize = 100_000;

/// Most samples × harmonics per channel. The sum of harmonics costs one rotation per
/// sample and harmonic, 3.5–7.5 ns each on this 2-core machine (19.4 km at the defaults,
/// 2e9 terms, took 15 s), and the default harmonics grow with the length, so the work
/// grows with length²: 1.5e8 is 10.7 km at the default step and band, 2–5 s for the four
/// channels. Longer irregular track needs a coarser step, fewer harmonics or a measured
/// file (`docs/track.md`; an FFT synthesis on a frequency grid would be O(n log n), but
/// it drops the random frequency inside each bin that keeps the signal from repeating).
pub const MAX_SYNTHESIS_WORK: f64 = 1.5e8;

impl SynthesisSpec {
    /// A default spec for a named spectrum over [0, length].
    pub fn new(spectrum: SpectrumLevel, seed: u64, length: f64) -> Self {
        Self {
            spectrum: Some(spectrum),
            psd: None,
            seed,
            s_start: 0.0,
            length,
            step: default_step(),
            wavelength_min: default_wavelength_min(),
            wavelength_max: default_wavelength_max(),
            harmonics: None,
            channels: None,
            fade_in: 0.0,
        }
    }

    /// Validate; errors name `prefix.field`.
    pub fn validate(&self, source: &str, prefix: &str) -> Result<PsdParams, InputErrors> {
        let mut errs = Vec::new();
        let f = |n: &str| format!("{prefix}.{n}");
        let params = match (self.spectrum, self.psd) {
            (Some(level), None) => Some(PsdParams::erri_b176(level)),
            (None, Some(p)) => {
                errs.extend(p.validate(source, &f("psd")));
                Some(p)
            }
            _ => {
                errs.push(InputError::new(
                    source,
                    f("spectrum"),
                    "give exactly one of `spectrum` (erri_b176_low, erri_b176_high) or a `psd` table",
                ));
                None
            }
        };
        for (name, v) in [
            ("length", self.length),
            ("step", self.step),
            ("wavelength_min", self.wavelength_min),
            ("wavelength_max", self.wavelength_max),
        ] {
            if !v.is_finite() || v <= 0.0 {
                errs.push(InputError::new(
                    source,
                    f(name),
                    format!("must be finite and > 0, got {}", fmt_num(v)),
                ));
            }
        }
        if !self.fade_in.is_finite() || self.fade_in < 0.0 || self.fade_in > self.length {
            errs.push(InputError::new(
                source,
                f("fade_in"),
                format!(
                    "must be finite, >= 0 and at most the length ({} m), got {}",
                    self.length, self.fade_in
                ),
            ));
        }
        // as a scenario's start: within ±1e7 m, where samples MIN_STEP apart stay distinct
        if !(self.s_start.is_finite() && self.s_start.abs() <= 1e7) {
            errs.push(InputError::new(
                source,
                f("s_start"),
                format!(
                    "must be a distance within ±1e7 m, got {}",
                    fmt_num(self.s_start)
                ),
            ));
        }
        // finer than a millimetre resolves nothing a contact patch feels, and at ±1e7 m the
        // samples would round onto one another
        if self.step.is_finite() && self.step > 0.0 && self.step < MIN_STEP {
            errs.push(InputError::new(
                source,
                f("step"),
                format!("must be at least {MIN_STEP} m, got {}", fmt_num(self.step)),
            ));
        }
        if self.wavelength_min >= self.wavelength_max {
            errs.push(InputError::new(
                source,
                f("wavelength_min"),
                format!(
                    "must be below wavelength_max ({} m), got {} m",
                    self.wavelength_max, self.wavelength_min
                ),
            ));
        }
        if self.wavelength_min < 2.0 * self.step {
            errs.push(InputError::new(
                source,
                f("wavelength_min"),
                format!(
                    "{} m is shorter than two samples (step {} m): aliasing",
                    self.wavelength_min, self.step
                ),
            ));
        }
        let samples = (self.length / self.step).floor() + 1.0;
        if !(samples.is_finite() && samples <= MAX_SAMPLES as f64) {
            errs.push(InputError::new(
                source,
                f("length"),
                format!(
                    "{} m at a step of {} m is {} samples per channel; at most {MAX_SAMPLES} are synthesised",
                    fmt_num(self.length),
                    fmt_num(self.step),
                    fmt_num(samples)
                ),
            ));
        }
        if let Some(n) = self.harmonics {
            if n == 0 || n > MAX_HARMONICS {
                errs.push(InputError::new(
                    source,
                    f("harmonics"),
                    format!("must be between 1 and {MAX_HARMONICS}, got {n}"),
                ));
            }
        }
        let harmonics = self.harmonic_count() as f64;
        let work = samples * harmonics;
        if errs.is_empty() && !(work.is_finite() && work <= MAX_SYNTHESIS_WORK) {
            errs.push(InputError::new(
                source,
                f("length"),
                format!(
                    "{} samples × {} harmonics per channel is {} terms, more than {MAX_SYNTHESIS_WORK:e}: synthesise a shorter stretch, use a coarser `step`, fewer `harmonics` or a measured file",
                    fmt_num(samples),
                    fmt_num(harmonics),
                    fmt_num(work)
                ),
            ));
        }
        match (errs.is_empty(), params) {
            (true, Some(p)) => Ok(p),
            _ => Err(InputErrors(errs)),
        }
    }

    /// Harmonics per channel: as given, or one per 2π/length of the band (saturating for
    /// absurd lengths; [`Self::validate`] bounds it).
    pub fn harmonic_count(&self) -> usize {
        let two_pi = 2.0 * std::f64::consts::PI;
        let (w_min, w_max) = (two_pi / self.wavelength_max, two_pi / self.wavelength_min);
        self.harmonics.unwrap_or_else(|| {
            let n = ((w_max - w_min) * self.length / two_pi).ceil();
            if n.is_finite() && n >= 1.0 {
                n.min(usize::MAX as f64) as usize
            } else {
                1
            }
        })
    }

    /// Synthesise the irregularities (validated first; errors name the scenario's
    /// `irregularities.synthesis` table).
    pub fn synthesize(&self, source: &str) -> Result<IrregularityProfile, InputErrors> {
        self.synthesize_in(source, "irregularities.synthesis")
    }

    /// Synthesise the irregularities, errors naming `prefix.field` of `source`.
    pub fn synthesize_in(
        &self,
        source: &str,
        prefix: &str,
    ) -> Result<IrregularityProfile, InputErrors> {
        let params = self.validate(source, prefix)?;
        let two_pi = 2.0 * std::f64::consts::PI;
        let (w_min, w_max) = (two_pi / self.wavelength_max, two_pi / self.wavelength_min);
        let n_h = self.harmonic_count();
        let n_s = (self.length / self.step).floor() as usize + 1;
        let s: Vec<f64> = (0..n_s)
            .map(|k| self.s_start + k as f64 * self.step)
            .collect();
        let chosen: Vec<Channel> = match &self.channels {
            Some(list) => list.iter().map(|c| Channel::from(*c)).collect(),
            None => Channel::ALL.to_vec(),
        };
        let mut rng = Xoshiro256::seed_from_u64(self.seed);
        let mut values: [Vec<f64>; 4] = Default::default();
        for c in Channel::ALL {
            if chosen.contains(&c) {
                let mut buf = vec![0.0; n_s];
                let band = (w_min, w_max);
                sum_harmonics(&params, c, band, n_h, self.step, &mut rng, &mut buf);
                if self.fade_in > 0.0 {
                    for (k, v) in buf.iter_mut().enumerate() {
                        let u = k as f64 * self.step / self.fade_in;
                        if u >= 1.0 {
                            break;
                        }
                        *v *= 0.5 - 0.5 * (std::f64::consts::PI * u).cos();
                    }
                }
                values[c as usize] = buf;
            } else {
                // The same draws as a synthesised channel, so a channel's signal does not
                // depend on which others are chosen.
                for _ in 0..2 * n_h {
                    rng.next_u64();
                }
                values[c as usize] = vec![0.0; n_s];
            }
        }
        IrregularityProfile::from_samples(
            format!(
                "synthesis seed {} ({}, {}–{} m, {} harmonics)",
                self.seed,
                match self.spectrum {
                    Some(SpectrumLevel::ErriB176Low) => "ERRI B176 low level",
                    Some(SpectrumLevel::ErriB176High) => "ERRI B176 high level",
                    None => "custom PSD",
                },
                self.wavelength_min,
                self.wavelength_max,
                n_h
            ),
            s,
            values,
        )
    }
}

/// Add the harmonics of one channel onto `out` (samples at k·step from the stretch start).
pub fn sum_harmonics(
    params: &PsdParams,
    channel: Channel,
    band: (f64, f64),
    n_harmonics: usize,
    step: f64,
    rng: &mut Xoshiro256,
    out: &mut [f64],
) {
    let d_omega = (band.1 - band.0) / n_harmonics as f64;
    for k in 0..n_harmonics {
        let omega = band.0 + (k as f64 + rng.next_f64()) * d_omega;
        let phase = 2.0 * std::f64::consts::PI * rng.next_f64();
        let amp = (2.0 * params.psd(channel, omega) * d_omega).sqrt();
        // Rotation recurrence: (c, s) of Ω·s_k + θ advanced by Ω·step each sample.
        let (mut sn, mut cs) = phase.sin_cos();
        let (ds, dc) = (omega * step).sin_cos();
        for (j, v) in out.iter_mut().enumerate() {
            *v += amp * cs;
            let nc = cs * dc - sn * ds;
            sn = sn * dc + cs * ds;
            cs = nc;
            // Renormalise now and then so rounding does not change the amplitude.
            if j % 1024 == 1023 {
                let r = 1.5 - 0.5 * (cs * cs + sn * sn);
                cs *= r;
                sn *= r;
            }
        }
    }
}
