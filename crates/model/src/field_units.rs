//! The driller's unit spellings read through a whole config: `kip`, `lb` by
//! the dimension a key expects (force for a WOB, mass for a bit, density for
//! mud), against their exact SI definitions.

use crate::units::{FOOT, INCH, POUND_FORCE, POUND_MASS, US_GALLON};

const CONFIG: &str = r#"
[string]
youngs_modulus = "3e7 psi"
density = "490 lb/ft^3"
[[string.sections]]
length = "10000 ft"
area = "5.275 in^2"
damping = "0.00888 lbf*s/in^2"
[rig]
mass = "15000 lb"
stiffness = "65 kip/in"
[shock_sub]
stiffness = "30000 lb/in"
damping = "50 lb*s/in"
[bit]
rpm = 120
amplitude = "1.5 in"
wob = "30 kip"
contact = "unilateral"
mass = "300 lb"
[fluid]
density = "10 lb/gal"
[simulation]
duration = "1 s"
"#;

#[test]
fn pounds_are_read_by_the_dimension_each_key_expects() {
    let model = crate::load_str(CONFIG, "field.toml", &[]).unwrap().model;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs();
    assert!(close(model.sections[0].density, 490.0 * POUND_MASS / FOOT.powi(3)));
    assert!(close(model.rig.mass, 15e3 * POUND_MASS));
    assert!(close(model.rig.stiffness, 65e3 * POUND_FORCE / INCH));
    let shock_sub = model.shock_sub.as_ref().unwrap();
    assert!(close(shock_sub.stiffness, 30e3 * POUND_FORCE / INCH));
    assert!(close(shock_sub.damping, 50.0 * POUND_FORCE / INCH));
    assert!(close(model.bit.wob, 30e3 * POUND_FORCE));
    assert!(close(model.bit.mass, 300.0 * POUND_MASS));
    assert!(close(model.fluid.density, 10.0 * POUND_MASS / US_GALLON));
}

#[test]
fn a_pound_in_the_wrong_dimension_still_names_the_key() {
    let text = CONFIG.replace(r#"amplitude = "1.5 in""#, r#"amplitude = "1.5 lb""#);
    let message = crate::load_str(&text, "field.toml", &[]).unwrap_err().to_string();
    assert!(message.contains("bit.amplitude") && message.contains("force") && message.contains("length"), "{message}");
}

#[test]
fn a_rotary_speed_may_carry_its_unit() {
    let with = |rpm: &str| CONFIG.replace("rpm = 120", &format!("rpm = {rpm}"));
    for (text, expected) in [("\"120 rpm\"", 120.0), ("\"2 Hz\"", 120.0), ("120", 120.0), ("\"120\"", 120.0)] {
        let model = crate::load_str(&with(text), "field.toml", &[]).unwrap_or_else(|e| panic!("{text}: {e}")).model;
        assert!((model.bit.rpm - expected).abs() < 1e-12, "{text}: {}", model.bit.rpm);
    }
    let message = crate::load_str(&with("\"120 m\""), "field.toml", &[]).unwrap_err().to_string();
    assert!(message.contains("bit.rpm"), "{message}");
}
