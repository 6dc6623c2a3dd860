//! raildyn's own contact-table file: a [`ProfileContactTable`] (the profile level's
//! patches over the wheelset lateral displacement y) as versioned CSV text, written by
//! `raildyn contact-table` and read by the contact element (`[contact] table = "file"`).
//! Format `raildyn contact table v1` (`docs/contact-tables.md`):
//!
//! ```text
//! # raildyn contact table v1
//! # description = S1002 on UIC60 1:40, gauge 1435 mm
//! # y_step_m = 5e-5
//! # rows = 601
//! # centre_height_m = 4.6e-1
//! # max_gap_m = 1e-3
//! # match_tolerance_m = 2.4e-3
//! y_m,rise_m,roll_rad,left_patches,right_patches,left1_lateral_m,…
//! -1.5e-2,…
//! ```
//!
//! One row per node y = (i − rows/2)·y_step; per wheel (left, right) up to two patches of
//! [`PATCH_COLUMNS`] each (empty fields for an unused slot). Every number is written in
//! the shortest form that reads back to the same bits, so a table written and read back
//! gives bit-identical runs.

use super::patch_table::{PatchPoint, PatchSet, ProfileContactTable, WheelsetPatches, MAX_PATCHES};
use crate::error::InputError;

/// First line of a version-1 file.
pub const MAGIC: &str = "# raildyn contact table v1";

/// The per-patch columns, in order (prefixed `left1_`, `left2_`, `right1_`, `right2_`):
/// the fields of [`PatchPoint`] with their units.
pub const PATCH_COLUMNS: [&str; 14] = [
    "lateral_m",
    "height_m",
    "lead_m",
    "rolling_radius_m",
    "contact_angle_rad",
    "gap_m",
    "a_sum_per_m",
    "b_sum_per_m",
    "s_wheel_m",
    "hertz_coefficient_per_sqrt_m",
    "c11",
    "c22",
    "c23",
    "c33",
];

/// The metadata keys of version 1 (all required).
const KEYS: [&str; 6] = [
    "description",
    "y_step_m",
    "rows",
    "centre_height_m",
    "max_gap_m",
    "match_tolerance_m",
];

/// The column header of version 1.
pub fn header() -> String {
    let mut c: Vec<String> = ["y_m", "rise_m", "roll_rad", "left_patches", "right_patches"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for side in ["left", "right"] {
        for k in 1..=MAX_PATCHES {
            c.extend(PATCH_COLUMNS.iter().map(|n| format!("{side}{k}_{n}")));
        }
    }
    c.join(",")
}

/// Shortest text that reads back to the same bits.
fn num(v: f64) -> String {
    format!("{v:e}")
}

fn patch_values(p: &PatchPoint) -> [f64; 14] {
    [
        p.lateral,
        p.height,
        p.lead,
        p.rolling_radius,
        p.contact_angle,
        p.gap,
        p.a_sum,
        p.b_sum,
        p.s_wheel,
        p.hertz_coefficient,
        p.kalker[0],
        p.kalker[1],
        p.kalker[2],
        p.kalker[3],
    ]
}

/// Why a contact table cannot be written as a file (raildyn's format or RSGEO).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// The table has yaw rows; a table file holds a table in y only.
    #[error("the table has {yaw_rows} yaw rows: a contact-table file holds a table in y only (table_yaw_range = 0)")]
    InYaw {
        /// Number of yaw rows of the table.
        yaw_rows: usize,
    },
    /// The reference load of an RSGEO export is not positive [N].
    #[error("the reference load must be positive, got {0}")]
    BadLoad(f64),
    /// A node without a contact on the left wheel (RSGEO is single-point, left wheel).
    #[error("no left contact at y = {0:e} m")]
    NoLeftContact(f64),
    /// No Hertz ellipse for the contact's curvatures.
    #[error(transparent)]
    Hertz(#[from] super::hertz::HertzError),
}

/// The table as version-1 text; `description` is one line of free text (line breaks
/// become spaces). Refuses a table in yaw (only the ψ = 0 row would be written).
pub fn write(table: &ProfileContactTable, description: &str) -> Result<String, ExportError> {
    let (n, n_yaw) = table.shape();
    if n_yaw != 1 {
        return Err(ExportError::InYaw { yaw_rows: n_yaw });
    }
    let description: String = description
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .collect();
    let mut out = String::new();
    out += MAGIC;
    out += "\n";
    for (k, v) in [
        ("description", description),
        ("y_step_m", num(table.step())),
        ("rows", n.to_string()),
        ("centre_height_m", num(table.centre_height())),
        ("max_gap_m", num(table.max_gap())),
        ("match_tolerance_m", num(table.match_tolerance())),
    ] {
        out += &format!("# {k} = {v}\n");
    }
    out += &header();
    out += "\n";
    for e in table.entries() {
        let mut f = vec![
            num(e.y),
            num(e.rise),
            num(e.roll),
            e.left.count.to_string(),
            e.right.count.to_string(),
        ];
        for set in [&e.left, &e.right] {
            for k in 0..MAX_PATCHES {
                if k < set.count {
                    f.extend(patch_values(&set.patches[k]).iter().map(|v| num(*v)));
                } else {
                    f.extend(std::iter::repeat_n(String::new(), PATCH_COLUMNS.len()));
                }
            }
        }
        out += &f.join(",");
        out += "\n";
    }
    Ok(out)
}

/// Whether `text` is a raildyn contact table (of any version).
pub fn is_table_file(text: &str) -> bool {
    text.starts_with("# raildyn contact table")
}

/// Read a version-1 table from `text` (`source` names the file in errors, with the line
/// and the column at fault).
pub fn read(text: &str, source: &str) -> Result<ProfileContactTable, InputError> {
    let err = |line: usize, what: &str, reason: String| {
        InputError::new(source, format!("line {line}{what}"), reason)
    };
    let mut lines = text.lines().enumerate().map(|(k, l)| (k + 1, l));
    match lines.next() {
        Some((_, l)) if l.trim_end() == MAGIC => {}
        Some((_, l)) if is_table_file(l) => {
            return Err(err(
                1,
                "",
                format!(
                    "unsupported version `{}`: this raildyn reads `{MAGIC}`",
                    l.trim_end()
                ),
            ))
        }
        _ => {
            return Err(err(
                1,
                "",
                format!("not a raildyn contact table: the first line must be `{MAGIC}`"),
            ))
        }
    }
    let mut meta: Vec<(String, String, usize)> = Vec::new();
    let mut header_line = None;
    for (no, l) in lines.by_ref() {
        if let Some(rest) = l.strip_prefix('#') {
            let Some((k, v)) = rest.split_once('=') else {
                continue; // a comment
            };
            let k = k.trim();
            if !KEYS.contains(&k) {
                return Err(err(
                    no,
                    "",
                    format!("unknown key `{k}` (known: {})", KEYS.join(", ")),
                ));
            }
            meta.push((k.to_string(), v.trim().to_string(), no));
        } else {
            header_line = Some((no, l));
            break;
        }
    }
    let get = |k: &str| meta.iter().find(|m| m.0 == k);
    let number = |k: &str| -> Result<f64, InputError> {
        let (_, v, no) = get(k).ok_or_else(|| err(1, "", format!("missing `# {k} = …`")))?;
        v.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                err(
                    *no,
                    &format!(", {k}"),
                    format!("not a finite number: `{v}`"),
                )
            })
    };
    let description = get("description").map(|m| m.1.clone());
    if description.is_none() {
        return Err(err(1, "", "missing `# description = …`".into()));
    }
    let step = number("y_step_m")?;
    let rows = number("rows")?;
    let centre_height = number("centre_height_m")?;
    let max_gap = number("max_gap_m")?;
    let tol = number("match_tolerance_m")?;
    let Some((hno, h)) = header_line else {
        return Err(err(1, "", "no column header".into()));
    };
    let expected = header();
    if h.trim_end() != expected {
        return Err(err(
            hno,
            "",
            "the column header is not version 1's (`y_m,rise_m,roll_rad,left_patches,…`)".into(),
        ));
    }
    let names: Vec<&str> = expected.split(',').collect();
    let mut entries = Vec::new();
    for (no, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split(',').collect();
        if f.len() != names.len() {
            return Err(err(
                no,
                "",
                format!("{} fields, the header has {}", f.len(), names.len()),
            ));
        }
        let value = |c: usize| -> Result<f64, InputError> {
            f[c].trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    err(
                        no,
                        &format!(", column {}", names[c]),
                        format!("not a finite number: `{}`", f[c]),
                    )
                })
        };
        let count = |c: usize| -> Result<usize, InputError> {
            match f[c].trim().parse::<usize>() {
                Ok(k) if k <= MAX_PATCHES => Ok(k),
                _ => Err(err(
                    no,
                    &format!(", column {}", names[c]),
                    format!("a patch count 0 … {MAX_PATCHES}, got `{}`", f[c]),
                )),
            }
        };
        let mut e = WheelsetPatches {
            y: value(0)?,
            yaw: 0.0,
            rise: value(1)?,
            roll: value(2)?,
            left: PatchSet::default(),
            right: PatchSet::default(),
        };
        let counts = [count(3)?, count(4)?];
        for (side, set) in [&mut e.left, &mut e.right].into_iter().enumerate() {
            set.count = counts[side];
            for k in 0..set.count {
                let c0 = 5 + (side * MAX_PATCHES + k) * PATCH_COLUMNS.len();
                let mut v = [0.0; 14];
                for (j, slot) in v.iter_mut().enumerate() {
                    *slot = value(c0 + j)?;
                }
                set.patches[k] = PatchPoint {
                    lateral: v[0],
                    height: v[1],
                    lead: v[2],
                    rolling_radius: v[3],
                    contact_angle: v[4],
                    gap: v[5],
                    a_sum: v[6],
                    b_sum: v[7],
                    s_wheel: v[8],
                    hertz_coefficient: v[9],
                    kalker: [v[10], v[11], v[12], v[13]],
                };
            }
            if set.count == 2 && set.patches[1].s_wheel < set.patches[0].s_wheel {
                return Err(err(
                    no,
                    "",
                    "the two patches of a wheel must be in increasing s_wheel".into(),
                ));
            }
        }
        let i = entries.len();
        let want = (i as f64 - (rows / 2.0).floor()) * step;
        if (e.y - want).abs() > 1e-9 * step {
            return Err(err(
                no,
                ", column y_m",
                format!(
                    "row {i} must be at y = {want:e} m (rows {rows}, y_step_m {step:e}), got {:e}",
                    e.y
                ),
            ));
        }
        entries.push(e);
    }
    if entries.len() as f64 != rows {
        return Err(err(
            1,
            "",
            format!("`rows = {rows}` but the file has {} rows", entries.len()),
        ));
    }
    ProfileContactTable::from_nodes(source, step, entries, centre_height, max_gap, tol)
}
