//! Scene errors: one line, `file:line:column: field.path: message`.

/// What is wrong with a scene.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneErrorKind {
    /// The file could not be read.
    #[error("cannot read scene file: {0}")]
    Io(String),
    /// TOML syntax error.
    #[error("{0}")]
    Syntax(String),
    /// Unknown key, wrong type, missing key (serde's message).
    #[error("{0}")]
    Schema(String),
    /// A NaN or infinite number.
    #[error("expected a finite number, got {0}")]
    NonFinite(String),
    /// A value outside its allowed range, or keys that do not fit together.
    #[error("{0}")]
    Invalid(String),
    /// The radar `.cfg` could not be read.
    #[error("cannot read radar cfg '{path}': {reason}")]
    MissingCfg {
        /// The cfg path as resolved.
        path: String,
        /// Why.
        reason: String,
    },
    /// The radar `.cfg` is invalid.
    #[error("radar cfg '{path}': {reason}")]
    BadCfg {
        /// The cfg path as resolved.
        path: String,
        /// The cfg parser's message.
        reason: String,
    },
    /// A speed above the radar's unambiguous maximum `λ_eff/(4T)` (`RadarConfig::velocity_axis`).
    #[error(
        "speed {} m/s exceeds the radar's max velocity {} m/s",
        two_apart(*speed_m_s, *max_m_s).0,
        two_apart(*speed_m_s, *max_m_s).1
    )]
    SpeedAboveMax {
        /// The offending speed (m/s).
        speed_m_s: f64,
        /// `RadarConfig::max_velocity_m_s` (m/s).
        max_m_s: f64,
    },
    /// The physics simulation failed (e.g. the UAV controller diverged).
    #[error("{0}")]
    Simulation(String),
}

/// A scene error with its location. `line`/`column` are 1-based; 0 when not tied to a place.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct SceneError {
    /// File name as given (or the name passed to `from_toml_str`).
    pub file: String,
    /// 1-based line (0 = whole file).
    pub line: usize,
    /// 1-based column in characters (0 = whole file).
    pub column: usize,
    /// Field path, e.g. `reflectors[2].rcs_m2` (empty for syntax errors).
    pub field: String,
    /// What is wrong.
    pub kind: SceneErrorKind,
}

impl SceneError {
    fn render(&self) -> String {
        let mut s = self.file.clone();
        if self.line > 0 {
            s.push_str(&format!(":{}:{}", self.line, self.column));
        }
        s.push_str(": ");
        if !self.field.is_empty() {
            s.push_str(&self.field);
            s.push_str(": ");
        }
        s.push_str(&self.kind.to_string().replace('\n', " "));
        s
    }
}

/// 1-based (line, column) of byte offset `pos` in `text` (column counts characters).
pub(crate) fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let pos = pos.min(text.len());
    let before = &text[..floor_char_boundary(text, pos)];
    let line = before.matches('\n').count() + 1;
    let col = match before.rfind('\n') {
        Some(i) => before[i + 1..].chars().count() + 1,
        None => before.chars().count() + 1,
    };
    (line, col)
}

fn floor_char_boundary(text: &str, mut pos: usize) -> usize {
    while pos > 0 && !text.is_char_boundary(pos) {
        pos -= 1;
    }
    pos
}

/// Two numbers with as many decimals (4 to 12) as it takes to show them apart, in exponent
/// form when huge (a speed of 1e308 m/s is not three hundred digits).
fn two_apart(a: f64, b: f64) -> (String, String) {
    if a.abs().max(b.abs()) >= 1e6 {
        let f = |x: f64| {
            if x.abs() >= 1e6 {
                format!("{x:.4e}")
            } else {
                format!("{x:.4}")
            }
        };
        return (f(a), f(b));
    }
    let mut p = 4;
    while p < 12 && format!("{a:.p$}") == format!("{b:.p$}") {
        p += 1;
    }
    (format!("{a:.p$}"), format!("{b:.p$}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one() {
        let t = "a = 1\nbb = 2\n";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 6), (2, 1));
        assert_eq!(line_col(t, 11), (2, 6));
    }
}
