//! `--junit FILE.xml`: a verdict as JUnit XML, the format CI systems (GitHub Actions test
//! reporters, GitLab's `artifacts:reports:junit`, Jenkins) read.
//!
//! One `<testsuite name="egoradar limits">` with one `<testcase>` per bound (a `<failure>`
//! with the numbers when it fails, `<skipped>` with the reason when not evaluated), and one
//! `<testsuite name="egoradar baseline">` with one test case per method × group comparison
//! (a regression is a failure). Layout after the de-facto schema of Ant's JUnit task
//! (`testsuites/testsuite/testcase`, `failure@message`, `skipped@message`).

use crate::compare::Change;
use crate::limits::Status;
use crate::verdict::Verdict;
use std::fmt::Write;

/// Escape text for an XML attribute or element (`& < > " '`, and control characters other
/// than tab/newline, which XML 1.0 cannot carry, as `?`).
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' => out.push(c),
            c if (c as u32) < 0x20 => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

struct Case {
    class: String,
    name: String,
    failure: Option<String>,
    skipped: Option<String>,
    out: String,
}

fn suite(out: &mut String, name: &str, cases: &[Case]) {
    let failures = cases.iter().filter(|c| c.failure.is_some()).count();
    let skipped = cases.iter().filter(|c| c.skipped.is_some()).count();
    let _ = writeln!(
        out,
        "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{failures}\" errors=\"0\" skipped=\"{skipped}\" time=\"0\">",
        escape(name),
        cases.len()
    );
    for c in cases {
        let _ = write!(
            out,
            "    <testcase classname=\"{}\" name=\"{}\" time=\"0\">",
            escape(&c.class),
            escape(&c.name)
        );
        if let Some(f) = &c.failure {
            let _ = write!(
                out,
                "\n      <failure message=\"{}\" type=\"limit\">{}</failure>",
                escape(f),
                escape(f)
            );
        }
        if let Some(s) = &c.skipped {
            let _ = write!(out, "\n      <skipped message=\"{}\"/>", escape(s));
        }
        let _ = write!(
            out,
            "\n      <system-out>{}</system-out>\n    </testcase>\n",
            escape(&c.out)
        );
    }
    out.push_str("  </testsuite>\n");
}

/// The verdict as a JUnit XML document.
pub fn render(v: &Verdict) -> String {
    let limits: Vec<Case> = v
        .checks
        .iter()
        .map(|c| Case {
            class: format!("egoradar.limits.{}", c.bound.method),
            name: format!("{} · {}", c.bound.scope, c.bound.describe()),
            failure: (c.status == Status::Fail).then(|| c.line()),
            skipped: (c.status == Status::NotEvaluated).then(|| c.line()),
            out: c.line(),
        })
        .collect();
    let base: Vec<Case> = v
        .baseline
        .iter()
        .flat_map(|b| b.comparisons.iter())
        .map(|c| Case {
            class: format!("egoradar.baseline.{}", c.method),
            name: format!("{} · ΔMAE", c.group),
            failure: (c.change == Change::Regression).then(|| c.line()),
            skipped: (c.change == Change::NotEvaluated).then(|| c.line()),
            out: c.line(),
        })
        .collect();
    let all = limits.len() + base.len();
    let failures = limits
        .iter()
        .chain(&base)
        .filter(|c| c.failure.is_some())
        .count();
    let skipped = limits
        .iter()
        .chain(&base)
        .filter(|c| c.skipped.is_some())
        .count();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<testsuites name=\"egoradar\" tests=\"{all}\" failures=\"{failures}\" errors=\"0\" skipped=\"{skipped}\" time=\"0\">"
    );
    if v.limits_file.is_some() {
        suite(&mut out, "egoradar limits", &limits);
    }
    if v.baseline.is_some() {
        suite(&mut out, "egoradar baseline", &base);
    }
    out.push_str("</testsuites>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_covers_markup_and_control_characters() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>\u{1}\n"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;?\n"
        );
    }

    #[test]
    fn an_empty_verdict_is_a_well_formed_empty_document() {
        let v = Verdict {
            limits_file: None,
            checks: vec![],
            baseline: None,
        };
        let x = render(&v);
        assert!(x.starts_with("<?xml"));
        assert!(x.contains("tests=\"0\" failures=\"0\""));
        assert!(x.trim_end().ends_with("</testsuites>"));
    }
}
