//! `Config`: a loaded, checked config (the model and its resolved TOML),
//! from a file or from TOML text, with `--set` overrides.

use crate::errors::to_py;
use bitbounce::failure::{Classify, Failure};
use bitbounce::prepare::{prepare_loaded_with, PrepareOptions, Prepared};
use bitbounce_model::{load_file, load_str_in, LoadedConfig};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

/// A checked config: the model and its fully resolved TOML.
#[pyclass(module = "bitbounce._bitbounce", frozen)]
pub struct Config {
    pub loaded: LoadedConfig,
    /// The file it was read from (`None`: TOML text), for the output checks
    /// (an output file is never one of the config's inputs).
    pub source: Option<PathBuf>,
    /// The overrides applied, `KEY=VALUE`.
    pub overrides: Vec<String>,
}

impl Config {
    /// Meshes and plans it as `run` and `check` do.
    pub fn prepare(&self, force: bool) -> Result<Prepared, Failure> {
        prepare_loaded_with(self.loaded.clone(), PrepareOptions { force, ..PrepareOptions::default() })
    }

    /// The files the config reads (itself and a survey), which an output
    /// file must not be.
    pub fn inputs(&self) -> Vec<PathBuf> {
        self.source.as_deref().map(bitbounce::output_file::config_inputs).unwrap_or_default()
    }
}

#[pymethods]
impl Config {
    /// The fully resolved config (overrides applied, a survey and schedule
    /// embedded) as TOML text: what a run file stores as its `config`.
    fn to_toml(&self) -> String {
        self.loaded.resolved.clone()
    }

    /// The config's `title`.
    #[getter]
    fn title(&self) -> String {
        self.loaded.model.title.clone()
    }

    /// The file it was read from, or None for TOML text.
    #[getter]
    fn source(&self) -> Option<PathBuf> {
        self.source.clone()
    }

    /// The `KEY=VALUE` overrides applied.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// `bitbounce check CONFIG --json` as JSON text.
    #[pyo3(signature = (force = false))]
    fn check_json(&self, py: Python<'_>, force: bool) -> PyResult<String> {
        let prepared = py.detach(|| self.prepare(force)).map_err(to_py)?;
        py.detach(|| bitbounce::commands::check::report_text(&prepared)).map_err(to_py)
    }
}

/// Reads a config file with `--set` overrides.
#[pyfunction]
#[pyo3(signature = (path, overrides = Vec::new()))]
pub fn load_path(path: PathBuf, overrides: Vec<String>) -> PyResult<Config> {
    let loaded = load_file(&path, &overrides).bad_input().map_err(to_py)?;
    Ok(Config { loaded, source: Some(path), overrides })
}

/// Parses TOML text with `--set` overrides; files it names are relative to `base`.
#[pyfunction]
#[pyo3(signature = (text, base = PathBuf::new(), overrides = Vec::new()))]
pub fn load_text(text: &str, base: PathBuf, overrides: Vec<String>) -> PyResult<Config> {
    let loaded = load_str_in(text, "<config text>", Path::new(&base), &overrides).bad_input().map_err(to_py)?;
    Ok(Config { loaded, source: None, overrides })
}
