//! Lift-off maps: the heat map of a unilateral sweep with the linear onset
//! contour from the file's onset grid (or the cells' ratio), the lift-off
//! fraction on its whole 0 … 1 scale, and ROP in m/h.

use std::path::{Path, PathBuf};

use bitbounce_store::{write_table_file, AttrValue, Column};

use super::files::root;
use super::{render_both, what};
use crate::source::Source;
use crate::{PlotOptions, SweepStyle, UnitSystem};

const RPM: (f64, f64, usize) = (60.0, 10.0, 12);
const WOB: (f64, f64, usize) = (50e3, 25e3, 10);

/// A made-up linear onset ratio `|ΔWOB|/WOB0`: a resonance at 120 RPM.
fn ratio(rpm: f64, wob: f64) -> f64 {
    150e3 * (1.0 + 2.0 * (-((rpm - 120.0) / 15.0).powi(2)).exp()) / wob
}

/// The sinusoid's lift-off fraction at ratio `r`.
fn fraction(r: f64) -> f64 {
    if r > 1.0 {
        (1.0 / r).acos() / std::f64::consts::PI
    } else {
        0.0
    }
}

fn column(path: &str, units: &str, values: Vec<f64>) -> Column {
    Column { path: path.into(), units: units.into(), values }
}

/// A 12 × 10 RPM × WOB0 map (RPM slowest) as `bitbounce sweep` writes it; the
/// cells' ratio scaled by `scale`; with `refinement`, the onset grid too.
fn map(dir: &Path, name: &str, scale: f64, refinement: Option<usize>) -> PathBuf {
    let cases: Vec<(f64, f64)> = (0..RPM.2)
        .flat_map(|i| (0..WOB.2).map(move |j| (RPM.0 + RPM.1 * i as f64, WOB.0 + WOB.1 * j as f64)))
        .collect();
    let mut columns = vec![
        column("/sweep/parameters/bit.rpm", "rpm", cases.iter().map(|c| c.0).collect()),
        column("/sweep/parameters/bit.wob", "N", cases.iter().map(|c| c.1).collect()),
        column("/sweep/lift_off_fraction", "1", cases.iter().map(|c| fraction(scale * ratio(c.0, c.1))).collect()),
        column("/sweep/rop_mean", "m/s", cases.iter().map(|c| 5e-3 * (1.0 - fraction(ratio(c.0, c.1)))).collect()),
        column("/sweep/analytic/liftoff_onset_ratio", "1", cases.iter().map(|c| scale * ratio(c.0, c.1)).collect()),
    ];
    let shape = format!("{},{}", RPM.2, WOB.2);
    let mut attrs = vec![(
        "/sweep".to_owned(),
        vec![
            ("varied".to_owned(), AttrValue::Str("bit.rpm,bit.wob".into())),
            ("shape".to_owned(), AttrValue::Str(shape)),
        ],
    )];
    if let Some(r) = refinement {
        let cells = |n: usize| (0..=n * r).map(|k| -0.5 + k as f64 / r as f64).collect::<Vec<f64>>();
        let (x, y) = (cells(RPM.2), cells(WOB.2));
        let grid: Vec<f64> = x
            .iter()
            .flat_map(|&p| y.iter().map(move |&q| scale * ratio(RPM.0 + RPM.1 * p, WOB.0 + WOB.1 * q)))
            .collect();
        let fine_shape = format!("{},{}", x.len(), y.len());
        let g = "/sweep/analytic/onset_grid";
        columns.push(column(&format!("{g}/cell_index/bit.rpm"), "1", x));
        columns.push(column(&format!("{g}/cell_index/bit.wob"), "1", y));
        columns.push(column(&format!("{g}/liftoff_onset_ratio"), "1", grid));
        attrs.push((
            g.to_owned(),
            vec![
                ("varied".to_owned(), AttrValue::Str("bit.rpm,bit.wob".into())),
                ("shape".to_owned(), AttrValue::Str(fine_shape)),
                ("level".to_owned(), AttrValue::F64(1.0)),
            ],
        ));
    }
    let config = "title = \"Lift-off map\"\n[bit]\nrpm = 126\nlobes = 3\ncontact = \"unilateral\"\n";
    write_table_file(&dir.join(name), &root(config), &columns, &attrs).expect("lift-off map")
}

/// The contour's points lie on the ratio's level set: from cell
/// coordinates back to RPM and WOB0, `ratio = 1` to the interpolation
/// error of a 4× grid (a few %), in the map's orientation whichever key is
/// on x. A transposed or misplaced grid puts them far off.
#[test]
fn the_onset_contour_follows_ratio_one_in_either_orientation() {
    let dir = tempfile::tempdir().unwrap();
    let path = map(dir.path(), "map.h5", 1.0, Some(4));
    let source = Source::open(&path).unwrap();
    let rows = |values: &[f64]| values.to_vec();
    for rpm_on_x in [true, false] {
        let (rpm, wob) = (("bit.rpm", RPM.2), ("bit.wob", WOB.2));
        let (x, y) = if rpm_on_x { (rpm, wob) } else { (wob, rpm) };
        let overlay = crate::onset::overlay(&source, x, y, &rows).unwrap().expect("an onset overlay");
        assert_eq!(overlay.label, crate::onset::LABEL);
        let points: Vec<(f64, f64)> = overlay.lines.iter().flatten().copied().collect();
        assert!(points.len() > 20, "{} points", points.len());
        for &(cx, cy) in &points {
            let (p, q) = if rpm_on_x { (cx, cy) } else { (cy, cx) };
            let r = ratio(RPM.0 + RPM.1 * p, WOB.0 + WOB.1 * q);
            assert!((r - 1.0).abs() < 0.03, "rpm on x: {rpm_on_x}; ({cx}, {cy}): ratio {r}");
            assert!((-0.5..=RPM.2 as f64 - 0.5).contains(&p) && (-0.5..=WOB.2 as f64 - 0.5).contains(&q));
        }
    }
}

#[test]
fn a_lift_off_map_draws_the_onset_over_a_zero_to_one_scale() {
    let dir = tempfile::tempdir().unwrap();
    let path = map(dir.path(), "map.h5", 1.0, Some(4));
    let (svg, report) = render_both(dir.path(), std::slice::from_ref(&path), "liftoff", &what("lift_off_fraction"));
    assert_eq!(report.what, "lift_off_fraction");
    for label in ["linear onset |ΔWOB|·a0 = WOB0", "fraction of time off bottom", "static WOB (kN)", "\n1\n", "\n0.8\n"]
    {
        assert!(svg.contains(label), "missing {label:?}");
    }
    let with = svg.matches("<polyline").count();
    // The same map without any onset: no contour, no legend.
    let bare = map(dir.path(), "bare.h5", 1.0, None);
    let plain = PlotOptions { style: SweepStyle::HeatMap, ..what("lift_off_fraction") };
    let (fallback, _) = render_both(dir.path(), std::slice::from_ref(&bare), "liftoff-cells", &plain);
    assert!(fallback.contains("linear onset |ΔWOB|·a0 = WOB0"), "the cells' own ratio as a coarse contour");
    assert!(with >= 4, "halo and line of the contour and the legend swatch: {with} polylines");

    // Everywhere below onset: the legend says so, with the range.
    let below = map(dir.path(), "below.h5", 0.05, Some(4));
    let (svg, _) = render_both(dir.path(), &[below], "liftoff-below", &what("liftoff_onset_ratio"));
    assert!(svg.contains("not in the map"), "no contour, said so");
    assert!(svg.contains("linear onset ratio |ΔWOB|·a0/WOB0"));

    // Mean ROP in m/h and ft/h.
    let (svg, _) = render_both(dir.path(), std::slice::from_ref(&path), "liftoff-rop", &what("rop_mean"));
    assert!(svg.contains("mean ROP (m/h)"));
    let field = PlotOptions { units: UnitSystem::Field, ..what("rop_mean") };
    let (svg, _) = render_both(dir.path(), &[path], "liftoff-rop-field", &field);
    assert!(svg.contains("mean ROP (ft/h)") && svg.contains("static WOB (klbf)"));
}
