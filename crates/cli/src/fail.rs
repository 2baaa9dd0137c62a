//! Error classification for exit codes (bad input 2, other failures 1) and the one-line form
//! of every error: causes joined, control characters escaped, quoted pieces of the user's
//! input cut to 80 characters.
//!
//! [`exit_code`] is the one place that maps failures to exit codes. Library errors keep their
//! types up to here (commands return them with `?`, so the cause chain survives), and the
//! map reads their variants: a scene, cfg, method list, limits file, suite, sweep or stress
//! specification, external-method option or truth file that is wrong is the user's input (2);
//! a scene that fails to *run* for another reason, a recording, a results file or a capture
//! that cannot be written is a failure (1). Where a type cannot tell — an I/O error on a file
//! the user named as input, an argument the CLI checks itself — the command marks it with
//! [`bad_input`], which keeps the cause.

use std::error::Error;

/// Marks an error as caused by the user's input (file content or arguments): exit code 2.
/// Displays as its cause, and keeps it as its source (so the typed cause stays in the chain).
#[derive(Debug)]
pub struct BadInput(Box<dyn Error + Send + Sync + 'static>);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl Error for BadInput {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        Some(&*self.0)
    }
}

/// Mark an error (or a message) as bad input (exit code 2).
pub fn bad_input(e: impl Into<Box<dyn Error + Send + Sync + 'static>>) -> anyhow::Error {
    anyhow::Error::new(BadInput(e.into()))
}

/// Who is to blame for a failure, when an error's type and variant say so.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Blame {
    /// The user's input: exit code 2.
    Input,
    /// A run that could not finish (I/O on outputs, synthesis, recording): exit code 1.
    Run,
}

/// The blame one error in a chain carries by its type and variant, if it carries one.
fn blame(e: &(dyn Error + 'static)) -> Option<Blame> {
    use egoradar_bench::{CaptureError, FailureCause, StressError};
    let input = |yes: bool| Some(if yes { Blame::Input } else { Blame::Run });
    if e.is::<BadInput>()
        || e.is::<egoradar_scene::SceneError>()
        || e.is::<egoradar_radar::CfgError>()
        || e.is::<egoradar_estimator::MethodListError>()
        || e.is::<egoradar_bench::LimitsError>()
        || e.is::<egoradar_bench::SuiteError>()
        || e.is::<egoradar_bench::SweepError>()
        || e.is::<egoradar_bench::ExternalSpecError>()
        || e.is::<egoradar_bench::TruthCsvError>()
        || e.is::<egoradar_bench::CompareError>()
    {
        return Some(Blame::Input);
    }
    // A `SceneFailure` is decided by its cause, the next error in the chain.
    if let Some(c) = e.downcast_ref::<FailureCause>() {
        return input(c.is_bad_input());
    }
    if let Some(s) = e.downcast_ref::<StressError>() {
        return input(matches!(s, StressError::Spec { .. }));
    }
    if let Some(c) = e.downcast_ref::<CaptureError>() {
        return input(matches!(c, CaptureError::Unsupported(_)));
    }
    None
}

/// Exit code for an error: the blame of the outermost error in its chain that carries one
/// (2 for the user's input, 1 for a run), 1 when none does.
pub fn exit_code(e: &anyhow::Error) -> i32 {
    match e.chain().find_map(blame) {
        Some(Blame::Input) => 2,
        Some(Blame::Run) | None => 1,
    }
}

/// Longest quoted piece of input an error shows (characters).
pub const MAX_QUOTED_CHARS: usize = 80;
/// Longest error line (characters); the rest is cut with `…`.
pub const MAX_LINE_CHARS: usize = 1000;

/// `s` with every quoted piece (`'…'`, `"…"`, `` `…` ``) longer than [`MAX_QUOTED_CHARS`]
/// cut, control characters escaped, and the whole cut to [`MAX_LINE_CHARS`].
pub fn tidy(s: &str) -> String {
    let chars: Vec<char> = s.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        // An opening quote follows a space, `(`, `=`, `:` or the start (not the apostrophe of
        // "can't"); its piece ends at the next same quote.
        let opens = i == 0 || matches!(chars[i - 1], ' ' | '(' | '=' | ':' | '[');
        if matches!(c, '\'' | '"' | '`')
            && opens
            && let Some(len) = chars[i + 1..].iter().position(|&d| d == c)
        {
            out.push(c);
            for (k, &d) in chars[i + 1..i + 1 + len].iter().enumerate() {
                if k == MAX_QUOTED_CHARS {
                    out.push('…');
                    break;
                }
                push_escaped(&mut out, d);
            }
            out.push(c);
            i += len + 2;
            continue;
        }
        push_escaped(&mut out, c);
        i += 1;
    }
    if out.chars().count() > MAX_LINE_CHARS {
        out = out.chars().take(MAX_LINE_CHARS).collect();
        out.push('…');
    }
    out
}

fn push_escaped(out: &mut String, c: char) {
    match c {
        '\n' | '\r' | '\t' => out.push(' '),
        c if c.is_control() => out.extend(c.escape_default()),
        c => out.push(c),
    }
}

/// The error and its causes on one line.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in e.chain() {
        let s = c.to_string().replace('\n', " ");
        if !parts.iter().any(|p| p.contains(&s)) {
            parts.push(s);
        }
    }
    tidy(&parts.join(": "))
}

/// A clap error on one line: its message with the lines that belong to it (e.g. the missing
/// arguments), without the usage block.
pub fn clap_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let msg: Vec<&str> = text
        .lines()
        .take_while(|l| !l.trim().is_empty())
        .map(str::trim)
        .collect();
    let msg = msg.join(" ");
    let msg = msg.strip_prefix("error: ").unwrap_or(&msg);
    tidy(&format!("arguments: {msg} (see --help)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_quoted_tokens_are_cut() {
        let long = "x".repeat(500);
        let s = tidy(&format!("a.cfg:3: expected a number, got '{long}' here"));
        assert!(s.contains(&format!("'{}…'", "x".repeat(80))), "{s}");
        assert!(s.ends_with(" here"));
        assert_eq!(tidy("a\nb\u{7}c"), "a b\\u{7}c");
    }
}
