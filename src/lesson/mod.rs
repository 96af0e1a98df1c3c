//! Lessons: "predict, then check" exercises over the shipped scenes, a layer above `scene`
//! (GPU-free; `nhsim lesson check` and the app's lesson panel both use it).
//!
//! A lesson is a TOML file in `lessons/` (embedded in the binary, [`shipped`]): a title, the
//! chapter, a summary and `[[step]]`s. Each step has the text a student reads, the scene and
//! the `--set` settings it loads, a question, and the *path* of its answer in the run's
//! `run --json` results ([`path`]): the answer is always read from the run, never written in
//! the lesson. A step may state what the run must show ([`Expect`]: below / above a bound, near
//! another value of the run, a ratio to an earlier step's answer, equal to a value) — `nhsim
//! lesson check` runs every step headless, prints each answer and fails when an expectation
//! does not hold — and how close a student's prediction must be to count as right
//! (`tolerance`, relative).

pub mod check;
pub mod path;
pub mod shipped;

pub use check::{answer_of, check_lesson, grade, report, run_step, Grade, StepResult};
pub use path::Answer;

use serde::Deserialize;
use thiserror::Error;

/// Why a lesson could not be read or run. `Display` is one line.
#[derive(Debug, Error)]
pub enum LessonError {
    /// The lesson file is not valid TOML or does not match the schema.
    #[error("{file}:{line}:{col}: {message}")]
    Syntax {
        /// The lesson's file label (`lessons/NAME.toml`).
        file: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        col: usize,
        /// What is wrong.
        message: String,
    },
    /// A field holds a value the schema allows but the lesson cannot use.
    #[error("{file}: step {step}: {field}: {message}")]
    Invalid {
        /// The lesson's file label.
        file: String,
        /// The step, from 1.
        step: usize,
        /// The field.
        field: String,
        /// What was expected.
        message: String,
    },
    /// No shipped lesson has that name.
    #[error("no lesson called `{name}` (lessons: {known})")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The shipped names.
        known: String,
    },
    /// A step's scene could not be loaded or simulated.
    #[error("{file}: step {step}: {message}")]
    Scene {
        /// The lesson's file label.
        file: String,
        /// The step, from 1.
        step: usize,
        /// The scene's error.
        message: String,
    },
    /// A step's answer path names nothing in the run's results.
    #[error("{file}: step {step}: answer `{path}`: {message}")]
    Answer {
        /// The lesson's file label.
        file: String,
        /// The step, from 1.
        step: usize,
        /// The path.
        path: String,
        /// What is missing.
        message: String,
    },
}

impl LessonError {
    /// True for bad input (exit 2): a lesson that does not parse, an unknown name, a bad field.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, LessonError::Syntax { .. } | LessonError::Invalid { .. } | LessonError::Unknown { .. })
    }
}

/// A lesson file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lesson {
    /// Title.
    pub title: String,
    /// The dissertation's chapter it teaches.
    pub chapter: u32,
    /// One sentence: what the student will find out.
    pub summary: String,
    /// The steps, in order.
    #[serde(rename = "step")]
    pub steps: Vec<Step>,
    /// Where it came from (`lessons/NAME.toml`), set when loaded.
    #[serde(skip)]
    pub file: String,
}

/// One step: read, predict, check.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// What the student reads first (what is on screen, what to look at).
    pub text: String,
    /// The shipped scene it loads.
    pub scene: String,
    /// `--set` settings applied to the scene.
    #[serde(default)]
    pub set: Vec<String>,
    /// The question.
    pub question: String,
    /// Where the answer is in the run's `run --json` results ([`path`]).
    pub answer: String,
    /// With a `*` in `answer`: pick the entry with the smallest or largest value (`"min"`,
    /// `"max"`); the answer is then the entry's key, or its `label` field in an array.
    #[serde(default)]
    pub pick: Option<String>,
    /// The field naming an array entry picked by `pick` (default `id`).
    #[serde(default)]
    pub label: Option<String>,
    /// The answers a student chooses from (for yes/no or names); a number is typed otherwise.
    #[serde(default)]
    pub choices: Vec<String>,
    /// Unit of a numerical answer, for display.
    #[serde(default)]
    pub unit: String,
    /// Relative error within which a numerical prediction counts as right (default 0.1).
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// What the run must show (checked by `nhsim lesson check`).
    #[serde(default)]
    pub expect: Option<Expect>,
    /// Shown after the reveal: why the answer is what it is.
    #[serde(default)]
    pub explain: String,
}

/// What a step's run must show. Exactly one of `below`, `above`, `near`, `near_path`,
/// `ratio_to_step` (with `near`) or `equals` is given.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// The answer is below this.
    pub below: Option<f64>,
    /// The answer is above this.
    pub above: Option<f64>,
    /// The answer (or, with `ratio_to_step`, the ratio) is within `tolerance` of this.
    pub near: Option<f64>,
    /// The answer is within `tolerance` of this other value of the same run.
    pub near_path: Option<String>,
    /// The answer divided by step K's answer (K from 1) is near `near`.
    pub ratio_to_step: Option<usize>,
    /// Absolute tolerance for `near` and `near_path` (default 1e-9).
    pub tolerance: Option<f64>,
    /// The answer equals this (a number, a boolean or a string).
    pub equals: Option<toml::Value>,
}

/// Reads a lesson from its TOML text; `file` labels errors.
pub fn parse(text: &str, file: &str) -> Result<Lesson, LessonError> {
    let mut lesson: Lesson = toml::from_str(text).map_err(|e| {
        let (line, col) = e.span().map_or((1, 1), |s| line_col(text, s.start));
        LessonError::Syntax { file: file.to_string(), line, col, message: e.message().trim().to_string() }
    })?;
    lesson.file = file.to_string();
    validate(&lesson)?;
    Ok(lesson)
}

/// 1-based line and column of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(before.chars().count(), |i| before[i + 1..].chars().count()) + 1;
    (line, col)
}

/// Checks what the schema cannot: steps exist, scenes are shipped, one expectation kind, picks.
fn validate(l: &Lesson) -> Result<(), LessonError> {
    let bad = |step: usize, field: &str, message: &str| LessonError::Invalid {
        file: l.file.clone(),
        step,
        field: field.to_string(),
        message: message.to_string(),
    };
    if l.steps.is_empty() {
        return Err(bad(0, "step", "at least one [[step]]"));
    }
    for (i, s) in l.steps.iter().enumerate() {
        let k = i + 1;
        if crate::scene::shipped::find(&s.scene).is_none() {
            return Err(bad(k, "scene", &format!("a shipped scene, got `{}`", s.scene)));
        }
        if let Some(p) = &s.pick {
            if p != "min" && p != "max" {
                return Err(bad(k, "pick", &format!("\"min\" or \"max\", got \"{p}\"")));
            }
            if !s.answer.contains('*') {
                return Err(bad(k, "pick", "an answer path with a `*` to pick from"));
            }
        }
        if let Some(t) = s.tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(bad(k, "tolerance", "a positive relative tolerance"));
            }
        }
        if let Some(e) = &s.expect {
            let kinds = [
                e.below.is_some(),
                e.above.is_some(),
                e.near.is_some() && e.ratio_to_step.is_none(),
                e.near_path.is_some(),
                e.ratio_to_step.is_some(),
                e.equals.is_some(),
            ];
            if kinds.iter().filter(|b| **b).count() != 1 {
                return Err(bad(
                    k,
                    "expect",
                    "exactly one of below, above, near, near_path, ratio_to_step (with near) or equals",
                ));
            }
            if let Some(r) = e.ratio_to_step {
                if r == 0 || r >= k || e.near.is_none() {
                    return Err(bad(k, "expect.ratio_to_step", "an earlier step (from 1), with `near`"));
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: &str = r#"
title = "t"
chapter = 2
summary = "s"
[[step]]
text = "x"
scene = "ch2_lie_bracket"
question = "q"
answer = "epsilon"
"#;

    #[test]
    fn a_minimal_lesson_parses() {
        let l = parse(ONE, "lessons/t.toml").unwrap();
        assert_eq!(l.steps.len(), 1);
        assert_eq!(l.file, "lessons/t.toml");
    }

    #[test]
    fn bad_lessons_are_one_line_errors_with_a_place() {
        let e = parse(&ONE.replace("chapter = 2", "chapter = \"two\""), "lessons/t.toml").unwrap_err();
        assert!(e.to_string().starts_with("lessons/t.toml:3:"), "{e}");
        let e = parse(&ONE.replace("ch2_lie_bracket", "nope"), "lessons/t.toml").unwrap_err();
        assert!(e.to_string().contains("step 1: scene"), "{e}");
        let two = format!("{ONE}expect = {{ below = 1.0, above = 0.0 }}\n");
        assert!(parse(&two, "f").unwrap_err().to_string().contains("exactly one"));
        let ratio = format!("{ONE}expect = {{ ratio_to_step = 1, near = 1.0 }}\n");
        assert!(parse(&ratio, "f").unwrap_err().to_string().contains("earlier step"));
        assert!(parse(&ONE.replace("answer", "answr"), "f").unwrap_err().is_bad_input());
    }
}
