//! The lesson panel: a [`Lesson`] walked through step by step — read, predict, reveal.
//!
//! While a step's prediction is not revealed the Quantities and the tables are hidden (they
//! would give the answer away). The answer is read from the run the step loaded, as soon as
//! it is simulated ([`crate::lesson::answer_of`] on the `run --json` object of the scenario),
//! so later edits in the panel do not change what the step asked about.

use crate::lesson::{answer_of, grade, Answer, Lesson, StepResult};
use crate::scene::SceneSource;
use crate::sim::scenario::Scenario;

/// A lesson being worked through.
#[derive(Debug, Clone, PartialEq)]
pub struct LessonSession {
    /// The lesson.
    pub lesson: Lesson,
    /// The step shown (from 0).
    pub step: usize,
    /// What the student predicted (typed, or the choice picked).
    pub prediction: String,
    /// True once the prediction has been checked: the answer and the Quantities are shown.
    pub revealed: bool,
    /// The step's answer from its run, once read (an error text when it could not be read).
    pub result: Option<Result<StepResult, String>>,
    /// The answers of the steps read so far (for answers relative to an earlier step).
    pub answers: Vec<Option<Answer>>,
    /// True while the step's scene has been asked for but not yet loaded.
    pub loading: bool,
}

impl LessonSession {
    /// A session at the lesson's first step (its scene still to load).
    pub fn new(lesson: Lesson) -> Self {
        let n = lesson.steps.len();
        LessonSession {
            lesson,
            step: 0,
            prediction: String::new(),
            revealed: false,
            result: None,
            answers: vec![None; n],
            loading: true,
        }
    }

    /// The scene and settings step `k` loads.
    pub fn load_request(&self, k: usize) -> Option<LoadRequest> {
        let s = self.lesson.steps.get(k)?;
        let source = SceneSource::shipped(&s.scene).ok()?;
        Some(LoadRequest { source, set: s.set.clone() })
    }

    /// Moves to step `k`, forgetting the prediction; the caller loads its scene.
    pub fn go_to(&mut self, k: usize) {
        self.step = k.min(self.lesson.steps.len().saturating_sub(1));
        self.prediction.clear();
        self.revealed = false;
        self.result = None;
        self.loading = true;
    }

    /// True while the Quantities and tables must stay hidden.
    pub fn hides_numbers(&self) -> bool {
        !self.revealed
    }

    /// Reads the step's answer from `scenario`'s run, once, after its scene was loaded.
    pub fn read_answer(&mut self, scenario: &dyn Scenario, scene_name: &str) {
        if self.loading || self.result.is_some() || scenario.run().is_empty() {
            return;
        }
        let results = crate::scene::scenario_summary(scenario, scene_name);
        let earlier: Vec<Answer> =
            self.answers.iter().take(self.step).map(|a| a.clone().unwrap_or(Answer::Number(f64::NAN))).collect();
        let r = answer_of(&self.lesson, self.step, &results, &earlier).map_err(|e| e.to_string());
        if let Ok(ok) = &r {
            if let Some(slot) = self.answers.get_mut(self.step) {
                *slot = Some(ok.answer.clone());
            }
        }
        self.result = Some(r);
    }
}

/// A scene to load with its `--set` settings (a lesson step, or the current scene again to reset
/// its parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadRequest {
    /// The scene.
    pub source: SceneSource,
    /// The settings.
    pub set: Vec<String>,
}

/// What the lesson panel asks of the layout.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LessonAction {
    /// Load this scene (the step changed).
    pub load: Option<LoadRequest>,
    /// Leave the lesson.
    pub leave: bool,
}

/// Draws the lesson panel for `s`.
pub fn lesson_ui(s: &mut LessonSession, ui: &mut egui::Ui) -> LessonAction {
    let mut act = LessonAction::default();
    let n = s.lesson.steps.len();
    let size = egui::TextStyle::Body.resolve(ui.style()).size;
    let text_color = ui.visuals().text_color();
    let strong = ui.visuals().strong_text_color();
    ui.label(egui::RichText::new(super::body_text(ui, &s.lesson.title)).strong());
    ui.weak(format!("chapter {} · step {} of {n}", s.lesson.chapter, s.step + 1));
    let Some(step) = s.lesson.steps.get(s.step).cloned() else { return act };
    ui.add(egui::Label::new(super::explain::typeset(ui, &step.text, size, text_color)).wrap());
    ui.add_space(4.0);
    ui.add(egui::Label::new(super::explain::typeset(ui, &step.question, size, strong)).wrap());
    if !s.revealed {
        if step.choices.is_empty() {
            ui.horizontal(|ui| {
                ui.label("your prediction");
                ui.add(egui::TextEdit::singleline(&mut s.prediction).desired_width(90.0));
                if !step.unit.is_empty() {
                    ui.label(&step.unit);
                }
            });
        } else {
            ui.horizontal_wrapped(|ui| {
                for c in &step.choices {
                    ui.selectable_value(&mut s.prediction, c.clone(), c.replace('_', " "));
                }
            });
        }
        let ready = !s.prediction.trim().is_empty();
        let b = ui.add_enabled(ready, egui::Button::new("check my prediction"));
        if b.on_disabled_hover_text("predict first: the numbers stay hidden until you do").clicked() {
            s.revealed = true;
        }
    } else {
        match &s.result {
            Some(Ok(r)) => {
                let unit = if step.unit.is_empty() { String::new() } else { format!(" {}", step.unit) };
                ui.label(egui::RichText::new(format!("answer: {}{unit}", r.answer)).strong());
                match grade(&step, &s.prediction, &r.answer) {
                    Some(g) => {
                        let verdict = if g.right { "right" } else { "not quite" };
                        let detail = match (g.error, g.relative) {
                            (Some(e), Some(rel)) => {
                                format!(" (error {}, {:.0} %)", crate::sim::scenario::explain::num(e), 100.0 * rel)
                            }
                            _ => String::new(),
                        };
                        let color =
                            if g.right { egui::Color32::from_rgb(80, 190, 110) } else { ui.visuals().warn_fg_color };
                        ui.colored_label(color, format!("you said {}: {verdict}{detail}", s.prediction.trim()));
                    }
                    None => {
                        ui.colored_label(ui.visuals().warn_fg_color, "your prediction is not a number");
                    }
                }
                if !step.explain.is_empty() {
                    ui.add(egui::Label::new(super::explain::typeset(ui, &step.explain, size, text_color)).wrap());
                }
            }
            Some(Err(e)) => {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            None => {
                ui.weak("reading the answer from the run…");
            }
        }
    }
    ui.horizontal(|ui| {
        if ui.add_enabled(s.step > 0, egui::Button::new("◀ step")).clicked() {
            s.go_to(s.step - 1);
            act.load = s.load_request(s.step);
        }
        if ui.add_enabled(s.step + 1 < n, egui::Button::new("step ▶")).clicked() {
            s.go_to(s.step + 1);
            act.load = s.load_request(s.step);
        }
        if ui.button("leave").on_hover_text("end the lesson").clicked() {
            act.leave = true;
        }
    });
    act
}

/// The lessons offered in the app, by name, for the picker.
pub fn lesson_picker_ui(ui: &mut egui::Ui) -> Option<Lesson> {
    let mut picked = None;
    egui::ComboBox::from_id_salt("lesson picker").selected_text("lessons…").show_ui(ui, |ui| {
        for s in crate::lesson::shipped::SHIPPED {
            if let Ok(l) = crate::lesson::shipped::load(s.name) {
                let text = format!("chapter {}: {}", l.chapter, l.title);
                if ui.selectable_label(false, super::body_text(ui, &text)).clicked() {
                    picked = Some(l);
                }
            }
        }
    });
    picked
}
