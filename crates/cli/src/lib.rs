//! The `bitbounce` command line as a library: the commands, and the
//! pipeline they wire together (config → model → mesh → integrator →
//! coupling → store). The binary in `main.rs` only parses arguments and maps
//! failures to exit codes; benches and tests call the same code.

#[macro_use]
pub mod output;

pub mod checkpoint;
pub mod commands;
pub mod failure;
pub mod hints;
pub mod interrupt;
pub mod output_file;
pub mod prepare;
pub mod probes;
pub mod progress;
pub mod recorder;
pub mod simulation;
pub mod summary;
pub mod sweep;
pub mod units;
pub mod validation;

/// The root attributes every file bitbounce writes carries: software,
/// version and the fully resolved config.
pub fn root_attributes(config: &str) -> bitbounce_store::RootAttributes {
    bitbounce_store::RootAttributes {
        software: "bitbounce".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        config: config.into(),
    }
}

/// [`root_attributes`] as attribute pairs (for checkpoint files).
pub fn root_attribute_list(config: &str) -> Vec<(String, bitbounce_store::AttrValue)> {
    let root = root_attributes(config);
    [("software", root.software), ("version", root.version), ("config", root.config)]
        .into_iter()
        .map(|(name, value)| (name.to_string(), bitbounce_store::AttrValue::Str(value)))
        .collect()
}
