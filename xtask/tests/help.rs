//! Every `--help` of `cargo xtask` prints its usage and exits 0; a bad flag still exits 2.

use std::process::Command;

fn xtask(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("run the xtask binary")
}

#[test]
fn every_help_exits_zero_and_prints_usage() {
    for args in [
        &["--help"][..],
        &["-h"],
        &["validate", "--help"],
        &["accuracy", "--help"],
        &["peers", "--help"],
        &["peers", "--physics", "--help"],
        &["peers-child", "--help"],
    ] {
        let out = xtask(args);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{args:?}: {} — {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            stdout.to_lowercase().contains("usage"),
            "{args:?}: {stdout}"
        );
    }
}

#[test]
fn partial_runs_are_documented_in_their_help() {
    for (args, flag) in [
        (&["validate", "--help"][..], "--only"),
        (&["accuracy", "--help"], "--quick"),
        (&["peers", "--help"], "--ns"),
        (&["peers", "--physics", "--help"], "--only"),
    ] {
        let stdout = String::from_utf8_lossy(&xtask(args).stdout).into_owned();
        assert!(
            stdout.contains(flag) && stdout.contains("target/xtask/partial"),
            "{args:?}: {stdout}"
        );
    }
}

#[test]
fn a_bad_flag_is_still_an_error() {
    for args in [
        &["validate", "--no-such-flag"][..],
        &["accuracy", "--no-such-flag"],
        &["peers", "--no-such-flag"],
        &["peers", "--physics", "--no-such-flag"],
        &["no-such-command"],
    ] {
        let out = xtask(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}
