//! `bitbounce completions SHELL` and the hidden `bitbounce man`: the shell
//! completion scripts (clap_complete) and the manual pages (clap_mangen),
//! both generated from the binary's own argument definitions, so they never
//! drift from `--help`. `make install` writes them next to the binary.

use crate::failure::{Classify, Failure};
use anyhow::{anyhow, Context};
use std::io::Write;
use std::path::Path;

/// Writes the completion script of `shell` for `command` to standard output.
pub fn completions(mut command: clap::Command, shell: clap_complete::Shell) -> Result<(), Failure> {
    let name = command.get_name().to_owned();
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut command, name, &mut script);
    write_stdout(&script)
}

/// The manual pages of `command`: its own (`bitbounce.1`) and one per visible
/// subcommand (`bitbounce-run.1`, …), as (file name, roff text).
pub fn man_pages(command: &clap::Command) -> Result<Vec<(String, Vec<u8>)>, Failure> {
    let mut command = command.clone();
    command.build();
    let name = command.get_name().to_owned();
    let mut pages = vec![(format!("{name}.1"), render(command.clone())?)];
    for sub in command.get_subcommands().filter(|s| !s.is_hide_set() && s.get_name() != "help") {
        let page_name = format!("{name}-{}", sub.get_name());
        // The page's NAME and SYNOPSIS say `bitbounce-run`, as man(1) finds it.
        let sub = sub.clone().name(page_name.clone()).bin_name(format!("{name} {}", sub.get_name()));
        pages.push((format!("{page_name}.1"), render(sub)?));
    }
    Ok(pages)
}

fn render(command: clap::Command) -> Result<Vec<u8>, Failure> {
    let mut page = Vec::new();
    clap_mangen::Man::new(command).render(&mut page).context("rendering a manual page").runtime()?;
    Ok(page)
}

/// `bitbounce man`: the main page on standard output, or every page into
/// `dir` (existing pages are replaced only with `overwrite`; none is written
/// when one would be refused).
pub fn man(command: &clap::Command, dir: Option<&Path>, overwrite: bool) -> Result<(), Failure> {
    let pages = man_pages(command)?;
    let Some(dir) = dir else {
        return write_stdout(&pages[0].1);
    };
    if !dir.is_dir() {
        return Err(anyhow!("--output-dir {}: no such directory", dir.display())).bad_input();
    }
    if !overwrite {
        if let Some((name, _)) = pages.iter().find(|(name, _)| dir.join(name).exists()) {
            return Err(anyhow!("{} exists; give --overwrite to replace the pages", dir.join(name).display()))
                .bad_input();
        }
    }
    for (name, text) in &pages {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display())).runtime()?;
    }
    outln!("{} manual pages written to {}", pages.len(), dir.display());
    Ok(())
}

fn write_stdout(bytes: &[u8]) -> Result<(), Failure> {
    let mut stdout = std::io::stdout().lock();
    if let Err(error) = stdout.write_all(bytes) {
        crate::output::stdout_failed(&error);
    }
    Ok(())
}
