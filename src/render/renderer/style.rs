//! The look of a frame ([`Style`]) and the underwater look a draw list's environment asks for.

use glam::DVec3;

use crate::sim::draw::Rgba;

/// Look of a frame. Colours are sRGB like the draw list's.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Background colour at the top of the viewport.
    pub background_top: Rgba,
    /// Background colour at the bottom of the viewport.
    pub background_bottom: Rgba,
    /// Direction towards the directional light (world, display z up); normalised when used.
    pub light_dir_in_world: DVec3,
    /// Ambient fraction of the lighting, 0..1 (1 = flat colours).
    pub ambient: f64,
    /// Fog colour (what far things fade into).
    pub fog_color: Rgba,
    /// Fog density per world unit (exponential; 0 = no fog). For underwater scenes.
    pub fog_density: f64,
    /// Colour of the ground grid lines.
    pub grid_color: Rgba,
    /// Strength of the grid lines, 0..1.
    pub grid_strength: f64,
    /// Colour of wheels, tyres and lower legs.
    pub wheel_color: Rgba,
    /// Draw the world x (red), y (green) and z (blue) axes on the ground.
    pub show_axes: bool,
    /// Scale of line widths and label text (HiDPI: pixels per point); text uses its rounding.
    pub pixel_scale: f64,
    /// Dash period of dashed lines, in pixels at the camera target's distance.
    pub dash_px: f64,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            background_top: [0.72, 0.79, 0.88, 1.0],
            background_bottom: [0.94, 0.95, 0.96, 1.0],
            light_dir_in_world: DVec3::new(-0.3, -0.5, 0.81),
            ambient: 0.5,
            fog_color: [0.94, 0.95, 0.96, 1.0],
            fog_density: 0.0,
            grid_color: [0.42, 0.45, 0.5, 1.0],
            grid_strength: 0.55,
            wheel_color: [0.13, 0.13, 0.14, 1.0],
            show_axes: true,
            pixel_scale: 1.0,
            dash_px: 14.0,
        }
    }
}

/// The style of an underwater scene of seabed depth `depth`: blue water, darker below, fog
/// over a few depths, light from the surface.
pub(super) fn underwater_style(base: &Style, depth: f64) -> Style {
    let d = if depth.is_finite() && depth > 0.0 { depth } else { 100.0 };
    Style {
        background_top: [0.16, 0.42, 0.58, 1.0],
        background_bottom: [0.02, 0.11, 0.2, 1.0],
        light_dir_in_world: DVec3::new(-0.2, 0.3, 0.93),
        ambient: 0.45,
        fog_color: [0.05, 0.23, 0.35, 1.0],
        // e^{-1} of the colour left after about five seabed depths.
        fog_density: 1.0 / (5.0 * d),
        show_axes: false,
        ..base.clone()
    }
}
