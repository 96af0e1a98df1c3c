//! The lessons shipped with nhsim, embedded in the binary (`include_str!` of `lessons/*.toml`).

use super::{parse, Lesson, LessonError};

/// One shipped lesson: its name (the file stem) and its TOML text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShippedLesson {
    /// The name `nhsim lesson check` takes (`ch2_lie_brackets`).
    pub name: &'static str,
    /// The file's text.
    pub text: &'static str,
}

macro_rules! shipped {
    ($($name:literal),* $(,)?) => {
        &[$(ShippedLesson { name: $name, text: include_str!(concat!("../../lessons/", $name, ".toml")) }),*]
    };
}

/// Every file of `lessons/`, by name (a test checks that the list and the folder agree).
pub const SHIPPED: &[ShippedLesson] = shipped!["ch2_lie_brackets", "ch3_parking", "ch4_brockett", "ch5_saturated"];

/// The shipped lesson called `name` (with or without `.toml`), parsed.
pub fn load(name: &str) -> Result<Lesson, LessonError> {
    let stem = name.strip_suffix(".toml").unwrap_or(name);
    let Some(s) = SHIPPED.iter().find(|s| s.name == stem) else {
        let known = SHIPPED.iter().map(|s| s.name).collect::<Vec<_>>().join(", ");
        return Err(LessonError::Unknown { name: name.to_string(), known });
    };
    parse(s.text, &format!("lessons/{}.toml", s.name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_list_is_the_lessons_folder_and_every_lesson_parses() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lessons");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .expect("lessons/")
            .filter_map(|e| {
                let p = e.ok()?.path();
                (p.extension()? == "toml").then(|| p.file_stem().map(|s| s.to_string_lossy().into_owned()))?
            })
            .collect();
        on_disk.sort();
        let names: Vec<&str> = SHIPPED.iter().map(|s| s.name).collect();
        assert_eq!(names, on_disk, "add the new lesson to SHIPPED in src/lesson/shipped.rs");
        for s in SHIPPED {
            let l = load(s.name).unwrap_or_else(|e| panic!("{e}"));
            assert!(l.steps.len() >= 3, "{}: a few steps", s.name);
        }
        assert!(load("nope").unwrap_err().to_string().contains("ch2_lie_brackets"));
    }
}
