//! `bitbounce torque-drag CONFIG [--json] [-o OUT.h5]`: static torque &
//! drag of the string in its well (seed eq. 1 soft-string, eq. 2 fluid-flow
//! force, minimum-curvature trajectory): hook load per mode, surface torque
//! when rotating, the neutral point, and the profiles along the string.

use crate::failure::{Classify, Failure};
use bitbounce_coupling::torque_drag::ELEMENT_LENGTH;
use bitbounce_coupling::{Mode, TorqueDrag};
use bitbounce_model::{load_file, LoadedConfig, Model};
use bitbounce_store::{write_table, AttrValue, Column};
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

/// rad/m → °/30 m, the dogleg severity drillers read.
const DEG_PER_30M: f64 = 180.0 / std::f64::consts::PI * 30.0;

pub fn torque_drag(
    config: &Path,
    overrides: &[String],
    output: Option<PathBuf>,
    json: bool,
    overwrite: bool,
) -> Result<(), Failure> {
    if let Some(output) = &output {
        crate::output_file::check_output(output, &crate::output_file::config_inputs(config), overwrite)?;
    }
    let loaded = load_file(config, overrides).bad_input()?;
    let result = TorqueDrag::new(&loaded.model);
    check_finite(&result)?;
    if let Some(output) = output {
        write_file(&output, &loaded, &result, overwrite).map_err(|e| crate::output_file::store_failure(e, &output))?;
    }
    if json {
        outln!("{}", serde_json::to_string_pretty(&report_json(&loaded.model, &result)).runtime()?);
    } else {
        print_report(&loaded.model, &result);
    }
    Ok(())
}

/// A force or torque that overflowed (friction far above physical, a
/// capstan growth e^(μθ) past f64) is a failure naming the mode, never a
/// NaN printed and written.
pub fn check_finite(td: &TorqueDrag) -> Result<(), Failure> {
    for mode in Mode::ALL {
        let profile = td.mode(mode);
        let bad = |values: &[f64]| values.iter().position(|v| !v.is_finite());
        let found =
            bad(&profile.axial_force).map(|i| ("axial force", i)).or(bad(&profile.torque).map(|i| ("torque", i)));
        if let Some((what, node)) = found {
            let md = td.profile.nodes.get(node).map_or(f64::NAN, |n| n.md);
            return Err(anyhow::anyhow!(
                "the {} {what} is not finite at {md:.2} m MD (node {node}): the friction (well.friction) or the loads are far outside the soft-string model's range",
                mode.as_str().replace('_', " ")
            ))
            .runtime();
        }
    }
    Ok(())
}

/// Name of the section at measured depth `md`.
fn section_at(model: &Model, md: f64) -> &str {
    let mut depth = 0.0;
    for s in &model.sections {
        depth += s.length;
        if md <= depth {
            return &s.name;
        }
    }
    model.sections.last().map_or("", |s| s.name.as_str())
}

pub fn report_json(model: &Model, td: &TorqueDrag) -> Value {
    let per_mode = |value: &dyn Fn(Mode) -> f64| -> Value {
        Value::Object(Mode::ALL.iter().map(|m| (m.as_str().to_string(), json!(value(*m)))).collect::<Map<_, _>>())
    };
    let bit = td.profile.nodes.last().copied().unwrap_or_else(|| td.trajectory.at(0.0));
    let neutral =
        td.neutral_point().map(|p| json!({ "md_m": p.md, "tvd_m": p.tvd, "section": section_at(model, p.md) }));
    let friction: Vec<Value> = model
        .well
        .friction
        .intervals
        .iter()
        .map(|i| json!({ "name": i.name, "to_md_m": i.bottom.is_finite().then_some(i.bottom), "coefficient": i.coefficient }))
        .collect();
    json!({
        "title": model.title,
        "hook_load": per_mode(&|m| td.hook_load(m)),
        "surface_torque": per_mode(&|m| td.mode(m).surface_torque()),
        "neutral_point": neutral,
        "wob_n": td.wob,
        "bit_torque_n_m": model.well.bit_torque,
        "fluid_flow_force_n": td.fluid_flow_force,
        "survey": model.well.survey.as_ref().map(|s| s.source.clone()),
        "friction": friction,
        "trajectory": {
            "md_m": bit.md, "tvd_m": bit.tvd, "north_m": bit.north, "east_m": bit.east,
            "horizontal_displacement_m": bit.north.hypot(bit.east),
            "inclination_at_bit_deg": bit.inclination.to_degrees(),
            "max_dogleg_severity_deg_per_30m": td.trajectory.max_dogleg_severity() * DEG_PER_30M,
        },
        "elements": td.profile.elements.len(),
        "element_length_max_m": ELEMENT_LENGTH,
        "units": "SI: forces N, torques N*m, depths m",
    })
}

fn print_report(model: &Model, td: &TorqueDrag) {
    outln!("{}", model.title);
    let bit = td.profile.nodes.last().copied().unwrap_or_else(|| td.trajectory.at(0.0));
    match &model.well.survey {
        None => outln!("well: vertical (no survey), bit at {:.2} m", bit.md),
        Some(survey) => outln!(
            "well: {} ({} stations), bit at {:.2} m MD, {:.2} m TVD, {:.2} m from the rig (N {:.2}, E {:.2}), \
             inclination {:.2}°, max dogleg {:.2}°/30 m",
            survey.source,
            survey.stations.len(),
            bit.md,
            bit.tvd,
            bit.north.hypot(bit.east),
            bit.north,
            bit.east,
            bit.inclination.to_degrees(),
            td.trajectory.max_dogleg_severity() * DEG_PER_30M
        ),
    }
    let friction: Vec<String> = model
        .well
        .friction
        .intervals
        .iter()
        .map(|i| match i.bottom.is_finite() {
            true => format!("{} {} to {:.1} m", i.name, i.coefficient, i.bottom),
            false => format!("{} {}", i.name, i.coefficient),
        })
        .collect();
    outln!(
        "friction: {}; WOB0 {:.2} kN, torque on bit {:.2} kN·m; fluid-flow force (seed eq. 2) {:.2} kN",
        friction.join(", "),
        td.wob / 1e3,
        model.well.bit_torque / 1e3,
        td.fluid_flow_force / 1e3
    );
    outln!(
        "soft-string (seed eq. 1) from the bit up, {} elements of at most {ELEMENT_LENGTH} m:",
        td.profile.elements.len()
    );
    outln!("  {:<22} {:>14} {:>22}", "mode", "hook load kN", "surface torque kN·m");
    for mode in Mode::ALL {
        let profile = td.mode(mode);
        let torque =
            if mode.is_rotating() { format!("{:.3}", profile.surface_torque() / 1e3) } else { "—".to_string() };
        outln!("  {:<22} {:>14.2} {:>22}", mode.as_str().replace('_', " "), profile.hook_load() / 1e3, torque);
    }
    let off = td.hook_load(Mode::RotatingOffBottom);
    outln!(
        "drag: pick-up {:.2} kN (trip out − rotating off bottom), slack-off {:.2} kN (rotating off bottom − trip in)",
        (td.hook_load(Mode::TripOut) - off) / 1e3,
        (off - td.hook_load(Mode::TripIn)) / 1e3
    );
    match td.neutral_point() {
        Some(p) => outln!(
            "neutral point (rotating on bottom): {:.2} m MD, {:.2} m TVD, in the {}",
            p.md,
            p.tvd,
            section_at(model, p.md)
        ),
        None => outln!("neutral point: none, the string is in tension to the bit (WOB0 = 0)"),
    }
}

fn write_file(
    output: &Path,
    loaded: &LoadedConfig,
    td: &TorqueDrag,
    overwrite: bool,
) -> Result<PathBuf, bitbounce_store::StoreError> {
    let nodes = &td.profile.nodes;
    let column = |name: &str, units: &str, value: &dyn Fn(usize) -> f64| Column {
        path: format!("/torque_drag/{name}"),
        units: units.to_string(),
        values: (0..nodes.len()).map(value).collect(),
    };
    let mut columns = vec![
        column("md", "m", &|k| nodes[k].md),
        column("tvd", "m", &|k| nodes[k].tvd),
        column("north", "m", &|k| nodes[k].north),
        column("east", "m", &|k| nodes[k].east),
        column("inclination", "rad", &|k| nodes[k].inclination),
        column("azimuth", "rad", &|k| nodes[k].azimuth),
        column("dogleg_severity", "rad/m", &|k| nodes[k].dogleg_severity),
    ];
    let mut groups = Vec::new();
    for profile in &td.modes {
        let name = profile.mode.as_str();
        columns.push(column(&format!("{name}/axial_force"), "N", &|k| profile.axial_force[k]));
        columns.push(column(&format!("{name}/torque"), "N*m", &|k| profile.torque[k]));
        groups.push((
            format!("/torque_drag/{name}"),
            vec![
                ("hook_load".to_string(), AttrValue::F64(profile.hook_load())),
                ("surface_torque".to_string(), AttrValue::F64(profile.surface_torque())),
            ],
        ));
    }
    let mut summary = vec![
        ("wob".to_string(), AttrValue::F64(td.wob)),
        ("bit_torque".to_string(), AttrValue::F64(loaded.model.well.bit_torque)),
        ("fluid_flow_force".to_string(), AttrValue::F64(td.fluid_flow_force)),
        ("model".to_string(), AttrValue::Str("soft-string (seed eq. 1), minimum curvature".into())),
    ];
    if let Some(p) = td.neutral_point() {
        summary.push(("neutral_point_md".to_string(), AttrValue::F64(p.md)));
        summary.push(("neutral_point_tvd".to_string(), AttrValue::F64(p.tvd)));
    }
    groups.push(("/torque_drag".to_string(), summary));
    let root = crate::root_attributes(&loaded.resolved);
    let writing = crate::interrupt::writing();
    let path = write_table(output, &root, &columns, &groups, overwrite)?;
    writing.done();
    Ok(path)
}
