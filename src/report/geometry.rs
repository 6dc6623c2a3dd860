//! Charts of the wheel–rail contact geometry an engineer looks for: contact points on the
//! profiles (equal axis scales), rolling radii and their difference against y, contact
//! angles against y. Used by `raildyn conicity --out` and the report. Reads results only.

use crate::Result;

use super::document::{Artifact, Section};
use super::plot::{Chart, Series};
use crate::contact::geometry::{Side, WheelRailPair};
use crate::contact::geometry_table::ContactGeometryTable;

/// The SVG charts of a geometry table, file names prefixed by `prefix`, with captions.
pub fn geometry_charts(
    prefix: &str,
    pair: &WheelRailPair,
    table: &ContactGeometryTable,
) -> Result<Vec<(Artifact, String)>> {
    let e = table.entries();
    let names = format!(
        "{} on {}",
        pair.wheel(Side::Left).name(),
        pair.rail(Side::Left).surface.name()
    );
    let mut out = Vec::new();
    let dr = Chart::new(
        format!("Rolling-radius difference, {names}"),
        "lateral displacement y [mm]",
        "Δr = r_left − r_right [mm]",
    )
    .with(Series::line(
        "Δr(y)",
        e.iter().map(|c| (c.y * 1e3, c.delta_r() * 1e3)).collect(),
    ));
    out.push((
        Artifact::text(format!("{prefix}delta_r.svg"), dr.to_svg()?),
        "Rolling-radius difference Δr against the lateral displacement y".to_owned(),
    ));
    let r0 = [
        pair.setup().wheel_radius_left,
        pair.setup().wheel_radius_right,
    ];
    let radii = Chart::new(
        format!("Rolling radii, {names}"),
        "lateral displacement y [mm]",
        "rolling radius − nominal r₀ [mm]",
    )
    .with(Series::line(
        "left wheel",
        e.iter()
            .map(|c| (c.y * 1e3, (c.left.primary.rolling_radius - r0[0]) * 1e3))
            .collect(),
    ))
    .with(Series::line(
        "right wheel",
        e.iter()
            .map(|c| (c.y * 1e3, (c.right.primary.rolling_radius - r0[1]) * 1e3))
            .collect(),
    ));
    out.push((
        Artifact::text(format!("{prefix}rolling_radius.svg"), radii.to_svg()?),
        "Rolling radius of each wheel (minus the nominal radius) against y".to_owned(),
    ));
    let angle = Chart::new(
        format!("Contact angle, {names}"),
        "lateral displacement y [mm]",
        "contact angle γ [deg]",
    )
    .with(Series::line(
        "left wheel",
        e.iter()
            .map(|c| (c.y * 1e3, c.left.primary.contact_angle.to_degrees()))
            .collect(),
    ))
    .with(Series::line(
        "right wheel",
        e.iter()
            .map(|c| (c.y * 1e3, c.right.primary.contact_angle.to_degrees()))
            .collect(),
    ));
    out.push((
        Artifact::text(format!("{prefix}contact_angle.svg"), angle.to_svg()?),
        "Contact angle of each wheel's primary contact against y".to_owned(),
    ));
    out.push((
        Artifact::text(
            format!("{prefix}contact_points.svg"),
            contact_points(pair, table)?.to_svg()?,
        ),
        "Contact points on the left wheel (drawn 5 mm above) and rail for y every 1 mm, equal axis scales".to_owned(),
    ));
    Ok(out)
}

/// Left wheel (centred, drawn 5 mm above its rail) and rail in the track frame, with the
/// contact points for y every 1 mm; equal axis scales.
fn contact_points(pair: &WheelRailPair, table: &ContactGeometryTable) -> Result<Chart> {
    let lift = 5.0;
    let d = pair.tape_circle_offset(Side::Left);
    let wheel = pair.wheel(Side::Left);
    let rail = &pair.rail(Side::Left).surface;
    let (u0, u1) = rail.s_range();
    let wheel_pts: Vec<(f64, f64)> = wheel
        .points(20)
        .into_iter()
        .map(|(s, f)| ((d + s) * 1e3, -f * 1e3 + lift))
        .filter(|p| p.0 > u0 * 1e3 - 15.0 && p.0 < u1 * 1e3 + 15.0)
        .collect();
    let rail_pts: Vec<(f64, f64)> = rail
        .points(20)
        .into_iter()
        .map(|(u, z)| (u * 1e3, z * 1e3))
        .collect();
    let mut on_wheel = Vec::new();
    let mut on_rail = Vec::new();
    let step = (1e-3 / table.step()).round().max(1.0) as usize;
    for c in table.entries().iter().step_by(step) {
        let p = &c.left.primary;
        if let Some(w) = wheel.eval(p.s_wheel) {
            on_wheel.push(((d + p.s_wheel) * 1e3, -w.z * 1e3 + lift));
        }
        if let Some(r) = rail.eval(p.y) {
            on_rail.push((p.y * 1e3, r.z * 1e3));
        }
    }
    let mut chart = Chart::new(
        "Contact points, left wheel (drawn 5 mm above) and rail, y every 1 mm",
        "lateral position from track centre [mm]",
        "height [mm]",
    )
    .with(Series::line(wheel.name(), wheel_pts))
    .with(Series::line(rail.name(), rail_pts))
    .with(Series::points("contact on wheel", on_wheel))
    .with(Series::points("contact on rail", on_rail));
    chart.equal_aspect = true;
    Ok(chart)
}

/// Report section with the geometry charts of `pair`.
pub fn geometry_section(pair: &WheelRailPair, table: &ContactGeometryTable) -> Result<Section> {
    let mut s = Section {
        id: "contact-geometry".into(),
        title: "Wheel–rail contact geometry".into(),
        ..Default::default()
    };
    s.paragraph(&format!(
        "Computed by raildyn: contact geometry table of {} wheels on {} rails (rigid wheelset with roll, y every {:.2} mm), the same set-up as the conicity study above.",
        pair.wheel(Side::Left).name(),
        pair.rail(Side::Left).surface.name(),
        table.step() * 1e3
    ));
    for (a, cap) in geometry_charts("contact_geometry_", pair, table)? {
        s.figure(a, &cap);
    }
    Ok(s)
}
