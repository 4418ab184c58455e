//! A section's pipe as drillers give it: the body by `area`, or by
//! `outer_diameter` + `inner_diameter`; the mass per length m′ with the tool
//! joints by `nominal_weight` or `adjusted_weight` (lb/ft), or by the joints'
//! geometry (`tool_joint_od`, `tool_joint_id`, `tool_joint_length`,
//! `joint_length`). The axial stiffness EA always follows the body.

use crate::reader::TableReader;
use crate::units::Dimension as D;
use crate::ConfigError;
use std::f64::consts::FRAC_PI_4;

/// What one `[[string.sections]]` table says about its pipe, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pipe {
    /// Body steel area, m².
    pub area: f64,
    pub outer_diameter: Option<f64>,
    pub inner_diameter: Option<f64>,
    pub tool_joint_od: Option<f64>,
    /// m′ when a weight or the tool joints give it, kg/m.
    pub linear_mass: Option<f64>,
}

/// Steel area of a tube, `π/4 (OD² − ID²)`, m² (diameters in m).
pub fn tube_area(outer_diameter: f64, inner_diameter: f64) -> f64 {
    FRAC_PI_4 * (outer_diameter * outer_diameter - inner_diameter * inner_diameter)
}

/// Mass per length of pipe with tool joints, kg/m: over a joint of length
/// `joint_length` (m) the tool joint's tube (`tool_joint_area`, m², over
/// `tool_joint_length`, m) replaces the body's (`body_area`, m²), all steel
/// of density `density` (kg/m³): `ρ (A_b (L_j − L_tj) + A_tj L_tj) / L_j`.
/// Upsets are not modelled; an adjusted weight from the catalogue has them.
pub fn jointed_mass_per_length(
    density: f64,
    body_area: f64,
    tool_joint_area: f64,
    tool_joint_length: f64,
    joint_length: f64,
) -> f64 {
    density * (body_area * (joint_length - tool_joint_length) + tool_joint_area * tool_joint_length) / joint_length
}

/// Largest relative shortfall of a given weight below the body's own ρA
/// accepted (rounding in a catalogue's weight), dimensionless.
const WEIGHT_SLACK: f64 = 1e-2;

/// Reads the pipe keys of one section whose steel has density `density`
/// (kg/m³), reporting every problem to `problems`; `None` if any.
pub(crate) fn read_pipe(t: &mut TableReader, density: Option<f64>, problems: &crate::Problems) -> Option<Pipe> {
    let before = problems.count();
    let area = problems.keep(t.optional_quantity("area", D::AREA)).flatten();
    let outer = problems.keep(t.optional_quantity("outer_diameter", D::LENGTH)).flatten();
    let inner = problems.keep(t.optional_quantity("inner_diameter", D::LENGTH)).flatten();
    let nominal = problems.keep(t.optional_quantity("nominal_weight", D::LINEAR_MASS)).flatten();
    let adjusted = problems.keep(t.optional_quantity("adjusted_weight", D::LINEAR_MASS)).flatten();
    let tj_od = problems.keep(t.optional_quantity("tool_joint_od", D::LENGTH)).flatten();
    let tj_id = problems.keep(t.optional_quantity("tool_joint_id", D::LENGTH)).flatten();
    let tj_length = problems.keep(t.optional_quantity("tool_joint_length", D::LENGTH)).flatten();
    let joint_length = problems.keep(t.optional_quantity("joint_length", D::LENGTH)).flatten();
    for (key, value) in [
        ("area", area),
        ("outer_diameter", outer),
        ("nominal_weight", nominal),
        ("adjusted_weight", adjusted),
        ("tool_joint_od", tj_od),
        ("tool_joint_length", tj_length),
        ("joint_length", joint_length),
    ] {
        problems.keep(t.require(key, value.is_none_or(|v| v > 0.0 && v.is_finite()), "must be positive"));
    }
    for (key, value) in [("inner_diameter", inner), ("tool_joint_id", tj_id)] {
        problems.keep(t.require(key, value.is_none_or(|v| v >= 0.0 && v.is_finite()), "must not be negative"));
    }
    if problems.count() > before {
        return None;
    }
    let area = match (area, outer, inner) {
        (Some(_), _, Some(_)) => {
            problems.keep(t.require(
                "inner_diameter",
                false,
                "give the steel either as `area` or as `outer_diameter` + `inner_diameter`, not both",
            ));
            return None;
        }
        (Some(area), od, None) => {
            if let Some(od) = od {
                let steel = (area / FRAC_PI_4).sqrt();
                problems.keep(t.require(
                    "outer_diameter",
                    od > steel,
                    &format!(
                        "{:.2} mm is too small for the section's steel area: a solid bar of that area is {:.2} mm across",
                        od * 1e3,
                        steel * 1e3
                    ),
                ));
            }
            area
        }
        (None, Some(od), Some(id)) => {
            if id >= od {
                problems.keep(t.require("inner_diameter", false, "must be smaller than outer_diameter"));
                return None;
            }
            tube_area(od, id)
        }
        (None, Some(_), None) => {
            problems.keep(Err::<(), _>(ConfigError::Missing {
                key: t.key_path("inner_diameter"),
                hint: "the pipe body's inner diameter, e.g. \"4.276 in\" (or the steel `area`)".into(),
            }));
            return None;
        }
        (None, None, _) => {
            problems.keep(Err::<(), _>(ConfigError::Missing {
                key: t.key_path("area"),
                hint: "the steel area, e.g. \"5.275 in^2\", or `outer_diameter` + `inner_diameter`".into(),
            }));
            return None;
        }
    };
    if let (Some(tj), Some(od)) = (tj_od, outer) {
        problems.keep(t.require("tool_joint_od", tj >= od, "must not be smaller than outer_diameter"));
    }
    let joints = [tj_id, tj_length, joint_length];
    let linear_mass = match (nominal, adjusted, joints.iter().any(Option::is_some)) {
        (Some(_), Some(_), _) => {
            problems.keep(t.require("adjusted_weight", false, "give nominal_weight or adjusted_weight, not both"));
            return None;
        }
        (Some(_), _, true) | (_, Some(_), true) => {
            let key = if nominal.is_some() { "nominal_weight" } else { "adjusted_weight" };
            problems.keep(t.require(
                key,
                false,
                "give the weight per length or the tool joints' geometry (tool_joint_id, tool_joint_length, \
                 joint_length), not both",
            ));
            return None;
        }
        (weight @ Some(_), None, false) | (None, weight @ Some(_), false) => weight,
        (None, None, true) => jointed(t, area, density?, tj_od, joints, problems)?,
        (None, None, false) => None,
    };
    if let (Some(m), Some(rho), true) = (linear_mass, density, nominal.or(adjusted).is_some()) {
        let body = rho * area;
        let key = if nominal.is_some() { "nominal_weight" } else { "adjusted_weight" };
        problems.keep(t.require(
            key,
            m >= body * (1.0 - WEIGHT_SLACK),
            &format!(
                "{:.3} kg/m is lighter than the pipe body alone (ρA = {body:.3} kg/m): check the weight, area and density",
                m
            ),
        ));
    }
    (problems.count() == before).then_some(Pipe {
        area,
        outer_diameter: outer,
        inner_diameter: inner,
        tool_joint_od: tj_od,
        linear_mass,
    })
}

/// m′ from the tool joints' geometry: all four keys needed.
fn jointed(
    t: &TableReader,
    body_area: f64,
    density: f64,
    tj_od: Option<f64>,
    [tj_id, tj_length, joint_length]: [Option<f64>; 3],
    problems: &crate::Problems,
) -> Option<Option<f64>> {
    let mut missing = false;
    for (key, value) in [
        ("tool_joint_od", tj_od),
        ("tool_joint_id", tj_id),
        ("tool_joint_length", tj_length),
        ("joint_length", joint_length),
    ] {
        if value.is_none() {
            missing = true;
            problems.keep(Err::<(), _>(ConfigError::Missing {
                key: t.key_path(key),
                hint: "tool joints are given by tool_joint_od, tool_joint_id, tool_joint_length and joint_length \
                       together"
                    .into(),
            }));
        }
    }
    let (Some(od), Some(id), Some(tj_length), Some(joint_length)) = (tj_od, tj_id, tj_length, joint_length) else {
        return None;
    };
    if missing {
        return None;
    }
    if id >= od {
        problems.keep(t.require("tool_joint_id", false, "must be smaller than tool_joint_od"));
        return None;
    }
    if tj_length >= joint_length {
        problems.keep(t.require("tool_joint_length", false, "must be shorter than joint_length"));
        return None;
    }
    Some(Some(jointed_mass_per_length(density, body_area, tube_area(od, id), tj_length, joint_length)))
}

#[cfg(test)]
mod tests;
