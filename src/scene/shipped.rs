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
    "ch4_brockett",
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
    "ch8_auv_current_ekf",
    "ch8_parking_ekf_lag",
    "ch8_parking_param_error",
    "ch8_saturated_noise",
    "ch8_smooth_unicycle_ekf",
    "ch8_smooth_unicycle_param_lag",
    "ch8_uav_converging_obstacles",
    "ch8_uav_formation_limits",
    "ch8_uav_formation_lossy_wind",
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

/// One line for `nhsim list`: what the scene shows, for a student choosing one.
const DESCRIPTIONS: &[(&str, &str)] = &[
    (
        "ch2_lie_bracket",
        "Lie-bracket motion: drive, turn, reverse, turn back, and a unicycle, car and hopper end up displaced (2.2)",
    ),
    (
        "ch3_parallel_parking",
        "three open-loop methods park a car sideways through its chained form, stage by stage (3.1)",
    ),
    ("ch4_brockett", "why smooth static feedback cannot park: static LQR against the chapter-4 law (2.4)"),
    ("ch4_compare", "seven stabilisers from one physical start, Table 4.1 measured (4.5)"),
    ("ch4_smooth", "the smooth time-varying pure-feedback stabiliser of chapter 4 (Fig. 4.1)"),
    ("ch5_parking", "the saturated stabiliser parks a car with bounded speed and steering rate (Remark 5.3.1)"),
    ("ch5_saturated_case1", "saturated control, case t1 <= t_d: branch 1 (Fig. 5.2)"),
    ("ch5_saturated_case2", "saturated control, case t1 > t_d: branch 2 through the buffer (Fig. 5.3)"),
    ("ch6_auv_multi_obstacle", "an AUV plans through four seabed hills it senses one by one (6.3.2)"),
    ("ch6_auv_single_obstacle", "an AUV replans once when it senses a hill on its optimal path (6.3.1)"),
    ("ch6_auv_tracking", "torque-level tracking of the plan on the NPS AUV II dynamics (6.4.3)"),
    ("ch7_uav_formation_triangle", "six UAVs fly waypoints in a triangular formation (Fig. 7.10)"),
    ("ch7_uav_formation_two_column", "six UAVs fly waypoints in a two-column formation (Fig. 7.9)"),
    ("ch7_uav_moving_obstacle", "a formation avoids two moving discs by elastic repulsion (7.3.4)"),
    ("ch7_uav_patrol", "two groups of three patrol around two targets (Fig. 7.11)"),
    ("ch7_uav_search", "six UAVs cover-search a region around obstacles (Figs. 7.7-7.8)"),
];

/// The scene's one-line description for `nhsim list` (its title when it has none).
pub fn description_of(s: &ShippedScene) -> String {
    DESCRIPTIONS.iter().find(|(n, _)| *n == s.name).map_or_else(|| title_of(s), |(_, d)| d.to_string())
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
