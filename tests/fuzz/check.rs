//! What a finished case must satisfy, and running one under a wall and memory bound.

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::cases::Case;

/// Why a successful output is not acceptable: a non-finite number in it, or a `null`
/// without a reason.
pub fn non_finite(stdout: &str) -> Option<String> {
    if let Ok(v) = serde_json::from_str::<serde_json::Value>(stdout) {
        let mut bad = None;
        find_null(&v, "", &mut bad);
        return bad;
    }
    for tok in stdout.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.')) {
        let t = tok.to_ascii_lowercase();
        if t == "nan" || t == "inf" || t == "infinity" {
            return Some(format!("`{tok}` in the text output"));
        }
    }
    None
}

/// JSON `null` stands for a value that does not exist; it is allowed only with its reason:
/// the key listed in the object's `missing` object, or inside a `values` list beside a
/// `missing` list (the conicity methods' amplitudes).
fn find_null(v: &serde_json::Value, path: &str, bad: &mut Option<String>) {
    use serde_json::Value;
    match v {
        Value::Null if bad.is_none() => *bad = Some(format!("null at {path}")),
        Value::Object(m) => {
            let missing = m.get("missing");
            for (k, x) in m {
                let excused = match missing {
                    Some(Value::Array(_)) => k == "values",
                    Some(Value::Object(o)) => x.is_null() && o.contains_key(k),
                    _ => false,
                };
                if !excused {
                    find_null(x, &format!("{path}.{k}"), bad);
                }
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                find_null(x, &format!("{path}[{i}]"), bad);
            }
        }
        _ => {}
    }
}

/// A number of 40 digits or more in a message (huge values must be printed in exponent
/// form).
fn long_number(text: &str) -> Option<&str> {
    text.split(|c: char| !c.is_ascii_digit())
        .find(|t| t.len() >= 40)
}

/// Longest error message accepted [bytes]: a message lists a screen of errors, however
/// many the input has.
pub const MAX_ERROR_BYTES: usize = 16 << 10;

/// Memory limit of each run (virtual memory, KiB).
pub const MEMORY_LIMIT_KIB: u64 = 4 << 20;

/// Run one case in `dir`: its exit code, or why it failed.
pub fn run_case(case: &Case, dir: &Path, timeout: Duration) -> Result<i32, String> {
    std::fs::create_dir_all(dir).unwrap();
    for (name, bytes) in &case.files {
        let p = dir.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(p, bytes).unwrap();
    }
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| match a.strip_prefix('@') {
            Some(f) => dir.join(f).display().to_string(),
            None => a.clone(),
        })
        .collect();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_LIMIT_KIB}; exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_raildyn"))
        .args(&args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("spawn: {e}"))?;
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = out.read_to_end(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err.read_to_end(&mut s);
        s
    });
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| e.to_string())? {
            break s;
        }
        if t0.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("timeout after {timeout:?}"));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stdout = String::from_utf8_lossy(&t_out.join().unwrap()).into_owned();
    let stderr = String::from_utf8_lossy(&t_err.join().unwrap()).into_owned();
    if stderr.contains("panicked") {
        return Err(format!(
            "panic: {}",
            stderr.lines().take(3).collect::<Vec<_>>().join(" | ")
        ));
    }
    if let Some(at) = stderr.find("error:") {
        let message = stderr.len() - at;
        if message > MAX_ERROR_BYTES {
            return Err(format!(
                "an error message of {message} bytes: {}",
                tail(&stderr)
            ));
        }
    }
    if let Some(n) = long_number(&stderr) {
        return Err(format!(
            "a {}-digit number on stderr: {}",
            n.len(),
            tail(&stderr)
        ));
    }
    match status.code() {
        None => Err(format!(
            "killed by a signal ({status}); stderr: {}",
            tail(&stderr)
        )),
        Some(c) if case.must_reject && c != 2 => Err(format!(
            "exit {c} for input outside its range (exit 2 expected); stderr: {}",
            tail(&stderr)
        )),
        Some(0) => non_finite(&stdout).map_or(Ok(0), |w| Err(format!("exit 0 with {w}"))),
        Some(c @ (1 | 2)) => {
            if stderr.contains("raildyn: error:") || stderr.contains("error:") {
                Ok(c)
            } else {
                Err(format!(
                    "exit {c} with no error on stderr: {}",
                    tail(&stderr)
                ))
            }
        }
        Some(c) => Err(format!("exit code {c}; stderr: {}", tail(&stderr))),
    }
}

pub fn tail(s: &str) -> String {
    let s = s.trim();
    let mut cut = s.len().saturating_sub(300);
    while !s.is_char_boundary(cut) {
        cut += 1;
    }
    s[cut..].to_string()
}
