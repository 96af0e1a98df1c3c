//! The chapter-6 scene's state as scene-file values (for links and saved scenes).

use super::ObstacleSpec;
use crate::sim::params::{toml_float as f, toml_floats as fs};

/// The obstacles as one TOML array of inline tables, as the scene file's `obstacles` holds them.
pub(super) fn obstacles_toml(obstacles: &[ObstacleSpec]) -> String {
    let items: Vec<String> = obstacles
        .iter()
        .map(|o| match o {
            ObstacleSpec::Hill(h) => format!(
                "{{ kind = \"hill\", xp = {}, yp = {}, zp = {}, m = {}, n = {}, velocity = {} }}",
                f(h.xp),
                f(h.yp),
                f(h.zp),
                f(h.m),
                f(h.n),
                fs(&h.velocity)
            ),
            ObstacleSpec::Sphere(s) => format!(
                "{{ kind = \"sphere\", center = {}, radius = {}, velocity = {} }}",
                fs(&s.center),
                f(s.radius),
                fs(&s.velocity)
            ),
        })
        .collect();
    format!("[{}]", items.join(", "))
}
