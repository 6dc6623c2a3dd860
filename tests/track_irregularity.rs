//! Track irregularities: measured-geometry CSV (units, interpolation, validation) and the
//! synthesis from ERRI B176 spectra (PSD within 1.5 dB, reproducibility per seed).

use std::path::Path;

use raildyn::track::irregularity::IrregularityProfile;
use raildyn::track::psd::{Channel, PsdParams, SpectrumLevel};
use raildyn::track::spectral::welch;
use raildyn::track::synthesis::SynthesisSpec;

/// Acceptance of the synthesised PSD: within 1.5 dB of the target.
const PSD_TOL_DB: f64 = 1.5;

/// Catches mm/m confusion and a wrong spline: the example file holds
/// alignment = 2 mm·sin(2πs/20), level = −1.5 mm·cos(2πs/12.5), cross level 0.8 mm·sin(2πs/30)
/// sampled every 0.5 m; the interpolant and its derivative match the sines between samples.
#[test]
fn measured_csv_is_read_in_metres_and_interpolated() {
    let p = IrregularityProfile::from_csv(Path::new("tests/data/track/irregularity_example.csv"))
        .unwrap();
    assert_eq!(p.range(), (0.0, 100.0));
    let two_pi = 2.0 * std::f64::consts::PI;
    for k in 0..400 {
        let s = 0.1 + 0.2437 * k as f64;
        let (v, d) = p.at(s);
        let a = 2e-3 * (two_pi * s / 20.0).sin();
        let da = 2e-3 * two_pi / 20.0 * (two_pi * s / 20.0).cos();
        let l = -1.5e-3 * (two_pi * s / 12.5).cos();
        let c = 0.8e-3 * (two_pi * s / 30.0).sin();
        // Natural cubic spline: error O(h⁴·|z''''|) inside, O(h²·|z''|) at an end.
        assert!(
            (v.alignment - a).abs() < 5e-6,
            "s {s}: {} vs {a}",
            v.alignment
        );
        assert!((v.level - l).abs() < 2e-5, "s {s}: {} vs {l}", v.level);
        assert!((v.cross_level - c).abs() < 5e-6);
        assert_eq!(v.gauge, 0.0); // column absent
        assert!(
            (d.alignment - da).abs() < 2e-5,
            "s {s}: {} vs {da}",
            d.alignment
        );
    }
    // Outside the data: perfect track, and `covers` says so.
    assert_eq!(p.at(100.5).0.alignment, 0.0);
    assert!(p.covers(0.0, 100.0) && !p.covers(0.0, 100.1));
}

/// Catches a derivative inconsistent with the values (rail velocities V·dz/ds).
#[test]
fn interpolant_derivative_matches_difference() {
    let text = "s_m,level_mm\n0,0\n1.0,2\n2.5,-1\n3,0.5\n5,3\n";
    let p = IrregularityProfile::parse_csv(text, "t.csv").unwrap();
    for s in [0.3, 1.2, 2.7, 4.4] {
        let h = 1e-6;
        let fd = (p.at(s + h).0.level - p.at(s - h).0.level) / (2.0 * h);
        assert!((p.at(s).1.level - fd).abs() < 1e-7);
    }
    // C¹ at a knot.
    let (l, r) = (p.at(2.5 - 1e-9).1.level, p.at(2.5 + 1e-9).1.level);
    assert!((l - r).abs() < 1e-6);
}

/// Catches a C¹-only interpolant: the rails' accelerations V²·z'' must not jump at the
/// samples (a kink in the contact forces at every sample triples the integrator's steps on
/// ERRI irregularities, docs/track.md). One-sided second differences of the slope at each
/// interior knot agree; the end curvature is zero (natural spline).
#[test]
fn interpolant_is_c2_at_the_knots() {
    let text = "s_m,level_mm\n0,0\n1.0,2\n2.5,-1\n3,0.5\n5,3\n6,0\n";
    let p = IrregularityProfile::parse_csv(text, "t.csv").unwrap();
    let h = 1e-4;
    let curv = |s: f64, side: f64| (p.at(s + side * h).1.level - p.at(s).1.level) / (side * h);
    for knot in [1.0, 2.5, 3.0, 5.0] {
        let (l, r) = (curv(knot, -1.0), curv(knot, 1.0));
        let scale = l.abs().max(r.abs()).max(1e-3);
        // one-sided differences carry O(h·z''') each: 1e-4 m × z''' ~ 1e-2 → a few 1e-6
        assert!((l - r).abs() < 1e-2 * scale, "knot {knot}: z'' {l} vs {r}");
    }
    // (the three-point Hermite spline it replaces jumps by 14–100 % at these knots)
    for end in [0.0 + h, 6.0 - h] {
        let side = if end < 1.0 { 1.0 } else { -1.0 };
        assert!(curv(end, side).abs() < 2e-3 * curv(2.5, 1.0).abs().max(1e-3) + 1e-5);
    }
}

fn csv_errors(text: &str) -> Vec<(String, String)> {
    let e = IrregularityProfile::parse_csv(text, "bad.csv").unwrap_err();
    e.0.into_iter()
        .inspect(|x| assert_eq!(x.file, "bad.csv"))
        .map(|x| (x.field, x.reason))
        .collect()
}

/// Catches bad measured files accepted: non-monotonic s, unknown column, missing unit,
/// non-numeric value, s not first.
#[test]
fn bad_csv_names_field_and_reason() {
    let e = csv_errors("s_m,alignment_mm\n0,1\n1,2\n0.5,3\n2,1\n");
    assert_eq!(e[0].0, "s_m[2]");
    assert!(e[0].1.contains("increase"), "{e:?}");
    let e = csv_errors("s_m,twist_mm\n0,1\n1,2\n");
    assert_eq!(e[0].0, "twist_mm");
    let e = csv_errors("s_m,alignment\n0,1\n1,2\n");
    assert_eq!(e[0].0, "alignment");
    assert!(e[0].1.contains("unit"));
    let e = csv_errors("s_m,level_mm\n0,1\n1,abc\n");
    assert_eq!(e[0].0, "level_mm[1]");
    let e = csv_errors("level_mm,s_m\n0,1\n1,2\n");
    assert!(e[0].1.contains("first column"), "{e:?}");
    let e = csv_errors("s_m,level_mm\n0,1\n");
    assert_eq!(e[0].0, "s_m");
}

fn spec(level: SpectrumLevel, seed: u64, length: f64) -> SynthesisSpec {
    SynthesisSpec {
        step: 1.0,
        ..SynthesisSpec::new(level, seed, length)
    }
}

/// Catches a wrong amplitude √(2GΔΩ), a two-sided/one-sided or rad/cycle mix-up, or
/// missing harmonics: the Welch estimate of each synthesised channel, averaged in
/// third-octave bands inside the synthesis band (20 km at 1 m, 1600 harmonics), is within
/// 1.5 dB of the target PSD, for
/// both ERRI B176 levels and all four channels.
#[test]
fn synthesised_psd_matches_target_within_1_5_db() {
    let length = 20_000.0;
    let segment = 1024; // 1024 m at 1 m: ΔΩ = 6.1e-3 rad/m, 38 segments
    let mut worst: f64 = 0.0;
    for level in [SpectrumLevel::ErriB176Low, SpectrumLevel::ErriB176High] {
        // 1600 harmonics: about five per Welch bin (keeps the test quick).
        let sp = SynthesisSpec {
            harmonics: Some(1600),
            ..spec(level, 11, length)
        };
        let prof = sp.synthesize("test").unwrap();
        let params = PsdParams::erri_b176(level);
        let two_pi = 2.0 * std::f64::consts::PI;
        let (w_min, w_max) = (two_pi / sp.wavelength_max, two_pi / sp.wavelength_min);
        for ch in Channel::ALL {
            let (_, x) = prof.samples(ch);
            let est = welch(x, sp.step, segment).unwrap();
            let d_omega = est.omega[0];
            // Third-octave bands from 3 bins above Ω_min (window main lobe) to Ω_max/1.1.
            let mut lo = w_min + 3.0 * d_omega;
            let mut bands = 0;
            while lo * 2f64.powf(1.0 / 3.0) < w_max / 1.1 {
                let hi = lo * 2f64.powf(1.0 / 3.0);
                let (mut e_sum, mut t_sum) = (0.0, 0.0);
                for (w, g) in est.omega.iter().zip(&est.density) {
                    if *w >= lo && *w < hi {
                        e_sum += g;
                        t_sum += params.psd(ch, *w);
                    }
                }
                if t_sum > 0.0 {
                    let db = 10.0 * (e_sum / t_sum).log10();
                    worst = worst.max(db.abs());
                    assert!(
                        db.abs() < PSD_TOL_DB,
                        "{level:?} {ch:?} band {lo:.4}–{hi:.4} rad/m: {db:.2} dB"
                    );
                    bands += 1;
                }
                lo = hi;
            }
            assert!(bands >= 12, "{bands}");
        }
    }
    println!("largest third-octave deviation of the synthesised PSD: {worst:.3} dB");
}

/// Catches a synthesis whose variance is not the band integral of the PSD.
#[test]
fn synthesised_variance_equals_band_integral() {
    let mut sp = spec(SpectrumLevel::ErriB176High, 3, 20_000.0);
    sp.channels = Some(vec![raildyn::track::synthesis::ChannelName::Level]);
    let prof = sp.synthesize("test").unwrap();
    let params = PsdParams::erri_b176(SpectrumLevel::ErriB176High);
    let two_pi = 2.0 * std::f64::consts::PI;
    let target = params.band_variance(
        Channel::Level,
        two_pi / sp.wavelength_max,
        two_pi / sp.wavelength_min,
    );
    let (_, x) = prof.samples(Channel::Level);
    let var = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
    // Deterministic amplitudes: the sample variance differs from Σ a_k²/2 only by the
    // cross terms of harmonics over a finite length (a few per cent for 20 km).
    assert!((var / target - 1.0).abs() < 0.05, "{var} vs {target}");
    println!(
        "ERRI B176 high level, level channel, 3–150 m: rms {:.2} mm (target {:.2} mm)",
        var.sqrt() * 1e3,
        target.sqrt() * 1e3
    );
}

/// Catches non-reproducible synthesis (the same seed must give bit-identical
/// irregularities) and a seed that is ignored (different seeds must differ).
#[test]
fn same_seed_bit_identical_different_seed_differs() {
    let a = spec(SpectrumLevel::ErriB176Low, 42, 2000.0)
        .synthesize("a")
        .unwrap();
    let b = spec(SpectrumLevel::ErriB176Low, 42, 2000.0)
        .synthesize("b")
        .unwrap();
    let c = spec(SpectrumLevel::ErriB176Low, 43, 2000.0)
        .synthesize("c")
        .unwrap();
    for ch in Channel::ALL {
        let (xa, xb, xc) = (a.samples(ch).1, b.samples(ch).1, c.samples(ch).1);
        assert!(xa.iter().zip(xb).all(|(p, q)| p.to_bits() == q.to_bits()));
        let diff = xa.iter().zip(xc).filter(|(p, q)| p != q).count();
        assert!(diff > xa.len() * 9 / 10, "{ch:?}: {diff}");
    }
    // A channel's signal does not depend on which other channels are chosen.
    let mut only = spec(SpectrumLevel::ErriB176Low, 42, 2000.0);
    only.channels = Some(vec![raildyn::track::synthesis::ChannelName::Gauge]);
    let d = only.synthesize("d").unwrap();
    assert_eq!(d.samples(Channel::Gauge).1, a.samples(Channel::Gauge).1);
    assert!(d.samples(Channel::Level).1.iter().all(|v| *v == 0.0));
}

/// Catches NaN or negative PSD parameters, inconsistent bands, and a start or step whose
/// samples round onto one another accepted.
#[test]
fn bad_synthesis_input_names_field() {
    let mut sp = spec(SpectrumLevel::ErriB176Low, 1, 100.0);
    sp.spectrum = None;
    let mut p = PsdParams::erri_b176(SpectrumLevel::ErriB176Low);
    p.a_alignment = f64::NAN;
    p.omega_r = -0.02;
    sp.psd = Some(p);
    sp.wavelength_min = 200.0;
    let e = sp.synthesize("s.toml").unwrap_err().0;
    let fields: Vec<&str> = e.iter().map(|x| x.field.as_str()).collect();
    assert!(
        fields.contains(&"irregularities.synthesis.psd.a_alignment"),
        "{fields:?}"
    );
    assert!(
        fields.contains(&"irregularities.synthesis.psd.omega_r"),
        "{fields:?}"
    );
    assert!(
        fields.contains(&"irregularities.synthesis.wavelength_min"),
        "{fields:?}"
    );
    let mut both = spec(SpectrumLevel::ErriB176Low, 1, 100.0);
    both.psd = Some(PsdParams::erri_b176(SpectrumLevel::ErriB176High));
    assert_eq!(
        both.synthesize("s.toml").unwrap_err().0[0].field,
        "irregularities.synthesis.spectrum"
    );
    let mut neg = spec(SpectrumLevel::ErriB176Low, 1, -5.0);
    neg.step = 0.0;
    assert!(neg.synthesize("s.toml").is_err());
    // a start so far out that its samples round to one another: refused by its own field,
    // in one line, not as one rejected sample per row of the synthesised profile
    for s_start in [-1e300, 1e300, 2e7, f64::INFINITY] {
        let mut far = spec(SpectrumLevel::ErriB176Low, 1, 100.0);
        far.s_start = s_start;
        let e = far.synthesize("s.toml").unwrap_err();
        assert_eq!(e.0.len(), 1, "{s_start}: {e}");
        assert_eq!(e.0[0].field, "irregularities.synthesis.s_start");
    }
    let mut edge = spec(SpectrumLevel::ErriB176Low, 1, 100.0);
    edge.s_start = -1e7;
    assert!(edge.synthesize("s.toml").is_ok());
    // a step finer than a millimetre is refused by its field; a millimetre at the far
    // start gives distinct samples
    let mut fine = spec(SpectrumLevel::ErriB176Low, 1, 0.5);
    (fine.step, fine.wavelength_min, fine.wavelength_max) = (1e-9, 3e-9, 1.0);
    let e = fine.synthesize("s.toml").unwrap_err().0;
    assert_eq!(e[0].field, "irregularities.synthesis.step", "{e:?}");
    (fine.step, fine.wavelength_min, fine.s_start) = (1e-3, 3e-3, 1e7);
    assert!(fine.synthesize("s.toml").is_ok());
}

/// Catches errors that grow with the input: a measured file whose every row is out of
/// order gives the first rows' errors and the count of the rest, in memory and on screen.
#[test]
fn a_file_of_bad_rows_gives_a_bounded_message() {
    let rows: String = (0..100_000).map(|k| format!("{},1\n", -k)).collect();
    let e =
        IrregularityProfile::parse_csv(&format!("s_m,level_mm\n{rows}"), "bad.csv").unwrap_err();
    // the first rows one by one, then one error counting the rest
    let listed_rows = raildyn::track::irregularity::LISTED_ROWS;
    assert_eq!(e.0.len(), listed_rows + 1);
    assert_eq!(e.0[listed_rows - 1].field, format!("s_m[{listed_rows}]"));
    assert!(
        e.0[listed_rows]
            .reason
            .contains(&format!("and {} more rows", 99_999 - listed_rows)),
        "{}",
        e.0[listed_rows].reason
    );
    // and the message lists a screen of them
    let text = e.to_string();
    let listed = raildyn::error::LISTED_INPUT_ERRORS;
    assert_eq!(text.lines().count(), listed + 1, "{text}");
    assert!(text.contains("s_m[1]") && text.contains(&format!("s_m[{listed}]")));
    assert!(!text.contains(&format!("s_m[{}]", listed + 1)));
    assert!(
        text.ends_with(&format!(
            "and {} more input errors of the same pass",
            listed_rows + 1 - listed
        )),
        "{text}"
    );
}

/// Regression: the synthesis grew with length² (100 km ran for minutes) and a length of
/// f64::MAX made an infinite sample count that passed the bound. Now the sample count,
/// the harmonics and their product are bounded before any work, naming `length`, and a
/// stretch at the bound is synthesised in seconds.
#[test]
fn synthesis_work_is_bounded() {
    for length in [f64::MAX, 1e300, 5e6, 100e3] {
        let t0 = std::time::Instant::now();
        let e = spec(SpectrumLevel::ErriB176Low, 7, length)
            .synthesize("s.toml")
            .unwrap_err()
            .0;
        assert_eq!(e[0].field, "irregularities.synthesis.length", "{e:?}");
        assert!(!e[0].reason.contains("000000000"), "{}", e[0].reason);
        assert!(
            t0.elapsed().as_secs_f64() < 0.5,
            "{length}: {:?}",
            t0.elapsed()
        );
    }
    let mut many = spec(SpectrumLevel::ErriB176Low, 7, 10_000.0);
    many.harmonics = Some(100_000);
    assert!(many.synthesize("s.toml").is_err());
    // the longest default stretch accepted is synthesised within seconds
    let n = raildyn::track::synthesis::MAX_SYNTHESIS_WORK;
    // default step 0.25 m and band 3–150 m: 4 L samples, 0.327 L harmonics
    let longest = (n / (4.0 * 0.327)).sqrt() * 0.99;
    let t0 = std::time::Instant::now();
    SynthesisSpec::new(SpectrumLevel::ErriB176Low, 7, longest)
        .synthesize("s.toml")
        .unwrap();
    eprintln!("{longest:.0} m synthesised in {:?}", t0.elapsed());
    assert!(
        t0.elapsed().as_secs_f64() < 10.0,
        "{longest} m: {:?}",
        t0.elapsed()
    );
}

/// Catches a TOML schema that is not strict: an unknown key in `[irregularity]` is an error.
#[test]
fn synthesis_spec_from_toml() {
    let ok: SynthesisSpec =
        toml::from_str("spectrum = \"erri_b176_high\"\nseed = 5\nlength = 500.0\n").unwrap();
    assert_eq!(ok.spectrum, Some(SpectrumLevel::ErriB176High));
    assert!(toml::from_str::<SynthesisSpec>(
        "spectrum = \"erri_b176_high\"\nseed = 5\nlength = 500.0\nsed = 3\n"
    )
    .is_err());
    assert!(toml::from_str::<SynthesisSpec>(
        "spectrum = \"erri_b176_medium\"\nseed = 5\nlength = 500.0\n"
    )
    .is_err());
}

/// Catches a fade-in that leaves a step at the start or changes the signal after it.
#[test]
fn fade_in_starts_from_zero_and_leaves_the_rest() {
    let plain = spec(SpectrumLevel::ErriB176High, 9, 500.0)
        .synthesize("p")
        .unwrap();
    let faded = SynthesisSpec {
        fade_in: 30.0,
        ..spec(SpectrumLevel::ErriB176High, 9, 500.0)
    }
    .synthesize("f")
    .unwrap();
    for ch in Channel::ALL {
        let (s, a) = plain.samples(ch);
        let b = faded.samples(ch).1;
        assert_eq!(b[0], 0.0);
        for k in 0..s.len() {
            if s[k] >= 30.0 {
                assert_eq!(a[k].to_bits(), b[k].to_bits());
            } else {
                assert!(b[k].abs() <= a[k].abs());
            }
        }
    }
    let mut bad = spec(SpectrumLevel::ErriB176High, 9, 500.0);
    bad.fade_in = -1.0;
    assert_eq!(
        bad.synthesize("b").unwrap_err().0[0].field,
        "irregularities.synthesis.fade_in"
    );
}
