//! Errors of `.cfg` parsing and device validation, each naming the line and the field.

use std::path::PathBuf;

/// What is wrong with one `.cfg` line or with the configuration as a whole.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CfgErrorKind {
    /// A command has the wrong number of arguments.
    #[error("expected {expected} arguments, got {got}")]
    ArgCount {
        /// Arguments the device requires.
        expected: usize,
        /// Arguments found.
        got: usize,
    },
    /// A command has too few arguments, with what the missing one is for.
    #[error("expected {expected} arguments, got {got}: {hint}")]
    ArgCountHint {
        /// Arguments the device requires.
        expected: usize,
        /// Arguments found.
        got: usize,
        /// What to do.
        hint: String,
    },
    /// A command has more arguments than the device accepts.
    #[error("expected {expected} arguments, got {got} (first extra: '{first_extra}')")]
    ExtraArgs {
        /// Arguments the device requires.
        expected: usize,
        /// Arguments found.
        got: usize,
        /// The first token beyond the expected ones.
        first_extra: String,
    },
    /// A tab in a command line: the device separates tokens by spaces only.
    #[error("tab at column {column} is not a token separator on the device (use spaces)")]
    Tab {
        /// 1-based byte column of the first tab.
        column: usize,
    },
    /// A token is not a number of the required kind.
    #[error("expected {expected}, got '{token}'")]
    BadNumber {
        /// What was expected ("an integer", "a number").
        expected: &'static str,
        /// The offending token.
        token: String,
    },
    /// A value is outside what the device accepts.
    #[error("{0}")]
    OutOfRange(String),
    /// A required command is absent.
    #[error("missing required command")]
    Missing,
    /// A feature the simulator does not model.
    #[error("{0}")]
    Unsupported(String),
    /// A line longer than the device's 256-byte buffer or with more than 40 tokens.
    #[error("{0}")]
    LineTooLong(String),
    /// The file could not be read.
    #[error("cannot read file: {0}")]
    Io(String),
}

/// A `.cfg` error with its location: file (when known), 1-based line (0 = whole file), command and field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct CfgError {
    /// The file, when the config came from one.
    pub path: Option<PathBuf>,
    /// 1-based line number; 0 when the error concerns no single line.
    pub line: usize,
    /// The command name (e.g. `profileCfg`).
    pub command: String,
    /// The field name as TI's documentation spells it (e.g. `freqSlopeConst`), or empty.
    pub field: String,
    /// What is wrong.
    pub kind: CfgErrorKind,
}

impl CfgError {
    pub(crate) fn new(line: usize, command: &str, field: &str, kind: CfgErrorKind) -> Self {
        CfgError {
            path: None,
            line,
            command: command.to_string(),
            field: field.to_string(),
            kind,
        }
    }

    /// Attach the file name.
    pub fn with_path(mut self, path: impl Into<PathBuf>) -> Self {
        self.path = Some(path.into());
        self
    }

    fn render(&self) -> String {
        let command = cut(&self.command);
        let field = cut(&self.field);
        let kind = match &self.kind {
            CfgErrorKind::BadNumber { expected, token } => CfgErrorKind::BadNumber {
                expected,
                token: cut(token),
            },
            CfgErrorKind::ExtraArgs {
                expected,
                got,
                first_extra,
            } => CfgErrorKind::ExtraArgs {
                expected: *expected,
                got: *got,
                first_extra: cut(first_extra),
            },
            k => k.clone(),
        };
        let mut s = String::new();
        if let Some(p) = &self.path {
            s.push_str(&p.display().to_string());
            s.push(':');
        }
        if self.line > 0 {
            s.push_str(&format!("{}:", self.line));
        }
        if !s.is_empty() {
            s.push(' ');
        }
        if !command.is_empty() {
            s.push_str(&command);
            if !field.is_empty() {
                s.push('.');
                s.push_str(&field);
            }
            s.push_str(": ");
        }
        s.push_str(&kind.to_string());
        s
    }
}

/// Longest piece of the file's own text an error quotes (characters).
pub(crate) const MAX_QUOTED_CHARS: usize = 80;

/// `t` cut to [`MAX_QUOTED_CHARS`] characters (`…` marks a cut), control characters escaped.
pub(crate) fn cut(t: &str) -> String {
    let mut s = String::new();
    for (i, c) in t.chars().enumerate() {
        if i == MAX_QUOTED_CHARS {
            s.push('…');
            break;
        }
        if c.is_control() {
            s.extend(c.escape_default());
        } else {
            s.push(c);
        }
    }
    s
}
