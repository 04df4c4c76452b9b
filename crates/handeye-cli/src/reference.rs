//! The command reference `docs/cli.md` is generated from the clap definitions; a test fails
//! when the checked-in file differs from what the definitions give. Also: the README and `.ci/run`
//! agree on the test command.

use std::path::PathBuf;

use clap::CommandFactory;

use crate::Cli;

/// The command that rewrites `docs/cli.md` from the definitions.
const REGENERATE: &str = "HANDEYE_REGENERATE_CLI_DOC=1 cargo test -p handeye-cli --bin handeye reference";

/// `docs/cli.md` as the clap definitions give it: clap-markdown's page, without its footer.
fn generated() -> String {
    let options = clap_markdown::MarkdownOptions::new()
        .title("The `handeye` command reference".to_string())
        .show_footer(false);
    let body = clap_markdown::help_markdown_command_custom(&Cli::command(), &options);
    format!(
        "<!-- Generated from the clap definitions of crates/handeye-cli; do not edit by hand.\n     \
         Regenerate: {REGENERATE} -->\n\n{body}"
    )
}

fn path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/cli.md")
}

#[test]
fn checked_in_command_reference_is_current() {
    let want = generated();
    if std::env::var_os("HANDEYE_REGENERATE_CLI_DOC").is_some() {
        std::fs::write(path(), &want).expect("write docs/cli.md");
        return;
    }
    let have = std::fs::read_to_string(path()).unwrap_or_default();
    if have != want {
        let line = have
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .map_or_else(|| "the length".to_string(), |i| format!("line {}", i + 1));
        panic!("docs/cli.md is stale (first difference: {line}); regenerate it with\n  {REGENERATE}");
    }
}

/// The README is a front door: at most 250 lines, its two commands on lines of their own within
/// the first screen, and `.ci/run` runs exactly its test command.
#[test]
fn readme_commands_match_ci() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let ci = std::fs::read_to_string(root.join(".ci/run")).expect(".ci/run");
    let lines: Vec<&str> = readme.lines().collect();
    assert!(lines.len() <= 250, "README.md has {} lines (at most 250)", lines.len());
    for command in ["cargo run --release -- demo", "cargo test --workspace"] {
        assert!(
            lines.iter().take(30).any(|l| *l == command),
            "README.md's first screen lacks the line `{command}`"
        );
    }
    assert!(
        ci.lines().any(|l| l == "cargo test --workspace"),
        ".ci/run does not run the README's test command `cargo test --workspace`"
    );
}
