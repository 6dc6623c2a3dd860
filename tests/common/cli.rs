//! Helpers of the command-line tests: the binary, a fresh scratch directory, the text of a
//! stream, a successful JSON run. Each test crate uses a subset.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// The `raildyn` binary of this build.
pub fn raildyn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_raildyn"))
}

/// An empty scratch directory `name`, unique to this test process.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("raildyn-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Standard error of a finished command.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Run raildyn with `args`, assert it succeeded, and parse its standard output as JSON.
pub fn json_ok(args: &[&str]) -> serde_json::Value {
    let out = raildyn().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Assert that `raildyn <command> <flag> <value>` is an input error (exit 2) whose message
/// names `flag`, for every value.
pub fn rejects(command: &str, flag: &str, values: &[&str]) {
    for v in values {
        let out = raildyn().args([command, flag, v]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{command} {flag} {v}");
        assert!(
            stderr(&out).contains(flag),
            "{command} {flag} {v}: {}",
            stderr(&out)
        );
    }
}
