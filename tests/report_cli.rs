//! `raildyn report --quick` end to end (every section but the stability study, about 30 s
//! on 2 cores): it succeeds, writes its index and README, has every section once and in
//! the documented order (four of them are computed two per core), reports each of its
//! stages done once, and names the skipped study in its provenance.

#[path = "common/cli.rs"]
mod cli;
use cli::{raildyn, stderr, temp_dir};

/// The report's sections in their documented order (`src/cli/report.rs`).
const SECTIONS: [&str; 15] = [
    "axlebox-tare",
    "axlebox-laden",
    "slant-tare",
    "slant-laden",
    "contact",
    "contact-geometry",
    "creep",
    "irregularities",
    "stability",
    "curving",
    "flexible-frame",
    "twist-derailment",
    "appendix-friction-tare",
    "appendix-friction-laden",
    "provenance",
];

#[test]
fn quick_report_has_every_section_in_order() {
    let d = temp_dir("report-quick");
    let out = d.join("r");
    let o = raildyn()
        .args(["report", "--quick", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let ids: Vec<&str> = html
        .split("<section id=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert_eq!(ids, SECTIONS);
    assert!(html.contains("skipped (--quick)"));
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("Provenance"));
    // 12 computed stages and the writing, each started and done once
    let done = err.lines().filter(|l| l.contains(": done in ")).count();
    let started = err.lines().filter(|l| l.ends_with(" …")).count();
    assert_eq!((started, done), (13, 13), "{err}");
    std::fs::remove_dir_all(&d).ok();
}
