//! The track irregularities an engineer checks a synthesis by: the Welch estimate of the
//! PSD of synthesised alignment and level against the ERRI B176 target spectra, for both
//! levels, on logarithmic axes. Computed from the running synthesis, not typed in.

use crate::{Error, Result};

use super::document::{Artifact, Section};
use super::plot::{Chart, Series};
use crate::track::psd::{Channel, PsdParams, SpectrumLevel};
use crate::track::spectral::welch;
use crate::track::synthesis::SynthesisSpec;

/// Length of the synthesised stretch [m] and the Welch segment [samples].
const LENGTH: f64 = 8000.0;
const SEGMENT: usize = 1024;
/// Seed of the synthesis.
const SEED: u64 = 1;

/// Report section: the synthesised and the target PSD of alignment and level.
pub fn irregularity_section() -> Result<Section> {
    let mut sec = Section::new("irregularities", "Track irregularities (ERRI B176)");
    let levels = [
        (SpectrumLevel::ErriB176Low, "low level"),
        (SpectrumLevel::ErriB176High, "high level"),
    ];
    let mut profiles = Vec::new();
    for (level, _) in levels {
        let spec = SynthesisSpec::new(level, SEED, LENGTH);
        let p = spec
            .synthesize("<report>")
            .map_err(|e| Error::analysis(format!("synthesis of {level:?}"), e))?;
        profiles.push((spec, p));
    }
    let (spec0, _) = &profiles[0];
    sec.paragraph(&format!(
        "Irregularities synthesised by raildyn as a sum of harmonics with random phases (Shinozuka & Jan 1972; seed {SEED}, {:.0} km at {} m, wavelengths {}–{} m), their PSD estimated by Welch's method (Hann windows of {SEGMENT} samples, 50 % overlap), beside the ERRI B176 target spectra. Method: docs/track.md.",
        LENGTH / 1e3,
        spec0.step,
        spec0.wavelength_min,
        spec0.wavelength_max
    ));
    for (channel, name, file) in [
        (
            Channel::Alignment,
            "alignment",
            "irregularity_psd_alignment.svg",
        ),
        (
            Channel::Level,
            "vertical level",
            "irregularity_psd_level.svg",
        ),
    ] {
        let mut chart = Chart::new(
            format!("PSD of the {name}: synthesis against ERRI B176"),
            "spatial frequency Ω [rad/m]",
            "PSD [m²/(rad/m)]",
        )
        .log_log();
        for (k, ((level, label), (spec, profile))) in levels.iter().zip(&profiles).enumerate() {
            let (_, x) = profile.samples(channel);
            let est = welch(x, spec.step, SEGMENT).ok_or_else(|| {
                Error::analysis(
                    "irregularity PSD",
                    "the synthesis is shorter than one Welch segment",
                )
            })?;
            let two_pi = 2.0 * std::f64::consts::PI;
            let band = (two_pi / spec.wavelength_max, two_pi / spec.wavelength_min);
            let pts: Vec<(f64, f64)> = est
                .omega
                .iter()
                .zip(&est.density)
                .filter(|(w, _)| **w >= band.0 && **w <= band.1)
                .map(|(w, g)| (*w, *g))
                .collect();
            let params = PsdParams::erri_b176(*level);
            let target: Vec<(f64, f64)> = pts
                .iter()
                .map(|(w, _)| (*w, params.psd(channel, *w)))
                .collect();
            chart
                .series
                .push(Series::line(format!("synthesis, {label} (Welch)"), pts).coloured_as(2 * k));
            chart
                .series
                .push(Series::line(format!("ERRI B176 {label}"), target).coloured_as(2 * k + 1));
        }
        sec.figure(
            Artifact::text(file, chart.to_svg()?),
            &format!("One-sided PSD of the synthesised {name} (Welch estimate) and the ERRI B176 target, low and high level, inside the synthesis band"),
        );
    }
    Ok(sec)
}
