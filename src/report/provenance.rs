//! Where a report comes from: the raildyn version and git commit, the date, the command
//! line, the solver settings and every input file used (attached to the report), and the
//! origin of an included stability result.

pub use crate::output::{command_line, iso8601, Provenance};

use super::document::{Artifact, Section, Table};

/// The provenance section: this run, the solver settings (`solvers`: one row per study),
/// the origin of the stability result, and the input files (attached).
pub fn section(
    p: &Provenance,
    solvers: &Table,
    stability: &str,
    inputs: Vec<(&str, Vec<Artifact>)>,
) -> Section {
    let mut s = Section::new("provenance", "Provenance");
    let mut t = Table::new(&["item", "value"]);
    t.row(vec!["raildyn version".into(), p.version.clone()]);
    t.row(vec![
        "git commit".into(),
        p.commit
            .clone()
            .unwrap_or_else(|| "not recorded (not built from a git checkout)".into()),
    ]);
    t.row(vec!["date (UTC)".into(), p.date_utc.clone()]);
    t.row(vec![
        "command".into(),
        format!("`{}`", p.command.replace('`', "'")),
    ]);
    t.row(vec!["stability study".into(), stability.to_string()]);
    s.table(&t);
    s.heading("Integrator settings");
    s.table(solvers);
    s.paragraph("Every vehicle, study, scenario and track file the results were computed from is attached here as the embedded copy the binary carries; each number in them carries its source or reasoning as a comment. The contact section uses the built-in S1002 and 60E1 profiles and the embedded EN 15302 reference data. Decisions on the seed's typos and missing data: docs/decisions.md in the repository.");
    for (label, files) in inputs {
        s.files(label, files);
    }
    s
}
