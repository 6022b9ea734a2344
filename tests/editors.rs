//! The VS Code extension's TextMate grammar, tested with
//! `vscode-tmgrammar-test` (npm) on the annotated files in
//! `editors/vscode/test/`. Needs `npm ci` in `editors/vscode/` (`.ci/run`
//! does it); without it the test says so and passes, unless `CI` is set.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;
use std::process::Command;

#[test]
fn the_textmate_grammar_scopes_the_annotated_files() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("editors/vscode");
    if !dir.join("node_modules/vscode-tmgrammar-test").exists() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must run `npm ci` in editors/vscode"
        );
        eprintln!("skipped: run `npm ci` in editors/vscode");
        return;
    }
    let out = Command::new("npm")
        .args(["test", "--silent"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{text}");
    assert_eq!(text.matches("run successfuly").count(), 2, "{text}");
}
