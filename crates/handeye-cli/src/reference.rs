//! The command reference `docs/cli.md` is generated from the clap definitions; this test fails
//! when the checked-in file differs from what the definitions give.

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
