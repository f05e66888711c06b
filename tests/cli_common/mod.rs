//! Helpers of the command-line tests: run the binary as a user does, read its JSON.
#![allow(dead_code)]

use serde_json::Value;
use std::io::Write;
use std::process::{Command, Stdio};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_platoon-lab");

/// Runs the CLI with `args`: (status, stdout, stderr).
pub fn cli(args: &[&str]) -> (i32, String, String) {
    run(args, None)
}

/// Runs the CLI with `args` (and `stdin` piped in when given): (status, stdout, stderr).
pub fn run(args: &[&str], stdin: Option<&[u8]>) -> (i32, String, String) {
    run_cmd(Command::new(BIN), args, stdin)
}

/// Runs `cmd` with `args` (and `stdin` piped in when given): (status, stdout, stderr).
pub fn run_cmd(mut cmd: Command, args: &[&str], stdin: Option<&[u8]>) -> (i32, String, String) {
    cmd.args(args)
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("the binary runs");
    if let Some(input) = stdin {
        // The CLI may refuse before reading everything: a broken pipe is fine.
        let _ = child.stdin.take().unwrap().write_all(input);
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The CLI's stdout as one JSON document, asserting exit status 0.
pub fn json(args: &[&str]) -> Value {
    let (code, stdout, stderr) = cli(args);
    assert_eq!(code, 0, "{args:?}: {stderr}");
    serde_json::from_str(&stdout)
        .unwrap_or_else(|e| panic!("{args:?}: not one JSON document ({e}): {stdout}"))
}

/// A refusal: exit 2, one error line naming every word of `words`, no panic; the stderr.
pub fn refused(args: &[&str], words: &[&str]) -> String {
    refused_with(cli(args), args, words)
}

/// [`refused`] on the outcome of a run made otherwise (under `prlimit`, with variables).
pub fn refused_with(out: (i32, String, String), args: &[&str], words: &[&str]) -> String {
    let (code, stdout, stderr) = out;
    assert_eq!(
        code, 2,
        "{args:?}: exit {code}\nstdout {stdout}\nstderr {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(
        stderr.starts_with("platoon-lab: error: "),
        "{args:?}: {stderr}"
    );
    for w in words {
        assert!(stderr.contains(w), "{args:?}: no `{w}` in {stderr}");
    }
    stderr
}
