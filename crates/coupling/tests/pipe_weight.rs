//! The driller's example of issue 15: 10 000 ft of 5 in 19.5 lb/ft drill pipe
//! in 10 ppg mud. Its weight follows the 19.5 lb/ft (tool joints included),
//! not the body's steel area, in the vertical static state (seed eq. 3–5)
//! and in torque & drag (seed eq. 1) alike.

use bitbounce_coupling::statics::StaticState;
use bitbounce_coupling::torque_drag::{Mode, TorqueDrag};
use bitbounce_model::{load_str, Model};

/// lbf in N (exact: 0.45359237 kg × 9.80665 m/s²).
const LBF: f64 = 0.453_592_37 * 9.806_65;

fn driller_pipe(well: &str) -> Model {
    let text = format!(
        r#"
[[string.sections]]
name = "drill pipe"
length = "10000 ft"
outer_diameter = "5 in"
inner_diameter = "4.276 in"
nominal_weight = "19.5 lb/ft"
youngs_modulus = "30e6 psi"
density = "490 lb/ft^3"
[rig]
mass = "7000 kg"
stiffness = "1e7 N/m"
[bit]
rpm = "120 rpm"
amplitude = "1 mm"
wob = "0 lbf"
[fluid]
density = "10 lb/gal"
[simulation]
duration = "1 s"
{well}
"#
    );
    load_str(&text, "test", &[]).unwrap_or_else(|e| panic!("{e}")).model
}

/// By hand, in pounds: the air weight is 19.5 lb/ft × 10 000 ft = 195 000 lbf
/// (a pound mass weighs a pound force under standard gravity). 1 gal =
/// 231 in³ and 1 ft³ = 1728 in³, so 10 lb/gal = 17 280/231 lb/ft³ and the
/// buoyancy factor is 1 − (17 280/231)/490 = 1 − 17 280/113 190 =
/// 95 910/113 190 = 0.847336…; the buoyed weight is 195 000 × 95 910/113 190
/// = 165 230.6… lbf. 1e-9 relative: the SI round trip rounds at ~1e-15.
#[test]
fn buoyed_weight_of_10000_ft_of_19_5_lb_ft_pipe_matches_hand_arithmetic() {
    let air_lbf = 19.5 * 10_000.0;
    let buoyed_lbf = air_lbf * 95_910.0 / 113_190.0;
    let model = driller_pipe("");
    let state = StaticState::from_model(&model);
    let relative = |a: f64, b: f64| (a - b).abs() / b;
    assert!(relative(state.air_weight / LBF, air_lbf) < 1e-9, "air {} lbf", state.air_weight / LBF);
    assert!(relative(state.buoyed_weight / LBF, buoyed_lbf) < 1e-9, "buoyed {} lbf", state.buoyed_weight / LBF);
    assert!(relative(state.hook_load / LBF, buoyed_lbf) < 1e-9, "hook load {} lbf", state.hook_load / LBF);
    // The body alone (π/4 (5² − 4.276²) in² of 490 lb/ft³ steel) is 17.948
    // lb/ft (catalogues: 17.93 with 489.5 lb/ft³): the weight, not the area, sets m′.
    let body_lb_ft = std::f64::consts::FRAC_PI_4 * (25.0 - 4.276f64 * 4.276) / 144.0 * 490.0;
    assert!((body_lb_ft - 17.948).abs() < 1e-3, "{body_lb_ft}");

    // Torque & drag in a vertical hole without friction: the same weight.
    let vertical = "[well]\nfriction = 0.0\n[well.survey]\ncolumns = [\"md_ft\", \"inc_deg\", \"azi_deg\"]\n\
                    stations = [[0, 0, 0], [5000, 0, 0], [10000, 0, 0]]\n";
    let model = driller_pipe(vertical);
    let hook_load = TorqueDrag::new(&model).hook_load(Mode::RotatingOffBottom);
    // The soft-string sum over ~3000 elements rounds at ~1e-13.
    assert!(relative(hook_load / LBF, buoyed_lbf) < 1e-9, "torque & drag hook load {} lbf", hook_load / LBF);
}
