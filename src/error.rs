//! Error types shared by every layer that reads user input.
//!
//! An [`InputError`] names the file, the field (a dotted path such as
//! `bump_stop[1].gap`) and what is wrong with it. The command-line front end maps
//! any `InputError` in an error chain to exit code 2 ("bad input"); every other
//! failure exits with 1.

use std::fmt;

/// Bad user input: a file, a field inside it and the reason it was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct InputError {
    /// The file (or `<embedded:...>` / `<command line>`) the input came from.
    pub file: String,
    /// Dotted path of the offending field, empty when the whole file is at fault.
    pub field: String,
    /// What is wrong, in words a user can act on.
    pub reason: String,
}

impl InputError {
    /// Build an input error from its three parts.
    pub fn new(
        file: impl Into<String>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            file: file.into(),
            field: field.into(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let reason = readable_numbers(&self.reason);
        if self.field.is_empty() {
            write!(f, "{}: {reason}", self.file)
        } else {
            write!(f, "{}: field `{}`: {reason}", self.file, self.field)
        }
    }
}

/// Decimal numbers of [`LONG_NUMBER_DIGITS`] digits or more in a message (a value such as
/// 1e300 or 5e-324 formatted with `{}`) rewritten in exponent form by [`fmt_num`], so that
/// no message prints hundreds of digits whatever formatted it.
pub fn readable_numbers(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut k = 0;
    while k < chars.len() {
        let starts = chars[k].is_ascii_digit()
            || (chars[k] == '-' && chars.get(k + 1).is_some_and(char::is_ascii_digit));
        let after_word = k > 0 && (chars[k - 1].is_alphanumeric() || chars[k - 1] == '.');
        if !starts || after_word {
            out.push(chars[k]);
            k += 1;
            continue;
        }
        let mut end = k + 1;
        while end < chars.len() && chars[end].is_ascii_digit() {
            end += 1;
        }
        if end + 1 < chars.len() && chars[end] == '.' && chars[end + 1].is_ascii_digit() {
            end += 1;
            while end < chars.len() && chars[end].is_ascii_digit() {
                end += 1;
            }
        }
        let token: String = chars[k..end].iter().collect();
        let digits = token.chars().filter(char::is_ascii_digit).count();
        match token.parse::<f64>() {
            Ok(v) if digits >= LONG_NUMBER_DIGITS => out.push_str(&fmt_num(v)),
            _ => out.push_str(&token),
        }
        k = end;
    }
    out
}

/// Digits from which [`readable_numbers`] rewrites a number (an f64 has 17 significant
/// digits; a longer decimal is padding with zeros).
pub const LONG_NUMBER_DIGITS: usize = 20;

/// Every failure the library reports, one typed enum: bad input, a model that cannot be
/// assembled, a solver or analysis that could not finish, a file that cannot be read or
/// written. Each module's own error converts into it with `?`; [`Error::is_input`] tells
/// bad input (exit code 2 in the command line) from everything else.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad user input: the file, the field and what is wrong, one entry per problem.
    #[error(transparent)]
    Input(#[from] InputErrors),
    /// The model could not be assembled into a system.
    #[error(transparent)]
    Assembly(#[from] crate::system::AssemblyError),
    /// The time integrator or a static solve could not finish.
    #[error(transparent)]
    Solve(#[from] crate::solver::SolveError),
    /// A run could not start.
    #[error(transparent)]
    Run(#[from] crate::analysis::running::RunError),
    /// A critical-speed search failed.
    #[error(transparent)]
    Search(#[from] crate::analysis::stability::SearchError),
    /// The eigen analysis failed.
    #[error(transparent)]
    Eigen(#[from] crate::analysis::eigen::EigenError),
    /// The slant (twist) study failed.
    #[error(transparent)]
    Slant(#[from] crate::analysis::slant::SlantError),
    /// The wheel-rail contact geometry could not be solved.
    #[error(transparent)]
    Geometry(#[from] crate::contact::geometry::GeometryError),
    /// No Hertz solution for the contact curvatures.
    #[error(transparent)]
    Hertz(#[from] crate::contact::hertz::HertzError),
    /// An analysis that could not finish for a reason of its own (`what` names the analysis).
    #[error("{what}: {reason}")]
    Analysis {
        /// The analysis or stage that failed (`"curving run"`, `"stability study"`).
        what: String,
        /// Why, in words a user can act on.
        reason: String,
    },
    /// A file that could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The operating system's error.
        source: std::io::Error,
    },
}

impl Error {
    /// An [`Error::Analysis`] from the failing analysis and the reason.
    pub fn analysis(what: impl Into<String>, reason: impl fmt::Display) -> Self {
        Self::Analysis {
            what: what.into(),
            reason: reason.to_string(),
        }
    }

    /// An [`Error::Io`] on `path`.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }

    /// True when the error is bad user input (directly or wrapped by a module's error).
    pub fn is_input(&self) -> bool {
        use crate::analysis::{running::RunError, slant::SlantError};
        matches!(
            self,
            Self::Input(_) | Self::Run(RunError::Input(_)) | Self::Slant(SlantError::Input(_))
        )
    }
}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Self::Input(InputErrors(vec![e]))
    }
}

impl From<InputError> for InputErrors {
    fn from(e: InputError) -> Self {
        Self(vec![e])
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Several input errors found in one pass (validation collects all before failing).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct InputErrors(pub Vec<InputError>);

/// The first 12 characters of an identifier (a hash, a commit) for a message, cut on a
/// character boundary whatever the text read from a file holds.
pub fn short_id(id: &str) -> &str {
    id.char_indices().nth(12).map_or(id, |(i, _)| &id[..i])
}

/// Input errors a message lists one by one; the rest are counted (a data file with a
/// million bad rows gives a message of a screen, not of megabytes).
pub const LISTED_INPUT_ERRORS: usize = 20;

impl fmt::Display for InputErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, e) in self.0.iter().take(LISTED_INPUT_ERRORS).enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        let more = self.0.len().saturating_sub(LISTED_INPUT_ERRORS);
        if more > 0 {
            write!(
                f,
                "\n… and {more} more input error{} of the same pass",
                if more == 1 { "" } else { "s" }
            )?;
        }
        Ok(())
    }
}

/// TOML text read from `source` deserialised as `T`: a syntax error or a schema error (an
/// unknown key, a wrong type, with the field path) as an input error with its line and
/// column ([`toml_error`]).
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
) -> Result<T, InputErrors> {
    let de = toml::Deserializer::parse(text).map_err(|e| toml_error(source, text, &e, ""))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        toml_error(source, text, e.inner(), &path)
    })
}

/// A TOML parse or schema error as an input error: the message with its line and column
/// in `text`, and the field path (`.` for the whole file).
pub fn toml_error(source: &str, text: &str, e: &toml::de::Error, path: &str) -> InputErrors {
    let location = e
        .span()
        .map(|s| {
            let before = &text[..s.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!(" (line {line}, column {col})")
        })
        .unwrap_or_default();
    let field = if path == "." { "" } else { path };
    InputErrors(vec![InputError::new(
        source,
        field,
        format!("{}{location}", e.message().trim()),
    )])
}

/// Line, column and the offending byte of the first invalid UTF-8 byte at `valid` in
/// `bytes`, as an input error on `source`.
pub fn utf8_error(bytes: &[u8], valid: usize, source: &str) -> InputError {
    let ok = &bytes[..valid];
    let line = 1 + ok.iter().filter(|&&b| b == b'\n').count();
    let col = 1 + ok.len() - ok.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    InputError::new(
        source,
        format!("line {line}"),
        format!(
            "byte 0x{:02x} at column {col} (byte offset {valid}) is not valid UTF-8; save the file as UTF-8 or ASCII",
            bytes[valid]
        ),
    )
}

/// A number for a message: plain for ordinary magnitudes, exponent form for very large or
/// very small ones (never hundreds of digits), `NaN`/`inf` as such.
pub fn fmt_num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Largest text input file read [bytes] (model, study and track files are kilobytes).
pub const MAX_TEXT_FILE_BYTES: u64 = 16 << 20;

/// Read a UTF-8 text file of at most [`MAX_TEXT_FILE_BYTES`]; a read error, an oversized
/// file or invalid UTF-8 (with its line, column and byte offset) is an input error.
pub fn read_text_file(path: &std::path::Path, source: &str) -> Result<String, InputError> {
    use std::io::Read;
    let f = std::fs::File::open(path)
        .map_err(|e| InputError::new(source, "", format!("cannot read the file: {e}")))?;
    let mut bytes = Vec::new();
    f.take(MAX_TEXT_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| InputError::new(source, "", format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > MAX_TEXT_FILE_BYTES {
        return Err(InputError::new(
            source,
            "",
            format!("the file is larger than {} MiB", MAX_TEXT_FILE_BYTES >> 20),
        ));
    }
    String::from_utf8(bytes)
        .map_err(|e| utf8_error(e.as_bytes(), e.utf8_error().valid_up_to(), source))
}

#[cfg(test)]
mod tests {
    /// Catches a message that prints a huge or tiny value as hundreds of digits: they are
    /// rewritten in exponent form, ordinary numbers, versions and names are left alone.
    #[test]
    fn long_numbers_in_messages_are_rewritten() {
        let huge = format!("got {}", 1e300);
        assert_eq!(readable_numbers(&huge), "got 1e300");
        let tiny = format!("got {} m/s", -5e-324);
        assert_eq!(readable_numbers(&tiny), "got -5e-324 m/s");
        let plain = "got 0.30000000000000004 and 12.5 (raildyn 0.1.0, case17719, s_m[47])";
        assert_eq!(readable_numbers(plain), plain);
        let e = InputError::new("f.toml", "x", format!("must be > 0, got {}", -1e100));
        assert_eq!(e.to_string(), "f.toml: field `x`: must be > 0, got -1e100");
    }

    use super::*;

    /// Catches an identifier cut inside a character (a panic) or to the wrong length.
    #[test]
    fn short_ids_cut_on_characters() {
        assert_eq!(short_id("0123456789abcdef"), "0123456789ab");
        assert_eq!(short_id("abc"), "abc");
        assert_eq!(short_id(""), "");
        assert_eq!(short_id("ééééééééééééé"), "éééééééééééé");
    }

    /// Catches a message that lists every error of a huge pass, or that counts the
    /// errors it did list: the first [`LISTED_INPUT_ERRORS`] are shown, the rest counted.
    #[test]
    fn long_error_lists_are_cut_and_counted() {
        let errs = |n: usize| {
            InputErrors(
                (0..n)
                    .map(|k| InputError::new("f.csv", format!("s_m[{k}]"), "bad"))
                    .collect(),
            )
            .to_string()
        };
        let all = errs(LISTED_INPUT_ERRORS);
        assert_eq!(all.lines().count(), LISTED_INPUT_ERRORS);
        assert!(!all.contains("more"));
        let one_more = errs(LISTED_INPUT_ERRORS + 1);
        assert_eq!(one_more.lines().count(), LISTED_INPUT_ERRORS + 1);
        assert!(one_more.ends_with("… and 1 more input error of the same pass"));
        assert!(!one_more.contains(&format!("s_m[{LISTED_INPUT_ERRORS}]")));
        assert!(errs(5000).len() < 2 * all.len());
    }

    /// Catches an input error that loses its file and field, or a solver failure that
    /// counts as bad input, on the way into the library's one error type.
    #[test]
    fn library_error_keeps_input_and_tells_it_apart() {
        let e: Error = InputError::new("m.toml", "body[0].mass", "must be positive").into();
        assert!(e.is_input());
        assert_eq!(
            e.to_string(),
            "m.toml: field `body[0].mass`: must be positive"
        );
        let run: Error = crate::analysis::running::RunError::Input(InputErrors(vec![])).into();
        assert!(run.is_input());
        let solve: Error = crate::solver::SolveError {
            t: 0.5,
            element: None,
            reason: "step size too small".into(),
        }
        .into();
        assert!(!solve.is_input());
        assert!(solve.to_string().contains("t = 0.500000 s"));
        let io = Error::io("out/x.csv", std::io::Error::other("disk full"));
        assert_eq!(io.to_string(), "out/x.csv: disk full");
        assert!(!Error::analysis("curving run", "no equilibrium").is_input());
    }

    /// Catches a Display that drops the field path, which users need to find the mistake.
    #[test]
    fn display_names_file_field_and_reason() {
        let e = InputError::new("m.toml", "body[2].mass", "must be positive, got -3");
        assert_eq!(
            e.to_string(),
            "m.toml: field `body[2].mass`: must be positive, got -3"
        );
    }
}
