//! Integration tests of the `bitbounce` binary, one module per topic.

mod analytic;
mod bad_input;
mod bounce;
mod check;
mod checkpoint;
mod drilling;
mod energy;
mod export;
mod figures;
mod help;
mod implicit;
mod interrupt;
mod lumped_bounce;
mod operations;
mod output_files;
mod plot;
mod precision;
mod probes;
mod profiles;
mod rgd;
mod rgd_energy;
mod rgd_implicit;
mod rgd_map;
mod rgd_rigid;
mod rgd_torsional;
mod robustness;
mod run;
mod settling;
mod shard;
mod stability;
mod stick_map;
mod summary_units;
mod sweep;
mod sweep_records;
mod torque_drag;
mod torsion;
mod torsion_deviated;
mod units;

use std::path::PathBuf;

/// A shipped config by file name.
pub fn config(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../configs").join(name)
}

/// The text of a shipped config.
pub fn config_text(name: &str) -> String {
    std::fs::read_to_string(config(name)).expect("shipped config")
}

pub fn bitbounce() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("bitbounce").expect("binary built")
}
