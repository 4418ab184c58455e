//! Pipe by OD/ID and weight, each against hand arithmetic; every bad
//! combination named by its key.

use crate::units::{FOOT, INCH, POUND_MASS};
use crate::{load_str, ConfigError, Section};
use std::f64::consts::FRAC_PI_4;

/// One section described by `pipe` (TOML lines), 490 lb/ft³ steel.
fn section(pipe: &str) -> Result<Section, ConfigError> {
    let text = format!(
        "[string]\nyoungs_modulus = \"30e6 psi\"\ndensity = \"490 lb/ft^3\"\n[[string.sections]]\nlength = \"10000 ft\"\n{pipe}\n\
         [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\n[bit]\nrpm = \"120 rpm\"\namplitude = \"1 mm\"\nwob = \"30000 lb\"\n\
         [simulation]\nduration = \"1 s\"\n"
    );
    load_str(&text, "pipe.toml", &[]).map(|loaded| loaded.model.sections[0].clone())
}

fn message(pipe: &str) -> String {
    section(pipe).unwrap_err().to_string()
}

/// Rounding of a few products: 1e-14 relative.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14 * b.abs()
}

#[test]
fn the_body_area_follows_from_od_and_id() {
    let s = section("outer_diameter = \"5 in\"\ninner_diameter = \"4.276 in\"").unwrap();
    // π/4 (5² − 4.276²) in² = π/4 · 6.715824 in² = 5.2746 in².
    let area = FRAC_PI_4 * (25.0 - 4.276 * 4.276) * INCH * INCH;
    assert!(close(s.area, area), "{} vs {area}", s.area);
    assert!((s.area / (INCH * INCH) - 5.2746).abs() < 1e-4);
    assert_eq!((s.outer_diameter, s.inner_diameter), (Some(5.0 * INCH), Some(4.276 * INCH)));
    // No weight: m′ = ρA and a = √(E/ρ).
    assert!(close(s.mass_per_length(), s.density * s.area));
    assert!(close(s.wave_speed(), (s.youngs_modulus / s.density).sqrt()));
}

#[test]
fn the_mass_per_length_follows_the_weight_and_the_stiffness_the_body() {
    for key in ["nominal_weight", "adjusted_weight"] {
        let s = section(&format!(
            "outer_diameter = \"5 in\"\ninner_diameter = \"4.276 in\"\n{key} = \"19.5 lb/ft\"\ntool_joint_od = \"6.625 in\""
        ))
        .unwrap();
        let m = 19.5 * POUND_MASS / FOOT;
        assert!(close(s.mass_per_length(), m), "{key}: {} vs {m}", s.mass_per_length());
        let ea = s.youngs_modulus * FRAC_PI_4 * (25.0 - 4.276 * 4.276) * INCH * INCH;
        assert!(close(s.axial_stiffness(), ea));
        assert!(close(s.wave_speed(), (ea / m).sqrt()));
        assert!(close(s.impedance(), (ea * m).sqrt()));
        assert!(close(s.mass(), m * 10_000.0 * FOOT));
        assert_eq!(s.contact_radius(), 6.625 * INCH / 2.0);
    }
}

/// NC50 tool joints on 5 in pipe: 6.625 in × 3.25 in, 1.5 ft long on a
/// 31 ft joint. m′ = ρ (A_b (31 − 1.5) + A_tj 1.5)/31, by hand in inches.
#[test]
fn tool_joints_by_geometry_add_their_steel() {
    let s = section(
        "outer_diameter = \"5 in\"\ninner_diameter = \"4.276 in\"\ntool_joint_od = \"6.625 in\"\n\
         tool_joint_id = \"3.25 in\"\ntool_joint_length = \"1.5 ft\"\njoint_length = \"31 ft\"",
    )
    .unwrap();
    let body_in2 = FRAC_PI_4 * (25.0 - 4.276 * 4.276);
    let joint_in2 = FRAC_PI_4 * (6.625 * 6.625 - 3.25 * 3.25);
    let lb_per_ft = 490.0 / 144.0 * (body_in2 * 29.5 + joint_in2 * 1.5) / 31.0;
    let expected = lb_per_ft * POUND_MASS / FOOT;
    assert!(close(s.mass_per_length(), expected), "{} vs {expected}", s.mass_per_length());
    // (5.2746 · 29.5 + 26.1753 · 1.5)/31 in² · 490/144 lb/(ft·in²) = 21.39
    // lb/ft: above the body's 17.95, below a catalogue adjusted weight
    // (≈ 22.6 lb/ft for NC50, which has the upsets too).
    assert!((lb_per_ft - 21.39).abs() < 0.01, "{lb_per_ft}");
}

#[test]
fn every_bad_pipe_names_its_key() {
    for (pipe, needles) in [
        ("outer_diameter = \"5 in\"", &["missing key `string.sections.0.inner_diameter`"][..]),
        ("", &["missing key `string.sections.0.area`", "outer_diameter"][..]),
        (
            "outer_diameter = \"5 in\"\ninner_diameter = \"5 in\"",
            &["`string.sections.0.inner_diameter`", "smaller"][..],
        ),
        ("area = \"5 in^2\"\ninner_diameter = \"4 in\"", &["`string.sections.0.inner_diameter`", "not both"][..]),
        (
            "area = \"5.275 in^2\"\nnominal_weight = \"19.5 lb/ft\"\nadjusted_weight = \"20 lb/ft\"",
            &["`string.sections.0.adjusted_weight`", "not both"][..],
        ),
        (
            "area = \"5.275 in^2\"\nnominal_weight = \"10 lb/ft\"",
            &["`string.sections.0.nominal_weight`", "lighter"][..],
        ),
        (
            "area = \"5.275 in^2\"\nnominal_weight = \"19.5 lbf\"",
            &["`string.sections.0.nominal_weight`", "mass per length"][..],
        ),
        (
            "area = \"5.275 in^2\"\nnominal_weight = \"19.5 lb/ft\"\njoint_length = \"31 ft\"",
            &["`string.sections.0.nominal_weight`", "not both"][..],
        ),
        (
            "area = \"5.275 in^2\"\njoint_length = \"31 ft\"",
            &[
                "missing key `string.sections.0.tool_joint_od`",
                "missing key `string.sections.0.tool_joint_id`",
                "missing key `string.sections.0.tool_joint_length`",
            ][..],
        ),
        (
            "outer_diameter = \"-5 in\"\ninner_diameter = \"4 in\"",
            &["`string.sections.0.outer_diameter`", "positive"][..],
        ),
    ] {
        let text = message(pipe);
        for needle in needles {
            assert!(text.contains(needle), "{pipe:?}: no {needle:?} in {text}");
        }
    }
}

/// Issue 15 item 3 through a whole config: `"30000 lb"` is a WOB (lbf),
/// `"120 rpm"` the bit speed, `"19.5 lb/ft"` a mass per length (lbm/ft).
#[test]
fn pounds_and_rpm_with_units_read_through_a_whole_config() {
    let text = "[string]\nyoungs_modulus = \"30e6 psi\"\ndensity = \"490 lb/ft^3\"\n[[string.sections]]\nlength = \"10000 ft\"\n\
                area = \"5.275 in^2\"\nnominal_weight = \"19.5 lb/ft\"\n[rig]\nmass = \"15000 lb\"\nstiffness = \"65 kip/in\"\n\
                [bit]\nrpm = \"120 rpm\"\namplitude = \"1 mm\"\nwob = \"30000 lb\"\n[fluid]\ndensity = \"10 lb/gal\"\n\
                [simulation]\nduration = \"1 s\"\n";
    let model = load_str(text, "t", &[]).unwrap().model;
    let lbf = POUND_MASS * crate::STANDARD_GRAVITY;
    assert!(close(model.bit.wob, 30_000.0 * lbf));
    assert!(close(model.bit.rpm, 120.0));
    assert!(close(model.rig.mass, 15_000.0 * POUND_MASS));
    assert!(close(model.fluid.density, 10.0 * POUND_MASS / crate::units::US_GALLON));
    assert!(close(model.sections[0].mass_per_length(), 19.5 * POUND_MASS / FOOT));
}

/// The body ID given, or from OD and area: 5 in OD with the area of a
/// 4.276 in ID gives 4.276 in back (rounding of a square root: 1e-12).
#[test]
fn the_body_inner_diameter_follows_from_od_and_area() {
    let area = FRAC_PI_4 * (25.0 - 4.276 * 4.276) * INCH * INCH;
    let s = section(&format!("outer_diameter = \"5 in\"\narea = \"{area} m^2\"")).unwrap();
    let id = s.body_inner_diameter().unwrap();
    assert!((id - 4.276 * INCH).abs() <= 1e-12 * INCH, "{}", id / INCH);
    assert_eq!(section("area = \"5 in^2\"").unwrap().body_inner_diameter(), None);
}
