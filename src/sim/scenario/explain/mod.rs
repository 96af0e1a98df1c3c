//! What a scene explains about itself: the "What you see" panel's text, from the core.
//!
//! An [`Explanation`] is a paragraph for a student, the model with its vector fields written
//! out, the control law with the current parameter values put in, and what to try. Text is
//! plain Unicode (Greek letters, ‖·‖, −) with a small markup for indices that the panel
//! typesets: `x_1`, `x_{n−1}` (subscript), `ε^2`, `e^{−βt}` (superscript); a brace group may
//! not nest. [`plain`] writes the markup as Unicode sub- and superscript characters where they
//! exist (for the terminal and for tests).

pub mod chained;
pub mod comparison;
pub mod fleet;
pub mod lie_bracket;
pub mod parking;
pub mod physics;
pub mod robust;

/// One displayed equation with its number in the dissertation.
#[derive(Debug, Clone, PartialEq)]
pub struct Equation {
    /// What it is ("model", "u1", "[g1, g2]").
    pub label: String,
    /// The equation in the markup of the module docs.
    pub text: String,
    /// Its number in the dissertation ("(1.2.1)", "section 2.4"), or empty.
    pub number: String,
}

impl Equation {
    /// An equation from its label, text and number.
    pub fn new(label: &str, text: impl Into<String>, number: &str) -> Self {
        Equation { label: label.to_string(), text: text.into(), number: number.to_string() }
    }
}

/// The "What you see" panel of one scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Explanation {
    /// One paragraph for a student: what moves, why, and what to look at.
    pub caption: String,
    /// The model and its vector fields g1, g2.
    pub model: Vec<Equation>,
    /// The control being applied, with the current parameter values substituted.
    pub law: Vec<Equation>,
    /// Short things to try or to notice (one sentence each).
    pub notes: Vec<String>,
}

/// A number as an equation shows it: up to four significant digits, no trailing zeros, a
/// Unicode minus.
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let s = if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-3) {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().log10().floor().max(-1.0) as i32).clamp(0, 6) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    s.replace('-', "−")
}

/// A piece of typeset text: normal, subscript or superscript.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Script {
    /// On the baseline.
    Normal,
    /// Lowered and smaller.
    Sub,
    /// Raised and smaller.
    Super,
}

/// Splits markup into runs of normal, subscript and superscript text: `_x` or `_{…}`, `^x` or
/// `^{…}`. A `_` or `^` with nothing after it is kept as it is.
pub fn runs(text: &str) -> Vec<(Script, String)> {
    let mut out: Vec<(Script, String)> = Vec::new();
    let mut push = |s: Script, c: &str| match out.last_mut() {
        Some((last, t)) if *last == s => t.push_str(c),
        _ => out.push((s, c.to_string())),
    };
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let script = match c {
            '_' => Script::Sub,
            '^' => Script::Super,
            _ => Script::Normal,
        };
        if script == Script::Normal || i + 1 >= chars.len() || chars[i + 1] == ' ' {
            push(Script::Normal, &c.to_string());
            i += 1;
            continue;
        }
        if chars[i + 1] == '{' {
            match chars[i + 2..].iter().position(|&c| c == '}') {
                Some(len) => {
                    let inner: String = chars[i + 2..i + 2 + len].iter().collect();
                    push(script, &inner);
                    i += len + 3;
                }
                None => {
                    push(Script::Normal, &c.to_string());
                    i += 1;
                }
            }
        } else {
            push(script, &chars[i + 1].to_string());
            i += 2;
        }
    }
    out
}

/// The markup as plain Unicode: sub- and superscript characters where Unicode has them,
/// otherwise `_(…)` / `^(…)`.
pub fn plain(text: &str) -> String {
    const SUP: [(char, char); 16] = [
        ('0', '⁰'),
        ('1', '¹'),
        ('2', '²'),
        ('3', '³'),
        ('4', '⁴'),
        ('5', '⁵'),
        ('6', '⁶'),
        ('7', '⁷'),
        ('8', '⁸'),
        ('9', '⁹'),
        ('+', '⁺'),
        ('−', '⁻'),
        ('-', '⁻'),
        ('n', 'ⁿ'),
        ('i', 'ⁱ'),
        ('T', 'ᵀ'),
    ];
    const SUB: [(char, char); 14] = [
        ('0', '₀'),
        ('1', '₁'),
        ('2', '₂'),
        ('3', '₃'),
        ('4', '₄'),
        ('5', '₅'),
        ('6', '₆'),
        ('7', '₇'),
        ('8', '₈'),
        ('9', '₉'),
        ('+', '₊'),
        ('−', '₋'),
        ('i', 'ᵢ'),
        ('n', 'ₙ'),
    ];
    let map = |s: &str, table: &[(char, char)], mark: &str| -> String {
        let mapped: Option<String> = s.chars().map(|c| table.iter().find(|(a, _)| *a == c).map(|(_, b)| *b)).collect();
        mapped.unwrap_or_else(|| format!("{mark}({s})"))
    };
    runs(text)
        .into_iter()
        .map(|(script, s)| match script {
            Script::Normal => s,
            Script::Sub => map(&s, &SUB, "_"),
            Script::Super => map(&s, &SUP, "^"),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_splits_into_scripts() {
        let r = runs("x_1' = u_1, e^{−βt}, x_{n−1}");
        assert_eq!(
            r,
            vec![
                (Script::Normal, "x".into()),
                (Script::Sub, "1".into()),
                (Script::Normal, "' = u".into()),
                (Script::Sub, "1".into()),
                (Script::Normal, ", e".into()),
                (Script::Super, "−βt".into()),
                (Script::Normal, ", x".into()),
                (Script::Sub, "n−1".into()),
            ]
        );
        assert_eq!(runs("a_ b ^"), vec![(Script::Normal, "a_ b ^".into())]);
        assert_eq!(runs("x_{1"), vec![(Script::Normal, "x_{1".into())]);
    }

    #[test]
    fn plain_uses_unicode_scripts() {
        assert_eq!(plain("ε^2[g_1, g_2]"), "ε²[g₁, g₂]");
        assert_eq!(plain("x_{n−1} e^{−βt}"), "xₙ₋₁ e^(−βt)");
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(-2.0), "−2");
        assert_eq!(num(1.0 / 3.0), "0.3333");
        assert_eq!(num(12.3456), "12.35");
        assert_eq!(num(2.5e-5), "2.500e−5");
    }
}
