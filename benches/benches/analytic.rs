//! Frequency-domain solver speed, single thread: one steady-state point of a
//! three-section string (steel pipe, aluminium pipe, steel collars; target
//! < 2 µs) and a 10⁴-point RPM sweep of the same string (target < 20 ms).

use bitbounce_analytic::{frequency_response, steady_state};
use bitbounce_model::{load_str, Model};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

const THREE_SECTIONS: &str = r#"
title = "bench: steel pipe, aluminium pipe, steel collars, shock sub"
[string]
youngs_modulus = "207 GPa"
density = "7850 kg/m^3"
[[string.sections]]
name = "steel pipe"
length = "1500 m"
area = "38 cm^2"
damping = "60 N*s/m^2"
[[string.sections]]
name = "aluminium pipe"
length = "730 m"
area = "65 cm^2"
youngs_modulus = "70 GPa"
density = "2800 kg/m^3"
damping = "40 N*s/m^2"
[[string.sections]]
name = "collars"
length = "250 m"
area = "190 cm^2"
damping = "90 N*s/m^2"
[rig]
mass = "6800 kg"
stiffness = "1.14e7 N/m"
damping = "2000 N*s/m"
[shock_sub]
stiffness = "7e6 N/m"
[bit]
rpm = 120
lobes = 3
amplitude = "1 in"
wob = "150 kN"
[fluid]
density = "1.5 sg"
[simulation]
duration = "1 s"
"#;

fn model() -> Model {
    load_str(THREE_SECTIONS, "bench", &[]).expect("bench config").model
}

fn one_point(c: &mut Criterion) {
    let model = model();
    let omega = model.bit.excitation_angular_frequency();
    c.bench_function("analytic/steady_state_3_sections", |b| {
        b.iter(|| {
            let state = steady_state(black_box(&model), black_box(omega)).expect("steady state");
            black_box(state.amplitude_top() + state.wob().amplitude())
        })
    });
}

fn sweep(c: &mut Criterion) {
    let model = model();
    let rpms: Vec<f64> = (0..10_000).map(|i| 0.02 * f64::from(i)).collect();
    c.bench_function("analytic/rpm_sweep_10000", |b| {
        b.iter(|| black_box(frequency_response(black_box(&model), black_box(&rpms)).expect("sweep")))
    });
}

criterion_group!(benches, one_point, sweep);
criterion_main!(benches);
