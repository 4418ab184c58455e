//! The validation cases: configs with known answers, embedded in the binary
//! so `bitbounce validate` runs anywhere. Each case is run in the time domain
//! from rest to its periodic steady state and compared with the analytic
//! solution of the same model.

/// Where a case's rotary speed comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// This RPM.
    Rpm(f64),
    /// This fraction of the first critical RPM (`60·f₁/lobes`).
    OfFirstMode(f64),
    /// The damped resonance: the peak of the top amplitude near the first mode.
    FirstResonance,
}

/// One validation case.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: &'static str,
    /// Config text and the file it came from.
    pub config: &'static str,
    pub origin: &'static str,
    pub overrides: &'static [&'static str],
    pub speed: Speed,
    /// Simulated time from rest: the ramp plus enough for the slowest mode
    /// (decay rate ≈ c/2ρA ≈ 0.3 s⁻¹ in the collars) to die to < 1e-6.
    pub duration: f64,
}

pub(crate) const SEED_INCHES: &str = include_str!("../../../../configs/seed-table1.toml");
pub(crate) const SEED_INCHES_RIGID: &str = include_str!("../../../../configs/seed-table1-no-shock-sub.toml");
pub(crate) const SEED_FEET: &str = include_str!("../../../../configs/seed-table1-feet.toml");
pub(crate) const THREE_MATERIALS: &str = include_str!("../../../../validation/three-materials.toml");

/// The excitation ramp every case uses, s: a smooth start excites little
/// transient, so the steady state comes sooner.
pub const RAMP: &str = "bit.ramp=5 s";

const fn case(
    name: &'static str,
    config: &'static str,
    origin: &'static str,
    overrides: &'static [&'static str],
    speed: Speed,
    duration: f64,
) -> Case {
    Case { name, config, origin, overrides, speed, duration }
}

/// Every case: seed Table 1 both readings, with and without shock sub,
/// below, at and above the first resonance; three materials; shock-sub dashpot.
pub fn all_cases() -> Vec<Case> {
    let inches = "configs/seed-table1.toml";
    let inches_rigid = "configs/seed-table1-no-shock-sub.toml";
    let feet = "configs/seed-table1-feet.toml";
    let three = "validation/three-materials.toml";
    vec![
        case("inches, K = 40000 lbf/in, below f1", SEED_INCHES, inches, &[], Speed::OfFirstMode(0.6), 45.0),
        case("inches, K = 40000 lbf/in, at f1", SEED_INCHES, inches, &[], Speed::FirstResonance, 60.0),
        case("inches, K = 40000 lbf/in, above f1", SEED_INCHES, inches, &[], Speed::OfFirstMode(1.3), 45.0),
        case("inches, no shock sub, below f1", SEED_INCHES_RIGID, inches_rigid, &[], Speed::OfFirstMode(0.66), 45.0),
        case("inches, no shock sub, at f1", SEED_INCHES_RIGID, inches_rigid, &[], Speed::FirstResonance, 60.0),
        case("inches, no shock sub, above f1", SEED_INCHES_RIGID, inches_rigid, &[], Speed::OfFirstMode(1.3), 45.0),
        case("feet, K = 40000 lbf/in, below f1", SEED_FEET, feet, &[], Speed::OfFirstMode(0.6), 60.0),
        case("feet, K = 40000 lbf/in, at f1", SEED_FEET, feet, &[], Speed::FirstResonance, 90.0),
        case("feet, K = 40000 lbf/in, 126 RPM", SEED_FEET, feet, &[], Speed::Rpm(126.0), 45.0),
        case(
            "feet, no shock sub, below f1",
            SEED_FEET,
            feet,
            &["shock_sub.stiffness=rigid"],
            Speed::OfFirstMode(0.6),
            60.0,
        ),
        case("feet, no shock sub, at f1", SEED_FEET, feet, &["shock_sub.stiffness=rigid"], Speed::FirstResonance, 90.0),
        case(
            "feet, no shock sub, above f1",
            SEED_FEET,
            feet,
            &["shock_sub.stiffness=rigid"],
            Speed::OfFirstMode(1.3),
            60.0,
        ),
        case("three materials, shock-sub dashpot", THREE_MATERIALS, three, &[], Speed::Rpm(40.0), 60.0),
        case(
            "three materials, no dashpots",
            THREE_MATERIALS,
            three,
            &["shock_sub.damping=0 N*s/m", "rig.damping=0 N*s/m"],
            Speed::Rpm(20.0),
            60.0,
        ),
        case(
            "inches, shock sub with dashpot",
            SEED_INCHES,
            inches,
            &["shock_sub.damping=200 lbf*s/in"],
            Speed::Rpm(126.0),
            45.0,
        ),
    ]
}

/// The quick subset `make test` runs.
pub fn quick_cases() -> Vec<Case> {
    let keep = [
        "inches, K = 40000 lbf/in, above f1",
        "inches, no shock sub, at f1",
        "feet, K = 40000 lbf/in, below f1",
        "feet, no shock sub, at f1",
        "three materials, shock-sub dashpot",
        "inches, shock sub with dashpot",
    ];
    all_cases().into_iter().filter(|c| keep.contains(&c.name)).collect()
}

/// Cases of the mesh-refinement study (off resonance, where the error is
/// smooth in the mesh size).
pub fn refinement_cases(quick: bool) -> Vec<Case> {
    let keep: &[&str] = if quick {
        &["three materials, shock-sub dashpot"]
    } else {
        &["inches, no shock sub, below f1", "feet, K = 40000 lbf/in, below f1", "three materials, shock-sub dashpot"]
    };
    all_cases().into_iter().filter(|c| keep.contains(&c.name)).collect()
}

/// Configs whose natural frequencies are checked against the mesh's.
pub fn mode_configs() -> Vec<(&'static str, &'static str, &'static str)> {
    vec![
        ("seed Table 1, inches, K = 40000 lbf/in", SEED_INCHES, "configs/seed-table1.toml"),
        ("seed Table 1, inches, no shock sub", SEED_INCHES_RIGID, "configs/seed-table1-no-shock-sub.toml"),
        ("seed Table 1, feet, K = 40000 lbf/in", SEED_FEET, "configs/seed-table1-feet.toml"),
        ("three materials", THREE_MATERIALS, "validation/three-materials.toml"),
    ]
}

/// The seed's Table 1 as printed without shock sub, for its resonance claim.
pub fn seed_inches_rigid() -> (&'static str, &'static str) {
    (SEED_INCHES_RIGID, "configs/seed-table1-no-shock-sub.toml")
}

/// Seed Table 1 read in feet, with shock sub, as shipped (for the implicit
/// scheme's transient and stability checks).
pub fn seed_feet() -> (&'static str, &'static str) {
    (SEED_FEET, "configs/seed-table1-feet.toml")
}
