//! `bitbounce check CONFIG [--json]`: validates a config and prints what it
//! implies (wave speeds, buoyancy, static hook load, time step) and warnings.

use crate::commands::modes::{modes_of, print_modes};
use crate::failure::{Classify, Failure};
use crate::prepare::{prepare, Prepared};
use bitbounce_mesh::memory_estimate;
use serde_json::json;
use std::path::Path;

/// How the explicit scheme keeps the boundary springs from lowering the step.
const BOUNDARY_TREATMENT: &str = "boundary springs (rig k, shock sub K) and dashpots are implicit at their node, \
so dt = courant · min(dx/a) is stable with any k, K, M";

/// Modes `check` lists.
const CHECK_MODES: usize = 3;

pub fn check(config: &Path, overrides: &[String], json: bool) -> Result<(), Failure> {
    let prepared = prepare(config, overrides)?;
    if json {
        let text = serde_json::to_string_pretty(&report_json(&prepared)).runtime()?;
        println!("{text}");
    } else {
        print_report(&prepared);
    }
    Ok(())
}

fn report_json(p: &Prepared) -> serde_json::Value {
    let model = p.model();
    let sections: Vec<_> = model
        .sections
        .iter()
        .zip(&p.statics.buoyancy_factors)
        .zip(&p.mesh.section_elements)
        .map(|((s, beta), elements)| {
            json!({
                "name": s.name, "length_m": s.length, "area_m2": s.area, "youngs_modulus_pa": s.youngs_modulus,
                "density_kg_m3": s.density, "damping_n_s_m2": s.damping, "wave_speed_m_s": s.wave_speed(),
                "impedance_n_s_m": s.impedance(), "buoyancy_factor": beta, "elements": elements,
                "element_length_m": s.length / *elements as f64,
            })
        })
        .collect();
    json!({
        "title": model.title,
        "sections": sections,
        "string_length_m": model.string_length(),
        "excitation_angular_frequency_rad_s": model.bit.excitation_angular_frequency(),
        "excitation_frequency_hz": model.bit.excitation_angular_frequency() / std::f64::consts::TAU,
        "static": {
            "air_weight_n": p.statics.air_weight, "buoyed_weight_n": p.statics.buoyed_weight,
            "wob_n": p.statics.wob, "hook_load_n": p.statics.hook_load,
        },
        "time_step": {
            "scheme": model.simulation.scheme.as_str(), "dt_s": p.plan.dt, "stability_limit_s": p.plan.wave_time_step,
            "courant": p.plan.courant, "steps": p.plan.steps, "output_stride": p.plan.output_stride,
            "output_interval_s": p.plan.output_interval(), "samples": p.plan.samples(),
            "boundary_treatment": BOUNDARY_TREATMENT,
        },
        "memory_bytes": memory_estimate(model.simulation.elements) as u64,
        "natural_modes": modes_of(model, CHECK_MODES).ok().map(|(continuum, _)| continuum),
        "warnings": p.warnings(),
    })
}

fn print_report(p: &Prepared) {
    let model = p.model();
    println!("{}", model.title);
    println!(
        "string: {:.2} m in {} sections, {} elements",
        model.string_length(),
        model.sections.len(),
        p.mesh.elements()
    );
    println!(
        "  {:<22} {:>9} {:>10} {:>9} {:>9} {:>10} {:>12} {:>8} {:>6} {:>8}",
        "section", "length m", "area cm²", "E GPa", "ρ kg/m³", "a m/s", "Z N·s/m", "β", "elems", "dx m"
    );
    for ((s, beta), elements) in model.sections.iter().zip(&p.statics.buoyancy_factors).zip(&p.mesh.section_elements) {
        println!(
            "  {:<22} {:>9.2} {:>10.2} {:>9.1} {:>9.1} {:>10.1} {:>12.4e} {:>8.5} {:>6} {:>8.4}",
            s.name,
            s.length,
            s.area * 1e4,
            s.youngs_modulus / 1e9,
            s.density,
            s.wave_speed(),
            s.impedance(),
            beta,
            elements,
            s.length / *elements as f64
        );
    }
    let rig = &model.rig;
    println!("rig: M = {:.1} kg, k = {:.4e} N/m, c_r = {:.4e} N·s/m", rig.mass, rig.stiffness, rig.damping);
    match &model.shock_sub {
        None => println!("shock sub: none (rigid: the collar bottom rides the rock)"),
        Some(sub) => println!("shock sub: K = {:.4e} N/m, c_s = {:.4e} N·s/m", sub.stiffness, sub.damping),
    }
    let omega = model.bit.excitation_angular_frequency();
    println!(
        "excitation: {} RPM × {} lobes → ω = {:.4} rad/s ({:.4} Hz), a0 = {:.4} mm, {}",
        model.bit.rpm,
        model.bit.lobes,
        omega,
        omega / std::f64::consts::TAU,
        model.bit.amplitude * 1e3,
        model.bit.contact.as_str()
    );
    println!(
        "static: weight in air {:.2} kN, buoyed {:.2} kN, WOB0 {:.2} kN, hook load HL0 {:.2} kN",
        p.statics.air_weight / 1e3,
        p.statics.buoyed_weight / 1e3,
        p.statics.wob / 1e3,
        p.statics.hook_load / 1e3
    );
    println!(
        "time step ({}): dt = {:.4e} s, stability limit min dx/a = {:.4e} s, Courant {:.3}; {BOUNDARY_TREATMENT}",
        model.simulation.scheme.as_str(),
        p.plan.dt,
        p.plan.wave_time_step,
        p.plan.courant
    );
    println!(
        "run: {:.3} s in {} steps, {} samples every {:.4e} s, stepper memory ≈ {:.1} MiB",
        model.simulation.duration,
        p.plan.steps,
        p.plan.samples(),
        p.plan.output_interval(),
        memory_estimate(model.simulation.elements) as f64 / f64::from(1u32 << 20)
    );
    match modes_of(model, CHECK_MODES) {
        Ok((continuum, discrete)) => {
            println!("natural modes (bit held, undamped):");
            print_modes(&continuum, &discrete, model.simulation.elements);
        }
        Err(failure) => println!("warning: natural modes: {}", failure.message()),
    }
    for warning in p.warnings() {
        println!("warning: {warning}");
    }
}
