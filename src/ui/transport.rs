//! The transport bar: play/pause, step, speed, reset and a timeline scrubber.

/// Playback state of the timeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transport {
    /// True while the time advances on its own.
    pub playing: bool,
    /// The time shown, in seconds of simulated time.
    pub t: f64,
    /// Simulated seconds per real second.
    pub speed: f64,
    /// At the end of the run: start again (true) or stop (false).
    pub looping: bool,
}

impl Default for Transport {
    fn default() -> Self {
        Transport { playing: false, t: 0.0, speed: 1.0, looping: true }
    }
}

/// Simulated seconds one step button (or arrow key) moves.
pub const STEP_S: f64 = 1.0 / 30.0;

impl Transport {
    /// Advances the time by `speed × real_dt` while playing; at the end of `[0, duration]` loops
    /// or stops.
    pub fn advance(&mut self, real_dt: f64, duration: f64) {
        if !self.playing || !real_dt.is_finite() || real_dt <= 0.0 {
            return;
        }
        let duration = duration.max(0.0);
        self.t += self.speed * real_dt;
        if self.t >= duration {
            if self.looping && duration > 0.0 {
                self.t = 0.0;
            } else {
                self.t = duration;
                self.playing = false;
            }
        }
        self.clamp(duration);
    }

    /// Moves the time by `steps` × [`STEP_S`] (negative: back) and pauses.
    pub fn step(&mut self, steps: i32, duration: f64) {
        self.playing = false;
        self.t += f64::from(steps) * STEP_S;
        self.clamp(duration);
    }

    /// Jumps to time `t` (a stage boundary) and pauses.
    pub fn jump(&mut self, t: f64, duration: f64) {
        self.playing = false;
        self.t = t;
        self.clamp(duration);
    }

    /// Keeps the time inside `[0, duration]` (and finite).
    pub fn clamp(&mut self, duration: f64) {
        let d = if duration.is_finite() { duration.max(0.0) } else { 0.0 };
        self.t = if self.t.is_finite() { self.t.clamp(0.0, d) } else { 0.0 };
    }
}

/// Draws the transport: play/pause, step back/forward, reset, loop, speed and the timeline.
pub fn transport_ui(state: &mut Transport, duration: f64, ui: &mut egui::Ui) {
    let duration = if duration.is_finite() { duration.max(0.0) } else { 0.0 };
    ui.horizontal(|ui| {
        // The proportional default font has no media symbols; the monospace one has these.
        let icon = |s: &str| egui::RichText::new(s).monospace();
        let play = if state.playing { "‖ Pause" } else { "▶ Play " };
        if ui.button(icon(play)).on_hover_text("play / pause (space)").clicked() {
            if !state.playing && state.t >= duration {
                state.t = 0.0;
            }
            state.playing = !state.playing;
        }
        if ui.button(icon("◀")).on_hover_text("step back (←)").clicked() {
            state.step(-1, duration);
        }
        if ui.button(icon("▶")).on_hover_text("step forward (→)").clicked() {
            state.step(1, duration);
        }
        if ui.button(icon("↺")).on_hover_text("reset to t = 0").clicked() {
            state.t = 0.0;
            state.playing = false;
        }
        ui.checkbox(&mut state.looping, "loop");
    });
    ui.horizontal(|ui| {
        ui.label("speed");
        ui.add(egui::Slider::new(&mut state.speed, 0.05..=20.0).logarithmic(true).suffix("×").max_decimals(2));
    });
    ui.horizontal(|ui| {
        ui.spacing_mut().slider_width = (ui.available_width() - 70.0).max(60.0);
        // The slider edits a copy: showing the time must not round it to the displayed decimals.
        let mut t = state.t;
        let r = ui.add(
            egui::Slider::new(&mut t, 0.0..=duration.max(f64::MIN_POSITIVE))
                .suffix(" s")
                .custom_formatter(|v, _| format!("{v:.2}")),
        );
        if r.changed() && (r.dragged() || r.has_focus() || r.clicked()) {
            state.t = t;
        }
    });
    state.clamp(duration);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advance_loops_or_stops_at_the_end() {
        let mut tr = Transport { playing: true, t: 9.9, speed: 2.0, looping: false };
        tr.advance(0.1, 10.0);
        assert_eq!(tr.t, 10.0);
        assert!(!tr.playing);
        let mut tr = Transport { playing: true, t: 9.9, speed: 2.0, looping: true };
        tr.advance(0.1, 10.0);
        assert_eq!(tr.t, 0.0);
        assert!(tr.playing);
        tr.step(-3, 10.0);
        assert_eq!(tr.t, 0.0);
        assert!(!tr.playing);
    }
}
