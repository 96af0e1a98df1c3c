//! Lessons (issue 21, section 5): every shipped lesson passes `nhsim lesson check` (each step's
//! run shows what the lesson expects), answers come from the runs, and the app's lesson panel
//! hides the Quantities until a prediction is entered.

use std::process::Command;

fn nhsim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_nhsim")).current_dir(env!("CARGO_MANIFEST_DIR")).args(args).output().unwrap()
}

#[test]
fn every_lesson_passes_its_check() {
    let list = nhsim(&["lessons"]);
    assert!(list.status.success());
    let names: Vec<String> = String::from_utf8(list.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    assert!(names.len() >= 4, "{names:?}");
    for chapter in ["ch2_", "ch3_", "ch4_", "ch5_"] {
        assert!(names.iter().any(|n| n.starts_with(chapter)), "a lesson for {chapter}");
    }
    for n in &names {
        let o = nhsim(&["lesson", "check", n]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{n}: {out}{}", String::from_utf8_lossy(&o.stderr));
        assert!(out.contains("answer:") && out.contains("steps hold"), "{out}");
        assert!(!out.contains("FAILED"), "{out}");
    }
}

#[test]
fn an_unknown_lesson_is_bad_input() {
    let o = nhsim(&["lesson", "check", "no_such_lesson"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no lesson called") && err.contains("ch2_lie_brackets"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn a_lesson_whose_run_contradicts_it_fails_its_check() {
    // The answer is read from the run; an expectation the run does not meet is reported.
    let text = r#"
title = "wrong on purpose"
chapter = 4
summary = "s"
[[step]]
text = "t"
scene = "ch4_brockett"
question = "q"
answer = "controllers.0.final_norm"
expect = { below = 0.1 }
"#;
    let lesson = nhsim::lesson::parse(text, "lessons/wrong.toml").unwrap();
    let (report, ok) = nhsim::lesson::report("wrong", &lesson).unwrap();
    assert!(!ok && report.contains("FAILED: 1 < 0.1"), "{report}");
    let bad_path = text.replace("controllers.0.final_norm", "controllers.0.no_such_key");
    let lesson = nhsim::lesson::parse(&bad_path, "lessons/wrong.toml").unwrap();
    let e = nhsim::lesson::check_lesson(&lesson).unwrap_err().to_string();
    assert!(e.contains("step 1: answer `controllers.0.no_such_key`: no key"), "{e}");
}

#[cfg(feature = "app")]
#[test]
fn the_lesson_session_reads_its_answer_from_the_step_it_loaded() {
    let lesson = nhsim::lesson::shipped::load("ch2_lie_brackets").unwrap();
    let mut s = nhsim::ui::LessonSession::new(lesson);
    let req = s.load_request(0).unwrap();
    let loaded = req.source.load(&req.set).unwrap();
    // Not before the scene is loaded.
    s.read_answer(loaded.scenario.as_ref(), &loaded.name);
    assert!(s.result.is_none() && s.hides_numbers());
    s.loading = false;
    s.read_answer(loaded.scenario.as_ref(), &loaded.name);
    let r = s.result.clone().unwrap().unwrap();
    let want = loaded.scenario.results().lie_bracket().unwrap().net_displacement["unicycle"][1];
    assert_eq!(r.answer, nhsim::lesson::Answer::Number(want));
    let g = nhsim::lesson::grade(&s.lesson.steps[0], "-0.25", &r.answer).unwrap();
    assert!(g.right, "{g:?}");
    s.go_to(1);
    assert!(s.loading && s.result.is_none() && s.prediction.is_empty());
    assert_eq!(s.load_request(1).unwrap().set, ["lie_bracket.repeat=false", "lie_bracket.epsilon=0.25"]);
}
