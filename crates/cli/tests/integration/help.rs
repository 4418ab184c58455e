//! Help, completions and manual pages: every `--help` and `-h` text whole
//! (no line breaking off mid-sentence, as `plot --help` once did at "`--list`
//! shows a file's"), and `make install PREFIX=…` putting the binary, man
//! pages and completion scripts where man(1) and bash find them.

use super::bitbounce;
use std::path::Path;
use std::process::Command;

/// Words a sentence cannot end on.
const OPEN_WORDS: [&str; 34] = [
    "a", "an", "the", "of", "to", "in", "on", "at", "by", "for", "with", "and", "or", "from", "as", "is", "its",
    "their", "each", "every", "than", "per", "between", "into", "whose", "which", "that", "be", "are", "not", "no",
    "but", "if", "when",
];

/// Why `line` looks cut off mid-sentence, if it does.
fn broken(line: &str) -> Option<&'static str> {
    let mut text = line.trim_end();
    // clap's own suffixes, which follow the (trimmed) help sentence.
    for suffix in ["[default: ", "[possible values: ", "[aliases: "] {
        if let Some(at) = text.rfind(suffix) {
            text = text[..at].trim_end();
        }
    }
    if text.is_empty() {
        return None;
    }
    // Section headers ("Options:", "Possible values:") end with a colon by design.
    let header = !line.starts_with(' ') && text.ends_with(':');
    if !header && text.ends_with([',', ':', ';', '(', '—', '-', '/', '·']) {
        return Some("ends on punctuation that continues");
    }
    let last = text.rsplit(' ').next().unwrap_or("").trim_matches(|c: char| "`'\"".contains(c)).to_lowercase();
    if last.ends_with("'s") {
        return Some("ends on a possessive");
    }
    if OPEN_WORDS.contains(&last.as_str()) {
        return Some("ends on a word that needs a continuation");
    }
    if text.matches('`').count() % 2 == 1 {
        return Some("has an unclosed backtick");
    }
    if text.matches('(').count() != text.matches(')').count() {
        return Some("has unbalanced parentheses");
    }
    None
}

#[test]
fn the_checker_catches_the_old_plot_help() {
    let old = "  -w, --what <WHAT>  What to plot. Modes: campbell. `--list` shows a file's";
    assert!(broken(old).is_some());
    assert!(broken("  --from <T>   Start of the time window of a run, s").is_none());
    assert!(broken("      --units <UNITS>  Units of the axes (kN, mm) [default: si]").is_none());
    assert!(broken("  -n, --count <COUNT>  Number of the").is_some());
    assert!(broken("Options:").is_none());
}

fn stdout(args: &[&str]) -> String {
    let output = bitbounce().args(args).output().expect("bitbounce runs");
    assert!(output.status.success(), "bitbounce {args:?}: {}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8(output.stdout).expect("UTF-8 help")
}

/// The subcommands `bitbounce --help` lists (and the hidden `man`).
fn subcommands() -> Vec<String> {
    let help = stdout(&["--help"]);
    let listed = help.lines().skip_while(|l| !l.starts_with("Commands:")).skip(1).take_while(|l| l.starts_with(' '));
    let mut names: Vec<String> =
        listed.filter_map(|l| l.split_whitespace().next().map(str::to_owned)).filter(|name| name != "help").collect();
    names.push("man".into());
    names
}

#[test]
fn every_help_text_is_whole() {
    let commands = subcommands();
    for expected in ["run", "check", "plot", "sweep", "torque-drag", "completions"] {
        assert!(commands.iter().any(|c| c == expected), "{expected} in {commands:?}");
    }
    let mut problems = Vec::new();
    let mut texts =
        vec![("bitbounce --help".to_owned(), stdout(&["--help"])), ("bitbounce -h".into(), stdout(&["-h"]))];
    for command in &commands {
        for flag in ["--help", "-h"] {
            texts.push((format!("bitbounce {command} {flag}"), stdout(&[command, flag])));
        }
    }
    for (invocation, text) in &texts {
        for line in text.lines() {
            if let Some(why) = broken(line) {
                problems.push(format!("{invocation}: {why}: {line:?}"));
            }
        }
    }
    assert!(problems.is_empty(), "help lines cut off:\n{}", problems.join("\n"));
}

fn tool(name: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {name}")]).output().is_ok_and(|o| o.status.success())
}

#[test]
fn make_install_puts_binary_man_pages_and_completions_under_prefix() {
    if !tool("make") {
        eprintln!("skipped: no make");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("prefix");
    let bin = assert_cmd::cargo::cargo_bin("bitbounce");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // CARGO=true: the binary under test is installed as built, not rebuilt.
    let output = Command::new("make")
        .arg("-C")
        .arg(&repo)
        .arg("install")
        .arg(format!("PREFIX={}", prefix.display()))
        .arg(format!("BIN={}", bin.display()))
        .arg("CARGO=true")
        .output()
        .unwrap();
    assert!(output.status.success(), "make install: {}", String::from_utf8_lossy(&output.stderr));

    let installed = prefix.join("bin/bitbounce");
    let version = Command::new(&installed).arg("--version").output().unwrap();
    assert!(String::from_utf8_lossy(&version.stdout).starts_with("bitbounce "));

    let man1 = prefix.join("share/man/man1");
    for command in subcommands().iter().filter(|c| *c != "man") {
        assert!(man1.join(format!("bitbounce-{command}.1")).is_file(), "page of {command}");
    }
    assert!(!man1.join("bitbounce-man.1").exists(), "the hidden man command has no page");
    let page = std::fs::read_to_string(man1.join("bitbounce.1")).unwrap();
    assert!(page.contains(".TH bitbounce 1") && page.contains("bitbounce\\-plot(1)"));
    if tool("groff") {
        // -k: preconv (the pages hold UTF-8: …, ×, ²); -ww -z: every warning, no output.
        let pages: Vec<_> = std::fs::read_dir(&man1).unwrap().map(|e| e.unwrap().path()).collect();
        let out = Command::new("groff").args(["-k", "-man", "-Tutf8", "-ww", "-z"]).args(&pages).output().unwrap();
        assert!(out.status.success() && out.stderr.is_empty(), "groff: {}", String::from_utf8_lossy(&out.stderr));
    }
    if tool("man") {
        let out = Command::new("man")
            .arg("-l")
            .arg(man1.join("bitbounce-plot.1"))
            .env("MANPAGER", "cat")
            .env("MANWIDTH", "100")
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "man -l: {}", String::from_utf8_lossy(&out.stderr));
        assert!(text.contains("--list") && text.contains("shows what each file has"), "{text}");
    }

    let bash = prefix.join("share/bash-completion/completions/bitbounce");
    let script = format!(
        "source {} && complete -p bitbounce && COMP_WORDS=(bitbounce pl) && COMP_CWORD=1 && \
         _bitbounce bitbounce pl bitbounce && echo \"words: ${{COMPREPLY[*]}}\"",
        bash.display()
    );
    let out = Command::new("bash").args(["--norc", "-c", &script]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "bash: {}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("-F _bitbounce bitbounce"), "{text}");
    assert!(text.contains("words: plot"), "`bitbounce pl<TAB>` completes to plot: {text}");
    let zsh = std::fs::read_to_string(prefix.join("share/zsh/site-functions/_bitbounce")).unwrap();
    assert!(zsh.starts_with("#compdef bitbounce"));
    let fish = std::fs::read_to_string(prefix.join("share/fish/vendor_completions.d/bitbounce.fish")).unwrap();
    assert!(fish.contains("complete -c bitbounce"));
}

#[test]
fn man_refuses_to_overwrite_pages_without_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    bitbounce().args(["man", "--output-dir"]).arg(dir.path()).assert().success();
    let page = dir.path().join("bitbounce-run.1");
    std::fs::write(&page, "mine").unwrap();
    let assert = bitbounce().args(["man", "--output-dir"]).arg(dir.path()).assert().code(2);
    assert!(String::from_utf8_lossy(&assert.get_output().stderr).contains("--overwrite"));
    assert_eq!(std::fs::read_to_string(&page).unwrap(), "mine");
    bitbounce().args(["man", "--output-dir"]).arg(dir.path().join("absent")).assert().code(2);
}
