//! The scenes shipped with nhsim, embedded in the binary (`include_str!` of `scenes/*.toml`), so
//! that an installed or copied binary runs `nhsim view ch4_smooth` from any folder.

/// One shipped scene: its name (the file stem) and its TOML text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShippedScene {
    /// The name a scene argument uses (`ch2_lie_bracket`).
    pub name: &'static str,
    /// The file's text as it is in `scenes/`.
    pub text: &'static str,
}

impl ShippedScene {
    /// The label errors and titles give it: `scenes/<name>.toml`, where it lives in the source.
    pub fn label(&self) -> String {
        format!("scenes/{}.toml", self.name)
    }
}

macro_rules! shipped {
    ($($name:literal),* $(,)?) => {
        &[$(ShippedScene { name: $name, text: include_str!(concat!("../../scenes/", $name, ".toml")) }),*]
    };
}

/// Every file of `scenes/`, by name (a test checks that the list and the folder agree).
pub const SHIPPED: &[ShippedScene] = shipped![
    "ch1_car_physics_parking",
    "ch1_car_physics_saturated",
    "ch1_hopper_physics",
    "ch1_unicycle_physics",
    "ch2_lie_bracket",
    "ch3_parallel_parking",
    "ch4_compare",
    "ch4_smooth",
    "ch5_parking",
    "ch5_saturated_case1",
    "ch5_saturated_case2",
    "ch6_auv_multi_obstacle",
    "ch6_auv_single_obstacle",
    "ch6_auv_tracking",
    "ch7_uav_formation_triangle",
    "ch7_uav_formation_two_column",
    "ch7_uav_moving_obstacle",
    "ch7_uav_patrol",
    "ch7_uav_search",
];

/// The shipped scene called `name` (with or without `.toml`).
pub fn find(name: &str) -> Option<&'static ShippedScene> {
    let stem = name.strip_suffix(".toml").unwrap_or(name);
    SHIPPED.iter().find(|s| s.name == stem)
}

/// The scene's `title`, or its name when the file has none.
pub fn title_of(s: &ShippedScene) -> String {
    toml::from_str::<toml::Table>(s.text)
        .ok()
        .and_then(|t| t.get("title").and_then(|v| v.as_str()).map(str::to_string))
        .unwrap_or_else(|| s.name.to_string())
}

/// The scene the app opens when none is named (section 3.1's parking).
pub fn default_scene() -> &'static ShippedScene {
    find("ch3_parallel_parking").unwrap_or(&SHIPPED[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded list is exactly the folder `scenes/`, in name order, with the same text.
    #[test]
    fn the_shipped_list_is_the_scenes_folder() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .expect("scenes/")
            .filter_map(|e| {
                let p = e.ok()?.path();
                (p.extension()? == "toml").then(|| p.file_stem().map(|s| s.to_string_lossy().into_owned()))?
            })
            .collect();
        on_disk.sort();
        let names: Vec<&str> = SHIPPED.iter().map(|s| s.name).collect();
        assert_eq!(names, on_disk, "add the new scene to SHIPPED in src/scene/shipped.rs");
        for s in SHIPPED {
            let text = std::fs::read_to_string(dir.join(format!("{}.toml", s.name))).expect("readable");
            assert_eq!(s.text, text, "{}", s.name);
        }
    }

    #[test]
    fn names_resolve_with_or_without_the_extension() {
        assert_eq!(find("ch4_smooth").map(|s| s.name), Some("ch4_smooth"));
        assert_eq!(find("ch4_smooth.toml").map(|s| s.name), Some("ch4_smooth"));
        assert!(find("ch4_smoooth").is_none());
        assert_eq!(default_scene().name, "ch3_parallel_parking");
    }
}
