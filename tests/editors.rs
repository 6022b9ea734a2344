//! The editors, for real: the VS Code extension's TextMate grammar, tested
//! with `vscode-tmgrammar-test` (npm) on the annotated files in
//! `editors/vscode/test/` (needs `npm ci` in `editors/vscode/`); the
//! book's Neovim snippet in Debian's Neovim against `appraise lsp`.
//! `.ci/run` provides both; without them a test is reported `ignored`,
//! with the reason, unless `CI` is set, where it fails (`common::harness`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::Path;
use std::process::Command;

fn main() -> std::process::ExitCode {
    common::harness::main(&[
        common::harness::Trial {
            name: "the_textmate_grammar_scopes_the_annotated_files",
            needs: || {
                let installed = vscode().join("node_modules/vscode-tmgrammar-test").exists();
                installed.then_some(()).ok_or("run `npm ci` in editors/vscode".into())
            },
            run: the_textmate_grammar_scopes_the_annotated_files,
        },
        common::harness::Trial {
            name: "the_readmes_neovim_snippet_gets_diagnostics_in_real_neovim",
            needs: || {
                let found = Command::new("nvim").arg("--version").output().is_ok();
                found.then_some(()).ok_or("no nvim here".into())
            },
            run: the_readmes_neovim_snippet_gets_diagnostics_in_real_neovim,
        },
    ])
}

/// The VS Code extension's folder.
fn vscode() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("editors/vscode")
}

fn the_textmate_grammar_scopes_the_annotated_files() {
    let dir = vscode();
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

/// The book's Neovim snippet (docs/src/editors.md), as pasted, in the real Neovim (Debian's;
/// `.ci/run` installs it): diagnostics for a `.motive` file and for a
/// behaviour table of a profile; no server for a TOML file elsewhere.
fn the_readmes_neovim_snippet_gets_diagnostics_in_real_neovim() {
    let version = Command::new("nvim").arg("--version").output().unwrap();
    eprintln!(
        "{}",
        String::from_utf8_lossy(&version.stdout).lines().next().unwrap_or("")
    );
    let chapter = std::fs::read_to_string(common::root().join("docs/src/editors.md")).unwrap();
    let after = chapter
        .split_once("```lua\n")
        .expect("the Editors chapter has a Lua snippet")
        .1;
    let snippet = after.split_once("```").unwrap().0;
    let profile = common::profile_copy();
    let init = profile.path().join("init.lua");
    std::fs::write(&init, snippet).unwrap();
    let motive = profile.path().join("motives/greeting.motive");
    common::edit(&motive, "human_present and skeleton", "human_presnt and skeleton");
    let table = profile.path().join("behaviours/motives.toml");
    common::edit(&table, "motive = \"SelfPreservation\"", "motive = \"SelfPreservaton\"");
    let elsewhere = common::tempdir();
    let other = elsewhere.path().join("other.toml");
    std::fs::write(&other, "x = 1\n").unwrap();
    // What Neovim saw, written by a probe once diagnostics came (or 30 s).
    let probe = profile.path().join("probe.lua");
    std::fs::write(
        &probe,
        r#"vim.wait(30000, function() return #vim.diagnostic.get(0) > 0 end, 50)
local out = { "filetype=" .. vim.bo.filetype, "commentstring=" .. vim.bo.commentstring,
  "clients=" .. #vim.lsp.get_active_clients() }
for _, d in ipairs(vim.diagnostic.get(0)) do table.insert(out, (d.lnum + 1) .. ":" .. (d.col + 1) .. " " .. d.message) end
vim.fn.writefile(out, vim.env.PROBE_OUT)
vim.cmd("qa!")"#,
    )
    .unwrap();
    let bin = Path::new(env!("CARGO_BIN_EXE_appraise")).parent().unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let seen = |file: &Path, wait: bool| -> Vec<String> {
        let out = profile.path().join("seen.txt");
        let _ = std::fs::remove_file(&out);
        let probe_cmd = if wait {
            format!("luafile {}", probe.display())
        } else {
            // Nothing to wait for: the file is not in a profile.
            "lua vim.fn.writefile({ 'clients=' .. #vim.lsp.get_active_clients() }, vim.env.PROBE_OUT); vim.cmd('qa!')"
                .to_string()
        };
        let status = Command::new("nvim")
            .args(["--headless", "-n", "-i", "NONE", "-u"])
            .arg(&init)
            .arg(file)
            .args(["-c", &probe_cmd])
            .env("PATH", &path)
            .env("PROBE_OUT", &out)
            .env("XDG_STATE_HOME", profile.path())
            .env("XDG_DATA_HOME", profile.path())
            .current_dir(elsewhere.path())
            .status()
            .unwrap();
        assert!(status.success(), "nvim failed on {}", file.display());
        std::fs::read_to_string(&out)
            .unwrap_or_default()
            .lines()
            .map(str::to_string)
            .collect()
    };
    let m = seen(&motive, true);
    assert!(m.contains(&"filetype=motive".to_string()), "{m:?}");
    assert!(m.contains(&"commentstring=// %s".to_string()), "{m:?}");
    // Where the typo is (line:column, from 1), whatever the profile's text.
    let edited = std::fs::read_to_string(&motive).unwrap();
    let at = edited
        .lines()
        .enumerate()
        .find_map(|(i, l)| l.find("human_presnt").map(|c| format!("{}:{}", i + 1, c + 1)))
        .unwrap();
    assert!(
        m.iter()
            .any(|l| l.starts_with(&format!("{at} unknown name `human_presnt`"))),
        "no diagnostic at {at} for the motive file: {m:?}"
    );
    let t = seen(&table, true);
    assert!(
        t.iter().any(|l| l.contains("unknown motive `SelfPreservaton`")),
        "no diagnostic for the behaviour table: {t:?}"
    );
    let o = seen(&other, false);
    assert_eq!(o, ["clients=0"], "a server started for a TOML file outside a profile");
}
