//! Config errors. Each names the key (dotted path) or file concerned.

/// Why a config could not be turned into a [`crate::Model`].
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read config file {path}: {source}")]
    Read { path: String, source: std::io::Error },
    #[error("{path}: malformed TOML: {message}")]
    Toml { path: String, message: String },
    #[error("unknown key `{key}`{}; known keys here: {known}", suggestion.as_ref().map(|s| format!(" (did you mean {s}?)")).unwrap_or_default())]
    UnknownKey { key: String, suggestion: Option<String>, known: String },
    #[error("missing key `{key}`: expected {hint}")]
    Missing { key: String, hint: String },
    #[error("`{key}`: {reason}")]
    Invalid { key: String, reason: String },
    #[error("`{key}` = {text:?} is a {found}, expected a {expected} (e.g. {examples})")]
    WrongDimension { key: String, text: String, found: String, expected: String, examples: &'static str },
    #[error("--set {text:?}: {reason}")]
    Override { text: String, reason: String },
}
