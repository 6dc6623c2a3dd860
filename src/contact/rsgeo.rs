//! DYTSI's RSGEO contact tables (the Technical University of Denmark's RSGEO program's
//! output, read by DYTSI's `RSGEOTableReader`): import into raildyn's patch table, and
//! export of a raildyn table in the same layout (`docs/contact-tables.md`).
//!
//! **Layout** (from DYTSI's reader and its use in `WheelSetComponent`): one or more
//! blocks, each a line starting with `#`, a header line (column names, quoted,
//! tab-separated), then one row per lateral displacement y of the wheelset (ascending,
//! uniform step, symmetric about 0) of whitespace-separated numbers, for **one wheel**
//! (the left; the right wheel is looked up at −y). Each block is one contact point of
//! that wheel (a second block: a second point). Columns, SI units:
//!
//! | # | DYTSI name | meaning |
//! |---|---|---|
//! | 1 | `RSG_lat` | wheelset lateral displacement y [m] (+ toward this wheel) |
//! | 2 | `RSG_N` | normal force N₀ at the tabulated state [N] (below 1 N: no contact) |
//! | 3 | `RSG_angle` | contact angle δ [rad] (+: the normal leans to the track centre) |
//! | 4, 5 | `RSG_a`, `RSG_b` | Hertz semi-axes at N₀, rolling and lateral [m] |
//! | 6 | `RSG_Kwy` | lateral distance of the contact point from the wheelset centre, along the axle [m] |
//! | 7 | `RSG_Kwz` | rolling radius [m] |
//! | 8–10 | `RSG_C11`, `RSG_C22`, `RSG_C23` | Kalker's coefficients [-] |
//! | 11 | `RSG_Krz` | height of the contact point relative to the top of rail [m] |
//! | 12 | `RSG_qN` | normal approach (penetration) at N₀ [m] |
//! | 13 | `RSG_Kry` | rail-side lateral position (recomputed by DYTSI; not read) |
//!
//! **Import.** DYTSI takes the normal force as N₀·(1 + Δq/q₀)^{3/2} (Δq the approach
//! beyond the tabulated state) and scales both semi-axes by (N/N₀)^{1/3}: a Hertz law
//! through (q₀, N₀). raildyn's patch gets that law exactly, c = N₀/(E*·q₀^{3/2})
//! ([`PatchPoint::hertz_coefficient`]) and gap 0, and the curvature sums whose Hertz
//! ellipse at N₀ has the tabulated semi-axes ([`curvature_sums_for_ellipse`]), so the
//! semi-axes follow (N/N₀)^{1/3}; the Kalker coefficients go to [`PatchPoint::kalker`]
//! (C₃₃, not tabulated, then from the ellipse). RSGEO gives no roll or rise of the rigid
//! wheelset: both follow from the two wheels' contact points (rolling radius, lateral
//! position, contact height) as the pose in which both touch. Patches of one block keep
//! their identity between rows (the rows are interpolated primary with primary, as DYTSI
//! does), so the matching tolerance of the imported table is [`IMPORT_MATCH_TOLERANCE`].

use super::hertz::{curvature_sums_for_ellipse, HertzShape};
use super::kalker::kalker_coefficients;
use super::patch_table::{
    PatchPoint, PatchSet, ProfileContactTable, WheelsetPatches, MAX_NODES, MAX_PATCHES,
};
use super::table_file::ExportError;
use super::tangential::Material;
use crate::error::InputError;

/// Normal force below which DYTSI counts a tabulated point as out of contact [N].
pub const MIN_NORMAL: f64 = 1.0;

/// Columns a row must have (the 13th, the rail-side position, may be left out).
pub const COLUMNS: usize = 13;

/// Matching tolerance of an imported table in `s_wheel` [m]: a block's point is matched
/// with itself in the next row however far it moves (RSGEO's rigid point jumps along the
/// wheel where the profile has a contact jump, over one row).
pub const IMPORT_MATCH_TOLERANCE: f64 = 1.0;

/// Fading limit of an imported table [m] (a second block's point that leaves contact
/// fades out over one row toward this gap).
pub const IMPORT_MAX_GAP: f64 = 1e-3;

/// One block of an RSGEO file: its header and rows.
#[derive(Debug, Clone, PartialEq)]
pub struct RsgeoBlock {
    /// Column names as written (quotes removed).
    pub names: Vec<String>,
    /// Line number of each row (1-based) and its values (13; a missing 13th is 0).
    pub rows: Vec<(usize, [f64; COLUMNS])>,
}

/// A parsed RSGEO file.
#[derive(Debug, Clone, PartialEq)]
pub struct RsgeoFile {
    /// Its blocks (contact points of the wheel).
    pub blocks: Vec<RsgeoBlock>,
}

/// Parse RSGEO text; errors name `source`, the line and the column.
pub fn parse(text: &str, source: &str) -> Result<RsgeoFile, InputError> {
    let err = |line: usize, reason: String| InputError::new(source, format!("line {line}"), reason);
    let mut blocks: Vec<RsgeoBlock> = Vec::new();
    let mut lines = text.lines().enumerate().map(|(k, l)| (k + 1, l)).peekable();
    while let Some((no, l)) = lines.next() {
        if l.trim().is_empty() {
            continue;
        }
        if !l.starts_with('#') {
            return Err(err(
                no,
                "expected `#` (the start of a block) before the header and rows".into(),
            ));
        }
        let Some((hno, h)) = lines.next() else {
            return Err(err(no, "a block without a header line".into()));
        };
        let names: Vec<String> = h
            .split_whitespace()
            .map(|t| t.trim_matches('"').to_string())
            .collect();
        if names.len() < COLUMNS - 1 || names.len() > COLUMNS {
            return Err(err(
                hno,
                format!(
                    "the header has {} columns; an RSGEO table has {} (or {} without the rail-side position)",
                    names.len(),
                    COLUMNS,
                    COLUMNS - 1
                ),
            ));
        }
        let mut rows = Vec::new();
        while let Some((rno, r)) = lines.peek().copied() {
            if r.starts_with('#') {
                break;
            }
            lines.next();
            if r.trim().is_empty() {
                continue;
            }
            let mut v = [0.0; COLUMNS];
            let mut k = 0;
            for t in r.split_whitespace() {
                if k == names.len() {
                    return Err(err(
                        rno,
                        format!("more than the header's {} values", names.len()),
                    ));
                }
                v[k] = t
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        InputError::new(
                            source,
                            format!("line {rno}, column {} ({})", k + 1, names[k]),
                            format!("not a finite number: `{t}`"),
                        )
                    })?;
                k += 1;
            }
            if k != names.len() {
                return Err(err(
                    rno,
                    format!("{k} values, the header has {}", names.len()),
                ));
            }
            rows.push((rno, v));
            if rows.len() > MAX_NODES {
                return Err(err(rno, format!("more than {MAX_NODES} rows in a block")));
            }
        }
        if rows.is_empty() {
            return Err(err(hno, "a block without rows".into()));
        }
        blocks.push(RsgeoBlock { names, rows });
        if blocks.len() > MAX_PATCHES {
            return Err(err(
                no,
                format!("more than {MAX_PATCHES} blocks (contact points per wheel)"),
            ));
        }
    }
    if blocks.is_empty() {
        return Err(InputError::new(
            source,
            "",
            "no RSGEO block (a line starting with `#`)",
        ));
    }
    Ok(RsgeoFile { blocks })
}

/// The rigid pose in which a wheelset touches with its left point (lateral `l_left` from
/// the centre, rolling radius `r_left`, height `z_left` above the top of rail) and its
/// right point (lateral `l_right` > 0 to the right, `r_right`, `z_right`): (roll, centre
/// height). With the point at centre + axle·lateral + down·r and roll φ (positive lifts
/// the left wheel), z = z_c ± l·sin φ − r·cos φ on either side.
fn rigid_pose(
    l_left: f64,
    r_left: f64,
    z_left: f64,
    l_right: f64,
    r_right: f64,
    z_right: f64,
) -> (f64, f64) {
    // A sin φ − B cos φ = D
    let (a, b, d) = (l_left + l_right, r_left - r_right, z_left - z_right);
    let norm = a.hypot(b);
    let phi = b.atan2(a) + (d / norm).clamp(-1.0, 1.0).asin();
    let zc = z_left - l_left * phi.sin() + r_left * phi.cos();
    (phi, zc)
}

/// The imported table: `material` is the element's (the normal law is the table's at
/// any material: c = N₀/(E*·q₀^{3/2}); the ellipse's curvature sums are those of the
/// tabulated semi-axes at this material's E*). Refuses rows that are not uniform and
/// symmetric about y = 0, blocks on different grids, and a first block out of contact
/// where the pose needs it.
pub fn import(
    file: &RsgeoFile,
    material: &Material,
    source: &str,
) -> Result<ProfileContactTable, InputError> {
    let err = |line: usize, reason: String| InputError::new(source, format!("line {line}"), reason);
    let first = &file.blocks[0];
    let n = first.rows.len();
    if n < 3 || n % 2 == 0 {
        return Err(err(
            first.rows[0].0,
            format!("{n} rows: a table symmetric about y = 0 has an odd number of at least 3"),
        ));
    }
    let step = (first.rows[n - 1].1[0] - first.rows[0].1[0]) / (n - 1) as f64;
    if step.is_nan() || step <= 0.0 {
        return Err(err(
            first.rows[0].0,
            "y must increase from row to row".into(),
        ));
    }
    for b in &file.blocks {
        if b.rows.len() != n {
            return Err(err(
                b.rows[0].0,
                format!("{} rows, the first block has {n}", b.rows.len()),
            ));
        }
        for (i, (no, v)) in b.rows.iter().enumerate() {
            let want = (i as f64 - (n / 2) as f64) * step;
            if (v[0] - want).abs() > 1e-6 * step {
                return Err(InputError::new(
                    source,
                    format!("line {no}, column 1"),
                    format!(
                        "the rows must be uniform in y and symmetric about 0 (step {:.6e} m): expected {want:.6e}, got {:.6e}",
                        step, v[0]
                    ),
                ));
            }
        }
    }
    let e_star = material.contact_modulus();
    // a patch from a row, on the side `sign` (+1 left, −1 right); None out of contact
    let patch =
        |no: usize, v: &[f64; COLUMNS], sign: f64| -> Result<Option<PatchPoint>, InputError> {
            let (n0, delta, a, b, lat, r) = (v[1], v[2], v[3], v[4], v[5], v[6]);
            let (c11, c22, c23, krz, q0) = (v[7], v[8], v[9], v[10], v[11]);
            if n0 <= MIN_NORMAL {
                return Ok(None);
            }
            let bad = |what: &str| err(no, format!("in contact (N = {n0} N) but {what}"));
            if q0.is_nan() || q0 <= 0.0 {
                return Err(bad("the penetration is not positive"));
            }
            if !(r > 0.0 && lat > 0.0) {
                return Err(bad(
                    "the rolling radius or the lateral position is not positive",
                ));
            }
            let (a_sum, b_sum) = curvature_sums_for_ellipse(a, b, n0, material)
                .map_err(|_| bad("the semi-axes are not positive"))?;
            Ok(Some(PatchPoint {
                lateral: sign * lat,
                height: krz,
                lead: 0.0,
                rolling_radius: r,
                contact_angle: delta,
                gap: 0.0,
                a_sum,
                b_sum,
                s_wheel: 0.0,
                hertz_coefficient: n0 / (e_star * q0 * q0.sqrt()),
                kalker: [c11, c22, c23, 0.0],
            }))
        };
    // the wheel's tape-circle reference: the first block's centred lateral position
    let lat0 = first.rows[n / 2].1[5];
    let mut entries = Vec::with_capacity(n);
    for i in 0..n {
        let mut sets = [PatchSet::default(), PatchSet::default()];
        for (side, (row, sign)) in [(i, 1.0), (n - 1 - i, -1.0)].into_iter().enumerate() {
            for b in &file.blocks {
                let (no, v) = &b.rows[row];
                if let Some(mut p) = patch(*no, v, sign)? {
                    // position on the wheel from the tape circle toward the field side
                    p.s_wheel = v[5] - lat0;
                    let set = &mut sets[side];
                    set.patches[set.count] = p;
                    set.count += 1;
                }
            }
            let set = &mut sets[side];
            set.patches[..set.count].sort_unstable_by(|x, y| x.s_wheel.total_cmp(&y.s_wheel));
        }
        let (l, r) = (&first.rows[i], &first.rows[n - 1 - i]);
        for (set, row) in [(&sets[0], l), (&sets[1], r)] {
            if set.count == 0 || row.1[1] <= MIN_NORMAL {
                return Err(err(
                    row.0,
                    "the first block is out of contact here (N below 1 N): the rigid pose of the wheelset needs its point".into(),
                ));
            }
        }
        let (lv, rv) = (&l.1, &r.1);
        let (roll, zc) = rigid_pose(lv[5], lv[6], lv[10], rv[5], rv[6], rv[10]);
        // RSGEO's lateral position is along the rolled axle; a patch's is in track axes:
        // the point at centre + axle·l + down·r lies l·cos φ + r·sin φ from the centre
        let (sin, cos) = roll.sin_cos();
        for set in &mut sets {
            for q in set.patches[..set.count].iter_mut() {
                q.lateral = q.lateral * cos + q.rolling_radius * sin;
            }
        }
        entries.push((roll, zc, sets));
    }
    let centre_height = entries[n / 2].1;
    let entries: Vec<WheelsetPatches> = entries
        .into_iter()
        .enumerate()
        .map(|(i, (roll, zc, [left, right]))| WheelsetPatches {
            y: (i as f64 - (n / 2) as f64) * step,
            yaw: 0.0,
            rise: zc - centre_height,
            roll,
            left,
            right,
        })
        .collect();
    ProfileContactTable::from_nodes(
        source,
        step,
        entries,
        centre_height,
        IMPORT_MAX_GAP,
        IMPORT_MATCH_TOLERANCE,
    )
}

/// The header names of an exported table (DYTSI's column names, `RSG_…`).
pub const NAMES: [&str; COLUMNS] = [
    "RSG_lat",
    "RSG_N",
    "RSG_angle",
    "RSG_a",
    "RSG_b",
    "RSG_Kwy",
    "RSG_Kwz",
    "RSG_C11",
    "RSG_C22",
    "RSG_C23",
    "RSG_Krz",
    "RSG_qN",
    "RSG_Kry",
];

/// A raildyn table in RSGEO layout: one block, the left wheel's rigid primary patch (the
/// one of smallest gap) at every node, with N₀ = `load` [N], the Hertz semi-axes and the
/// approach of raildyn's normal law at N₀ (q₀ = (N₀/(E*·c))^{2/3}), Kalker's coefficients
/// of that ellipse at `material`'s ν, and the rail-side position 0 (DYTSI recomputes it).
/// RSGEO is single-point: a second patch of raildyn's table is not written. Refuses a
/// table in yaw, a node without a left patch and a load that is not positive. `comment`
/// follows the block's `#` on its line (line breaks become spaces).
pub fn export(
    table: &ProfileContactTable,
    load: f64,
    material: &Material,
    comment: &str,
) -> Result<String, ExportError> {
    if table.shape().1 != 1 {
        return Err(ExportError::InYaw {
            yaw_rows: table.shape().1,
        });
    }
    if !(load > 0.0 && load.is_finite()) {
        return Err(ExportError::BadLoad(load));
    }
    let e_star = material.contact_modulus();
    let comment: String = comment
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .collect();
    let mut out = format!("# {comment}\n");
    out += &NAMES
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join("\t");
    out += "\n";
    for e in table.entries() {
        let p = e.left.primary().ok_or(ExportError::NoLeftContact(e.y))?;
        let shape = HertzShape::new(
            p.a_sum.max(super::patch_table::MIN_CURVATURE_SUM),
            p.b_sum.max(super::patch_table::MIN_CURVATURE_SUM),
        )?;
        let h = shape.contact(load, material);
        let k = kalker_coefficients(h.a, h.b, material.poisson_ratio);
        let q0 = if p.hertz_coefficient > 0.0 {
            (load / (e_star * p.hertz_coefficient)).powf(2.0 / 3.0)
        } else {
            h.approach
        };
        // along the rolled axle (RSGEO's), from the track-axes position (the patch's)
        let (sin, cos) = e.roll.sin_cos();
        let along_axle = (p.lateral - p.rolling_radius * sin) / cos;
        let v = [
            e.y,
            load,
            p.contact_angle,
            h.a,
            h.b,
            along_axle,
            p.rolling_radius,
            k.c11,
            k.c22,
            k.c23,
            p.height,
            q0,
            0.0,
        ];
        out += &v
            .iter()
            .map(|x| format!("{x:.10e}"))
            .collect::<Vec<_>>()
            .join(" ");
        out += "\n";
    }
    out += "\n";
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a sign slip in the rigid pose: a cone of conicity λ on level rails gives
    /// roll and rise of the textbook wheelset (rise 0 to first order, roll from Δr).
    #[test]
    fn rigid_pose_of_a_cone() {
        let (b, r0, lambda) = (0.75, 0.46, 0.1);
        for y in [-5e-3, 0.0, 2e-3] {
            let (rl, rr) = (r0 + lambda * y, r0 - lambda * y);
            let (roll, zc) = rigid_pose(b, rl, 0.0, b, rr, 0.0);
            // both points on the rails
            assert!((zc + b * roll.sin() - rl * roll.cos()).abs() < 1e-15);
            assert!((zc - b * roll.sin() - rr * roll.cos()).abs() < 1e-15);
            assert!((roll - lambda * y / b).abs() < 1e-6, "{roll}");
            assert!(roll * y >= 0.0);
        }
    }
}
