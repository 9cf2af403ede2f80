//! Helpers shared by the integration tests that run the `bristlebot` binary: run it with
//! arguments, and read what it prints (one JSON object, CSV, a one-line error).
#![allow(dead_code)]

pub mod coverage_sample;
pub mod friction_coverage;

use serde_json::Value;
use std::ffi::OsStr;
use std::process::{Command, Output};

/// The binary's output for `args` (a backtrace on stderr should it panic).
pub fn run<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bristlebot"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs")
}

/// The binary's stdout for `args`, which must succeed.
pub fn stdout<S: AsRef<OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("stdout is UTF-8")
}

/// The one JSON object the binary prints for `args`, which must succeed.
pub fn json<S: AsRef<OsStr> + std::fmt::Debug>(args: &[S]) -> Value {
    serde_json::from_str(&stdout(args)).expect("stdout is one JSON object")
}

/// The one-line error of a command that must fail with exit status 2.
pub fn error<S: AsRef<OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let out = run(args);
    assert_eq!(out.status.code(), Some(2), "{args:?} should fail");
    let err = String::from_utf8(out.stderr).expect("stderr is UTF-8");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    err
}

/// A CSV's lines after its comment lines (`#`): the header and the rows, split at commas.
pub fn csv_table(csv: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}
