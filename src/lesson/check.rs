//! Running a lesson's steps headless: each step's scene loaded with its settings, its answer
//! read from the run's results, its expectation checked; and grading a student's prediction.

use super::path::{answer, lookup, Answer};
use super::{Expect, Lesson, LessonError, Step};
use crate::scene::SceneSource;

/// One step's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResult {
    /// The answer read from the run.
    pub answer: Answer,
    /// Whether the step's expectation holds (true when it states none).
    pub expect_ok: bool,
    /// What the expectation said, with the values compared ("0.2397 near bracket_prediction…").
    pub expect_text: String,
}

/// Default relative tolerance of a numerical prediction.
pub const DEFAULT_TOLERANCE: f64 = 0.1;

/// Default absolute tolerance of `near` and `near_path`.
const NEAR_TOLERANCE: f64 = 1e-9;

/// Loads step `k` (from 0) of `lesson` and reads its answer; `earlier` holds the answers of the
/// steps before it (for `ratio_to_step`).
pub fn run_step(lesson: &Lesson, k: usize, earlier: &[Answer]) -> Result<StepResult, LessonError> {
    let step = &lesson.steps[k];
    let scene_err = |message: String| LessonError::Scene { file: lesson.file.clone(), step: k + 1, message };
    let source = SceneSource::shipped(&step.scene).map_err(|e| scene_err(e.to_string()))?;
    let loaded = source.load(&step.set).map_err(|e| scene_err(e.to_string()))?;
    let results = loaded.summary_json();
    answer_of(lesson, k, &results, earlier)
}

/// The answer and the expectation of step `k` from a run's results (the app uses it on the
/// scene it already simulated).
pub fn answer_of(
    lesson: &Lesson,
    k: usize,
    results: &serde_json::Value,
    earlier: &[Answer],
) -> Result<StepResult, LessonError> {
    let step = &lesson.steps[k];
    let label = step.label.as_deref().unwrap_or("id");
    let value = answer(results, &step.answer, step.pick.as_deref(), label).map_err(|message| LessonError::Answer {
        file: lesson.file.clone(),
        step: k + 1,
        path: step.answer.clone(),
        message,
    })?;
    let (expect_ok, expect_text) = match &step.expect {
        None => (true, String::new()),
        Some(e) => expectation(e, &value, results, earlier).map_err(|message| LessonError::Answer {
            file: lesson.file.clone(),
            step: k + 1,
            path: e.near_path.clone().unwrap_or_else(|| step.answer.clone()),
            message,
        })?,
    };
    Ok(StepResult { answer: value, expect_ok, expect_text })
}

/// Whether `e` holds for `v`, and a sentence saying what was compared.
fn expectation(
    e: &Expect,
    v: &Answer,
    results: &serde_json::Value,
    earlier: &[Answer],
) -> Result<(bool, String), String> {
    let num = |what: &str| v.number().ok_or_else(|| format!("{what} needs a numerical answer, got {v}"));
    let tol = e.tolerance.unwrap_or(NEAR_TOLERANCE);
    let f = crate::sim::scenario::explain::num;
    if let Some(b) = e.below {
        let x = num("below")?;
        return Ok((x < b, format!("{} < {}", f(x), f(b))));
    }
    if let Some(b) = e.above {
        let x = num("above")?;
        return Ok((x > b, format!("{} > {}", f(x), f(b))));
    }
    if let Some(p) = &e.near_path {
        let x = num("near_path")?;
        let other = lookup(results, p)?.as_f64().ok_or_else(|| format!("`{p}` is not a number"))?;
        return Ok(((x - other).abs() <= tol, format!("{} within {} of {p} = {}", f(x), f(tol), f(other))));
    }
    if let Some(r) = e.ratio_to_step {
        let x = num("ratio_to_step")?;
        let base = earlier.get(r - 1).and_then(Answer::number).ok_or("the earlier step has no numerical answer")?;
        let ratio = x / base;
        let want = e.near.unwrap_or(f64::NAN);
        return Ok((
            (ratio - want).abs() <= tol,
            format!("{} / step {r}'s {} = {} ≈ {}", f(x), f(base), f(ratio), f(want)),
        ));
    }
    if let Some(n) = e.near {
        let x = num("near")?;
        return Ok(((x - n).abs() <= tol, format!("{} within {} of {}", f(x), f(tol), f(n))));
    }
    if let Some(want) = &e.equals {
        let ok = match (want, v) {
            (toml::Value::String(s), Answer::Text(t)) => s == t,
            (toml::Value::Boolean(b), Answer::Flag(c)) => b == c,
            (toml::Value::Integer(i), Answer::Number(x)) => (*i as f64 - x).abs() < 1e-12,
            (toml::Value::Float(w), Answer::Number(x)) => (w - x).abs() < 1e-12,
            _ => false,
        };
        return Ok((ok, format!("{v} = {want}")));
    }
    Ok((true, String::new()))
}

/// How a prediction compares with the answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Grade {
    /// Within the step's tolerance (or the same choice).
    pub right: bool,
    /// For numbers: |prediction − answer|.
    pub error: Option<f64>,
    /// For numbers: the error relative to |answer|.
    pub relative: Option<f64>,
}

/// Grades `prediction` (as the student typed or chose it) against `answer` for `step`; `None`
/// when the prediction cannot be read (not a number where one is asked).
pub fn grade(step: &Step, prediction: &str, answer: &Answer) -> Option<Grade> {
    let p = prediction.trim();
    match answer {
        Answer::Number(v) => {
            let x: f64 = p.replace('−', "-").parse().ok().filter(|x: &f64| x.is_finite())?;
            let error = (x - v).abs();
            let relative = error / v.abs().max(1e-12);
            let tol = step.tolerance.unwrap_or(DEFAULT_TOLERANCE);
            Some(Grade { right: relative <= tol || error <= 1e-9, error: Some(error), relative: Some(relative) })
        }
        Answer::Flag(b) => {
            let said = match p.to_lowercase().as_str() {
                "yes" | "true" => true,
                "no" | "false" => false,
                _ => return None,
            };
            Some(Grade { right: said == *b, error: None, relative: None })
        }
        Answer::Text(t) => Some(Grade { right: p == t, error: None, relative: None }),
    }
}

/// Runs every step of `lesson` headless; the answers and checks in order, or the first error.
pub fn check_lesson(lesson: &Lesson) -> Result<Vec<StepResult>, LessonError> {
    let mut out: Vec<StepResult> = Vec::new();
    for k in 0..lesson.steps.len() {
        let earlier: Vec<Answer> = out.iter().map(|r| r.answer.clone()).collect();
        out.push(run_step(lesson, k, &earlier)?);
    }
    Ok(out)
}

/// `nhsim lesson check`'s text for `lesson` (each step's question, answer and check) and
/// whether every expectation held.
pub fn report(name: &str, lesson: &Lesson) -> Result<(String, bool), LessonError> {
    let results = check_lesson(lesson)?;
    let mut text = format!("{name}: {} (chapter {})\n", lesson.title, lesson.chapter);
    let mut all = true;
    for (k, (step, r)) in lesson.steps.iter().zip(&results).enumerate() {
        let unit = if step.unit.is_empty() { String::new() } else { format!(" {}", step.unit) };
        let check = match (r.expect_ok, r.expect_text.is_empty()) {
            (_, true) => String::new(),
            (true, false) => format!("  [ok: {}]", r.expect_text),
            (false, false) => format!("  [FAILED: {}]", r.expect_text),
        };
        all &= r.expect_ok;
        text += &format!("  {}. {}\n     answer: {}{unit}{check}\n", k + 1, step.question, r.answer);
    }
    let n = results.len();
    text += &if all { format!("  all {n} steps hold\n") } else { "  some steps do not hold\n".to_string() };
    Ok((text, all))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(tolerance: Option<f64>) -> Step {
        Step {
            text: String::new(),
            scene: "ch2_lie_bracket".into(),
            set: vec![],
            question: String::new(),
            answer: "x".into(),
            pick: None,
            label: None,
            choices: vec![],
            unit: String::new(),
            tolerance,
            expect: None,
            explain: String::new(),
        }
    }

    #[test]
    fn predictions_are_graded_by_relative_error() {
        let s = step(None);
        let g = grade(&s, "0.26", &Answer::Number(0.25)).unwrap();
        assert!(g.right && (g.relative.unwrap() - 0.04).abs() < 1e-12);
        assert!(!grade(&s, "0.5", &Answer::Number(0.25)).unwrap().right);
        assert!(grade(&step(Some(1.5)), "0.5", &Answer::Number(0.25)).unwrap().right);
        assert!(grade(&s, "−0.25", &Answer::Number(-0.25)).unwrap().right);
        assert!(grade(&s, "abc", &Answer::Number(0.25)).is_none());
        assert!(grade(&s, "yes", &Answer::Flag(true)).unwrap().right);
        assert!(!grade(&s, "static_lqr", &Answer::Text("smooth".into())).unwrap().right);
    }

    #[test]
    fn expectations_compare_with_the_run() {
        let r = serde_json::json!({"a": 0.25, "b": 0.2499});
        let e = Expect { near_path: Some("b".into()), tolerance: Some(1e-3), ..Default::default() };
        assert!(expectation(&e, &Answer::Number(0.25), &r, &[]).unwrap().0);
        let e = Expect { ratio_to_step: Some(1), near: Some(0.25), tolerance: Some(0.01), ..Default::default() };
        assert!(expectation(&e, &Answer::Number(0.0625), &r, &[Answer::Number(0.25)]).unwrap().0);
        assert!(!expectation(&e, &Answer::Number(0.125), &r, &[Answer::Number(0.25)]).unwrap().0);
        let e = Expect { equals: Some(toml::Value::String("smooth".into())), ..Default::default() };
        assert!(expectation(&e, &Answer::Text("smooth".into()), &r, &[]).unwrap().0);
        let e = Expect { below: Some(0.1), ..Default::default() };
        assert!(expectation(&e, &Answer::Text("x".into()), &r, &[]).is_err());
    }
}
