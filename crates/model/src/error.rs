//! Config errors. Each names the key (dotted path) or file concerned.

/// Why a config could not be turned into a [`crate::Model`].
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read config file {path}: {reason}")]
    Read { path: String, reason: String },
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
    /// Every problem of a config, each naming its key, reported at once.
    #[error("{} problems in the config:\n  {}", .0.len(), .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n  "))]
    Several(Vec<ConfigError>),
}

impl ConfigError {
    /// The single problems this error holds (itself, or those of [`ConfigError::Several`]).
    pub fn problems(&self) -> Vec<&ConfigError> {
        match self {
            ConfigError::Several(all) => all.iter().collect(),
            one => vec![one],
        }
    }

    /// One error for `all` (which must not be empty): itself when alone.
    pub fn from_all(mut all: Vec<ConfigError>) -> ConfigError {
        if all.len() == 1 {
            all.remove(0)
        } else {
            ConfigError::Several(all)
        }
    }
}

/// Every problem found while reading a config, so that all of them are
/// reported in one go: a reader keeps going past a bad value with the
/// value left out.
#[derive(Debug, Default)]
pub(crate) struct Problems(std::cell::RefCell<Vec<ConfigError>>);

impl Problems {
    /// The value of `result`, or `None` with its error kept (an unknown
    /// key reported twice, as a typo of a missing key and as left over, is
    /// kept once, as last reported).
    pub fn keep<T>(&self, result: Result<T, ConfigError>) -> Option<T> {
        match result {
            Ok(value) => Some(value),
            Err(ConfigError::Several(all)) => {
                for error in all {
                    self.keep(Err::<(), _>(error));
                }
                None
            }
            Err(error) => {
                let mut kept = self.0.borrow_mut();
                let seen = |e: &ConfigError| match (e, &error) {
                    (ConfigError::UnknownKey { key: a, .. }, ConfigError::UnknownKey { key: b, .. }) => a == b,
                    _ => e.to_string() == error.to_string(),
                };
                match kept.iter().position(seen) {
                    // The later report of an unknown key lists every known key of its table.
                    Some(i) => kept[i] = error,
                    None => kept.push(error),
                }
                None
            }
        }
    }

    /// How many problems were found so far.
    pub fn count(&self) -> usize {
        self.0.borrow().len()
    }

    /// `value` when nothing was found, else every problem (a value left
    /// out with no problem kept would be the reader's slip, named by `key`).
    pub fn finish<T>(self, value: Option<T>, key: &str) -> Result<T, ConfigError> {
        self.into_result()?;
        value.ok_or_else(|| ConfigError::Invalid { key: key.into(), reason: "could not be read".into() })
    }

    /// `Ok` when nothing was found, else every problem.
    pub fn into_result(self) -> Result<(), ConfigError> {
        let all = self.0.into_inner();
        if all.is_empty() {
            Ok(())
        } else {
            Err(ConfigError::from_all(all))
        }
    }
}
