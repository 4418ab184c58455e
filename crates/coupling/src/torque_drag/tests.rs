//! The targets of issue 7, each against a closed form: a vertical survey
//! reduces to seed eq. 3/4, a straight inclined hole to
//! `Σ β w Δs (cos θ ± μ sin θ) − WOB`, a weightless constant-curvature bend
//! to the capstan law `e^{±μ Δθ}`; and the minimum-curvature trajectory of a
//! build-and-hold well to its circular-arc geometry.

use super::*;
use crate::statics::{section_buoyed_weight, static_hook_load, StaticState};
use bitbounce_model::{load_str, Model, Station};
use std::f64::consts::PI;

/// A two-section string (2000 m of pipe, 200 m of collars, steel in 1.3 sg
/// mud) in the well described by `well` (TOML of the `[well]` table and
/// below), WOB0 120 kN.
fn model(well: &str) -> Model {
    let text = format!(
        r#"
[string]
youngs_modulus = "207 GPa"
density = "7850 kg/m^3"
[[string.sections]]
length = "2000 m"
area = "3.8e-3 m^2"
outer_diameter = "5 in"
tool_joint_od = "6.5 in"
[[string.sections]]
length = "200 m"
area = "1.9e-2 m^2"
outer_diameter = "6.5 in"
[rig]
mass = "7000 kg"
stiffness = "1e7 N/m"
[bit]
rpm = 100
amplitude = "1 mm"
wob = "120 kN"
[simulation]
duration = "1 s"
{well}
"#
    );
    load_str(&text, "test", &[]).unwrap_or_else(|e| panic!("{e}")).model
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Target 1: a vertical survey. Every mode is seed eq. 4 (with the fluid-flow
/// force of eq. 2) whatever μ, to 1e-12 relative: the soft-string sum runs
/// over 2200 elements of 1 m, so rounding is ~2200 · 1.1e-16 = 2.4e-13.
#[test]
fn vertical_survey_reduces_to_seed_eq_4_in_every_mode() {
    let well = r#"
[fluid]
density = "1.3 sg"
pressure_gradient = ["0.02 psi/ft", "0.1 psi/ft"]
[well]
friction = 0.4
bit_torque = "5 kN*m"
[well.survey]
columns = ["md_m", "inc_deg", "azi_deg"]
stations = [[0, 0, 0], [700, 0, 0], [1500, 0, 0], [2200, 0, 0]]
"#;
    let m = model(well);
    let td = TorqueDrag::new(&m);
    let buoyed: f64 = m.sections.iter().map(|s| section_buoyed_weight(s, m.fluid.density)).sum();
    // Seed eq. 2 by hand: π/4 · (ΔP/ds) · L · d² per section.
    let psi_ft = 6_894.757_293_168_361 / 0.3048;
    let fl = PI / 4.0
        * (0.02 * psi_ft * 2000.0 * (5.0 * 0.0254f64).powi(2) + 0.1 * psi_ft * 200.0 * (6.5 * 0.0254f64).powi(2));
    assert!(relative(td.fluid_flow_force, fl) < 1e-12, "{} vs {fl}", td.fluid_flow_force);
    for mode in Mode::ALL {
        let wob = if mode.is_on_bottom() { m.bit.wob } else { 0.0 };
        let expected = static_hook_load(buoyed, wob, fl);
        let got = td.hook_load(mode);
        eprintln!(
            "vertical {}: {got:.6} N vs eq. 4 {expected:.6} N, relative {:.1e}",
            mode.as_str(),
            relative(got, expected)
        );
        assert!(relative(got, expected) < 1e-12, "{}: {got} vs {expected}", mode.as_str());
    }
    // No normal force in a vertical hole: the torque is the torque on bit.
    assert_eq!(td.mode(Mode::RotatingOnBottom).surface_torque(), 5e3);
    assert_eq!(td.mode(Mode::RotatingOffBottom).surface_torque(), 0.0);
    // The static state of a run is the same either way.
    let soft = StaticState::from_model(&m);
    let vertical = StaticState::vertical(&m);
    assert!(relative(soft.hook_load, vertical.hook_load) < 1e-12);
    assert_eq!(vertical.fluid_flow_force, crate::statics::fluid_flow_force(&m));
}

/// Target 2: a straight hole inclined at θ = 35° (azimuth 70°) from the
/// surface. Tripping, `N = β w Δs sin θ` (no dθ, dφ), so the hook load is
/// `F_bit + Σ β w Δs (cos θ ± μ sin θ)` for any bit force; rotating, the
/// torque is `Σ μ β w Δs sin θ r`. To 1e-12 (sums of 2200 terms).
#[test]
fn straight_inclined_hole_matches_closed_form() {
    let (theta, mu) = (35f64.to_radians(), 0.3);
    let well = r#"
[fluid]
density = "1.3 sg"
[well]
friction = 0.3
[well.survey]
columns = ["md_m", "inc_deg", "azi_deg"]
stations = [[0, 35, 70], [2200, 35, 70]]
"#;
    let m = model(well);
    let td = TorqueDrag::new(&m);
    let buoyed: Vec<f64> = m.sections.iter().map(|s| section_buoyed_weight(s, m.fluid.density)).collect();
    let total: f64 = buoyed.iter().sum();
    for bit_force in [0.0, -m.bit.wob, 5e4] {
        for (mode, sign) in [(Mode::TripOut, 1.0), (Mode::TripIn, -1.0)] {
            let expected = bit_force + total * (theta.cos() + sign * mu * theta.sin());
            let got = solve_mode(&td.profile, mode, bit_force, 0.0).hook_load();
            eprintln!(
                "inclined {} F_bit {bit_force} N: {got:.6} N vs {expected:.6} N, relative {:.1e}",
                mode.as_str(),
                relative(got, expected)
            );
            assert!(relative(got, expected) < 1e-12, "{} F_bit {bit_force}: {got} vs {expected}", mode.as_str());
        }
    }
    let on_bottom = total * theta.cos() - m.bit.wob;
    assert!(relative(td.hook_load(Mode::RotatingOnBottom), on_bottom) < 1e-12);
    // Torque: tool joints (6.5 in) on the pipe, the body (6.5 in) on the collars.
    let radius = 6.5 * 0.0254 / 2.0;
    let torque = mu * theta.sin() * total * radius;
    assert!(relative(td.mode(Mode::RotatingOffBottom).surface_torque(), torque) < 1e-12);
    // The trajectory itself: TVD = L cos θ, horizontal displacement L sin θ.
    let bit = td.trajectory.at(2200.0);
    assert!(relative(bit.tvd, 2200.0 * theta.cos()) < 1e-14);
    assert!(relative(bit.north.hypot(bit.east), 2200.0 * theta.sin()) < 1e-14);
    assert!(relative(bit.east / bit.north, 70f64.to_radians().tan()) < 1e-12);
}

/// A weightless string (fluid as dense as steel: β = 0) in a survey.
fn weightless(stations: &[Station]) -> StringProfile {
    let mut m = model("[well]\nfriction = 0.3\n[well.survey]\ncolumns = [\"md_m\", \"inc_deg\", \"azi_deg\"]\nstations = [[0, 0, 0], [2200, 0, 0]]\n");
    m.fluid.density = m.sections[0].density;
    StringProfile::new(&m, &Trajectory::from_stations(stations), ELEMENT_LENGTH)
}

/// Target 3: capstan. A weightless string around a constant-curvature bend
/// with tension T0 at the bottom: `N = T |dθ|`, so tripping out multiplies
/// the tension by `Π (1 + μ dθ) → e^{μ Δθ}`, tripping in by `e^{−μ Δθ}`.
/// The explicit step's error is `μ² Δθ²/(2n)`: 60° over 2200 elements of
/// 1 m at μ = 0.3 gives 2.2e-5; asserted to the issue's 1e-3. A pure turn in
/// a horizontal hole (dφ at θ = 90°) obeys the same law.
#[test]
fn weightless_bend_obeys_the_capstan_law() {
    let mu: f64 = 0.3;
    let station = |md, inc: f64, azi: f64| Station { md, inclination: inc.to_radians(), azimuth: azi.to_radians() };
    let cases = [
        ("build 20° → 80°", vec![station(0.0, 20.0, 30.0), station(2200.0, 80.0, 30.0)], 60f64.to_radians()),
        ("turn 10° → 100° at 90°", vec![station(0.0, 90.0, 10.0), station(2200.0, 90.0, 100.0)], 90f64.to_radians()),
    ];
    for (name, stations, bend) in cases {
        let profile = weightless(&stations);
        let t0 = 1e5;
        let out = solve_mode(&profile, Mode::TripOut, t0, 0.0).hook_load() / t0;
        let inn = solve_mode(&profile, Mode::TripIn, t0, 0.0).hook_load() / t0;
        let (e_out, e_in) = ((mu * bend).exp(), (-mu * bend).exp());
        eprintln!(
            "capstan {name}: out {out:.8} vs e^(μΔθ) {e_out:.8} (relative {:.1e}), in {inn:.8} vs {e_in:.8} (relative {:.1e})",
            relative(out, e_out),
            relative(inn, e_in)
        );
        assert!(relative(out, e_out) < 1e-3, "{name}: out {out} vs {e_out}");
        assert!(relative(inn, e_in) < 1e-3, "{name}: in {inn} vs {e_in}");
        // And the stated convergence: well inside the bound of μ²Δθ²/(2n).
        let bound = (mu * bend).powi(2) / (2.0 * profile.elements.len() as f64);
        assert!(relative(out, e_out) < 1.5 * bound, "{name}: {} vs bound {bound}", relative(out, e_out));
    }
}

/// A J-well (vertical to 600 m, 3°/30 m build to 45°, hold) against its
/// geometry: build radius R = 30/(3° in rad) = 572.958 m, so at the end of
/// the build TVD = 600 + R sin 45°, displacement R (1 − cos 45°); the hold
/// adds ΔMD (cos 45°, sin 45°). Minimum curvature is exact on arcs (1e-9).
#[test]
fn build_and_hold_geometry() {
    let mut stations = vec![Station { md: 0.0, inclination: 0.0, azimuth: 0.0 }];
    for k in 0..=15 {
        let md = 600.0 + 30.0 * f64::from(k);
        stations.push(Station { md, inclination: (3.0 * f64::from(k)).to_radians(), azimuth: 2.0 });
    }
    stations.push(Station { md: 2000.0, inclination: 45f64.to_radians(), azimuth: 2.0 });
    let t = Trajectory::from_stations(&stations);
    let r = 30.0 / 3f64.to_radians();
    let s45 = 45f64.to_radians().sin();
    let end_of_build = t.at(1050.0);
    assert!((end_of_build.tvd - (600.0 + r * s45)).abs() < 1e-9, "{}", end_of_build.tvd);
    assert!((end_of_build.north.hypot(end_of_build.east) - r * (1.0 - s45)).abs() < 1e-9);
    let bit = t.at(2000.0);
    assert!((bit.tvd - (600.0 + r * s45 + 950.0 * s45)).abs() < 1e-9);
    // Halfway between two build stations the arc is at the mean inclination.
    let mid = t.at(615.0);
    assert!((mid.inclination - 1.5f64.to_radians()).abs() < 1e-12);
    assert!((mid.tvd - (600.0 + r * 1.5f64.to_radians().sin())).abs() < 1e-9);
    assert!((t.max_dogleg_severity() - 3f64.to_radians() / 30.0).abs() < 1e-15);
    assert!((end_of_build.dogleg_severity).abs() < 1e-15, "the hold has no dogleg");
}

/// The neutral point of a vertical string on bottom: the collars carry WOB0
/// over `WOB0 / (β w_collar)` above the bit.
#[test]
fn neutral_point_in_a_vertical_string() {
    let m = model("[fluid]\ndensity = \"1.3 sg\"\n");
    let td = TorqueDrag::new(&m);
    let collar = &m.sections[1];
    let per_metre = section_buoyed_weight(collar, m.fluid.density) / collar.length;
    let expected = 2200.0 - m.bit.wob / per_metre;
    let p = td.neutral_point().expect("compression at the bit");
    assert!((p.md - expected).abs() < 1e-9, "{} vs {expected}", p.md);
    assert!((p.tvd - p.md).abs() < 1e-9);
    assert!(td.mode(Mode::TripOut).neutral_point(&td.profile.nodes).is_none());
}

/// In a vertical hole an azimuth written on vertical stations means nothing:
/// no spurious normal force from it.
#[test]
fn azimuth_of_vertical_stations_is_ignored() {
    let stations = [
        Station { md: 0.0, inclination: 0.0, azimuth: 3.0 },
        Station { md: 1000.0, inclination: 0.0, azimuth: 1.0 },
        Station { md: 2200.0, inclination: 0.0, azimuth: 5.0 },
    ];
    let profile = weightless(&stations);
    let n: f64 = solve_mode(&profile, Mode::TripOut, 1e5, 0.0).normal_force.iter().sum();
    assert_eq!(n, 0.0);
}

/// A run in a deviated well warns when the soft-string HL0 is negative.
#[test]
fn negative_soft_string_hook_load_warns() {
    let mut m = model("[well]\nfriction = 0.3\n[well.survey]\ncolumns = [\"md_m\", \"inc_deg\", \"azi_deg\"]\nstations = [[0, 80, 0], [2200, 80, 0]]\n");
    // Axial weight Σ w cos 80° ≈ 1.3 MN · 0.17 ≈ 230 kN < 400 kN.
    m.bit.wob = 4e5;
    let state = StaticState::from_model(&m);
    assert_eq!(state.hook_load_model, crate::statics::HookLoadModel::SoftString);
    assert!(state.hook_load < 0.0, "{}", state.hook_load);
    let warnings = state.warnings();
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].to_string().contains("soft-string static hook load"), "{}", warnings[0]);
}
