//! The robustness lab in the chapter-6 scenes (issue 18): the `[noise]`, `[parameter_error]`,
//! `[actuators]` and `[current]` tables of a tracking scene ([`AuvImperfections`]), what they build
//! for the tracker ([`crate::sim::control::auv_tracking::TrackerWorld`]), their columns
//! (estimate, error and 3σ), and how they are drawn (current arrows, the 3σ ellipsoid of the
//! position estimate). Each table is absent (off) in the published scenes; `--set` creates it.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::sim::control::auv_tracking::{TrackerWorld, TrackingSample};
use crate::sim::draw::{DrawList, Glyph, GlyphKind, Polyline, Rgba};
use crate::sim::model::nps_auv::{AuvState, NpsAuv, NpsAuvParams};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::robust::actuator::{ActuatorDynamics, LaggedInput};
use crate::sim::robust::auv_nav::{AuvNavigator, AuvSensorParams};
use crate::sim::robust::field::{FlowField, FlowKind};
use crate::sim::run::Signal;
use crate::sim::SimError;

/// `[parameter_error]`: the plant differs from the controller's model of section 6.4.3 by these
/// fractions (0.1: the plant's value is 10 % larger than the model's).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NpsParameterError {
    /// Mass m and added mass X_v̇.
    pub mass: f64,
    /// Inertias I_x, I_y, I_z and the added inertias.
    pub inertia: f64,
    /// Surge drag X_vv.
    pub drag: f64,
    /// Damping K_ωx, M_vωy, N_ωz.
    pub damping: f64,
    /// Control effectiveness M_ds, M_db, N_dr (the planes and the rudder).
    pub control: f64,
}

impl NpsParameterError {
    /// The plant's parameters from the model's.
    pub fn plant(&self, m: &NpsAuvParams) -> NpsAuvParams {
        let f = |e: f64| 1.0 + e;
        NpsAuvParams {
            mass: m.mass * f(self.mass),
            x_vdot: m.x_vdot * f(self.mass),
            ix: m.ix * f(self.inertia),
            iy: m.iy * f(self.inertia),
            iz: m.iz * f(self.inertia),
            k_wx_dot: m.k_wx_dot * f(self.inertia),
            m_wy_dot: m.m_wy_dot * f(self.inertia),
            n_wz_dot: m.n_wz_dot * f(self.inertia),
            x_vv: m.x_vv * f(self.drag),
            k_wx: m.k_wx * f(self.damping),
            m_vwy: m.m_vwy * f(self.damping),
            n_wz: m.n_wz * f(self.damping),
            m_ds: m.m_ds * f(self.control),
            m_db: m.m_db * f(self.control),
            n_dr: m.n_dr * f(self.control),
            ..*m
        }
    }
}

impl Tunable for NpsParameterError {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        let e = |n: &'static str, h: &'static str| ParamMeta::new(n, "", -0.9, 10.0, h);
        v.real(e("mass", "plant/model − 1 of the mass"), &mut self.mass);
        v.real(e("inertia", "plant/model − 1 of the inertias"), &mut self.inertia);
        v.real(e("drag", "plant/model − 1 of the surge drag"), &mut self.drag);
        v.real(e("damping", "plant/model − 1 of the damping"), &mut self.damping);
        v.real(e("control", "plant/model − 1 of the planes' and rudder's effect"), &mut self.control);
    }
}

/// `[actuators]`: lags and rate limits of the thrust and of the control surfaces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AuvActuators {
    /// The propeller's thrust, N (rate in N/s).
    pub thrust: ActuatorDynamics,
    /// The rudder and the planes, rad (rate in rad/s).
    pub fins: ActuatorDynamics,
}

impl Default for AuvActuators {
    /// A 0.5 s propeller lag, fins through a 0.1 s servo slewing at most 0.5 rad/s (≈ 29°/s).
    fn default() -> Self {
        AuvActuators {
            thrust: ActuatorDynamics { tau: 0.5, rate: 0.0 },
            fins: ActuatorDynamics { tau: 0.1, rate: 0.5 },
        }
    }
}

/// The imperfections of an AUV tracking scene (module docs); `None`: off.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AuvImperfections {
    /// Noisy sensors and the navigation filter.
    pub noise: Option<AuvSensorParams>,
    /// The plant differs from the model.
    pub parameter_error: Option<NpsParameterError>,
    /// Actuator lags and rate limits.
    pub actuators: Option<AuvActuators>,
    /// An ocean current.
    pub current: Option<FlowField>,
}

impl AuvImperfections {
    /// True when every table is off.
    pub fn is_ideal(&self) -> bool {
        self.noise.is_none() && self.parameter_error.is_none() && self.actuators.is_none() && self.current.is_none()
    }

    /// Visits the tables that are on, each under its name.
    pub fn visit(&mut self, v: &mut dyn ParamVisitor) {
        if let Some(n) = &mut self.noise {
            v.begin_group("noise");
            n.visit(v);
            v.end_group();
        }
        if let Some(p) = &mut self.parameter_error {
            v.begin_group("parameter_error");
            p.visit(v);
            v.end_group();
        }
        if let Some(a) = &mut self.actuators {
            for (name, d) in [("actuators.thrust", &mut a.thrust), ("actuators.fins", &mut a.fins)] {
                v.begin_group(name);
                d.visit(v);
                v.end_group();
            }
        }
        if let Some(c) = &mut self.current {
            v.begin_group("current");
            c.visit(v);
            v.end_group();
        }
    }

    /// Checks what the ranges cannot: the tables need the NPS AUV II (`[tracking]`).
    pub fn validate(&self, tracking: bool) -> Result<(), SimError> {
        if tracking {
            return Ok(());
        }
        let on = [
            ("noise", self.noise.is_some()),
            ("parameter_error", self.parameter_error.is_some()),
            ("actuators", self.actuators.is_some()),
            ("current", self.current.is_some()),
        ];
        match on.iter().find(|(_, o)| *o) {
            Some((name, _)) => Err(SimError::invalid(
                name,
                "a scene with [tracking] (the imperfections act on the NPS AUV II and its tracker)",
                "a kinematic mission",
            )),
            None => Ok(()),
        }
    }

    /// The tracker's world for the `model` the controller uses, from the vehicle's state `s0` at
    /// `t0`; `None` when every table is off.
    pub fn world(&self, model: &NpsAuv, t0: f64, s0: &AuvState) -> Result<Option<TrackerWorld>, SimError> {
        if self.is_ideal() {
            return Ok(None);
        }
        let plant = match &self.parameter_error {
            Some(e) => NpsAuv::new(e.plant(model.params())).map_err(|e| e.within("parameter_error"))?,
            None => *model,
        };
        let c0 = self.current.map_or([0.0; 2], |c| {
            let v = c.velocity([s0[0], s0[1], s0[2]]);
            [v[0], v[1]]
        });
        Ok(Some(TrackerWorld {
            plant,
            current: self.current,
            actuators: self.actuators.map(|a| {
                [LaggedInput::new(a.thrust, 0.0), LaggedInput::new(a.fins, 0.0), LaggedInput::new(a.fins, 0.0)]
            }),
            nav: self.noise.map(|n| AuvNavigator::new(n, model, t0, s0, c0)),
        }))
    }
}

/// The estimate's columns when the sensors are noisy: `x_hat, y_hat, z_hat, u_hat, cx_hat, cy_hat`,
/// the errors `err_x, err_y, err_z, err_u` with their 3σ bounds `3sigma_x, …`, and `nees`.
pub(super) fn estimate_columns(samples: &[TrackingSample], rows: usize) -> Vec<Signal> {
    if samples.first().and_then(|s| s.nav).is_none() {
        return Vec::new();
    }
    // One pass over the samples into the 19 columns (the values of one column per pass: the same
    // numbers, without copying every sample's estimate 19 times).
    let mut v: [Vec<f64>; 19] = std::array::from_fn(|_| Vec::with_capacity(rows));
    for k in 0..rows {
        let sample = &samples[k.min(samples.len() - 1)];
        let nav = sample.nav.unwrap_or_default();
        let s = &sample.state;
        let truth = [s[0], s[1], s[2], s[6]];
        for i in 0..6 {
            v[i].push(nav.estimate[i]);
        }
        for i in 0..4 {
            v[6 + 3 * i].push(nav.estimate[i] - truth[i]);
            v[7 + 3 * i].push(3.0 * nav.sigma[i]);
            v[8 + 3 * i].push(-3.0 * nav.sigma[i]);
        }
        v[18].push(nav.nees);
    }
    let mut v = v.into_iter();
    let mut next = || v.next().unwrap_or_default();
    let mut cols = Vec::with_capacity(19);
    for n in ["x_hat", "y_hat", "z_hat", "u_hat", "cx_hat", "cy_hat"] {
        cols.push(Signal::new(n, "estimate", next()));
    }
    for n in ["x", "y", "z", "u"] {
        cols.push(Signal::new(format!("err_{n}"), "estimate", next()));
        cols.push(Signal::new(format!("3sigma_{n}"), "estimate", next()));
        cols.push(Signal::new(format!("-3sigma_{n}"), "estimate", next()));
    }
    cols.push(Signal::new("nees", "estimate", next()));
    cols
}

/// Colour of the current's arrows.
const CURRENT: Rgba = [0.35, 0.75, 1.0, 0.9];
/// Colour of the 3σ ellipsoid.
const ESTIMATE: Rgba = [1.0, 0.45, 0.85, 0.9];

/// Length drawn per m/s of current, m.
pub(super) const ARROW_SCALE: f64 = 10.0;

/// Where the current's handle is (world frame, z down), drawn from `anchor` (the view's centre at
/// the surface): the vortex's centre, or the tip of the arrow of the uniform (or surface) current
/// drawn twice the grid's scale.
pub(super) fn current_handle(imp: &AuvImperfections, anchor: [f64; 2]) -> Option<(String, [f64; 3])> {
    let c = imp.current?;
    Some(match c.kind {
        FlowKind::Vortex => ("current: drag the vortex's centre".into(), [c.center[0], c.center[1], 0.0]),
        _ => (
            "current: drag the arrow's tip to set its direction and speed".into(),
            [anchor[0] + 2.0 * ARROW_SCALE * c.velocity[0], anchor[1] + 2.0 * ARROW_SCALE * c.velocity[1], 0.0],
        ),
    })
}

/// Moves the current's handle to `to` (world frame): see [`current_handle`].
pub(super) fn drag_current(imp: &mut AuvImperfections, anchor: [f64; 2], to: [f64; 3]) -> bool {
    let Some(c) = &mut imp.current else { return false };
    match c.kind {
        FlowKind::Vortex => c.moved_to([to[0], to[1]]),
        _ => c.aimed_at(anchor, [to[0], to[1]], 2.0 * ARROW_SCALE),
    }
}

/// Draws the current as arrows on a 5 × 5 grid over `xr × yr` at three depths, and, at the
/// sample `s`, the 3σ ellipsoid of the position estimate (its three principal sections, axis
/// aligned: the filter's position covariance is nearly diagonal) about the estimate.
pub(super) fn draw(
    imp: &AuvImperfections,
    xr: [f64; 2],
    yr: [f64; 2],
    depth: f64,
    s: Option<&TrackingSample>,
    out: &mut DrawList,
) {
    if let Some(c) = &imp.current {
        if c.kind != FlowKind::Vortex {
            // The arrow the handle drags, at the surface over the view's centre.
            let anchor = [0.5 * (xr[0] + xr[1]), 0.5 * (yr[0] + yr[1]), 0.0];
            arrow(out, anchor, c.velocity.map(|v| 2.0 * v), CURRENT);
        }
        for iz in 0..3 {
            let z = depth * (0.15 + 0.35 * iz as f64);
            for i in 0..5 {
                for j in 0..5 {
                    let p = [
                        xr[0] + (xr[1] - xr[0]) * (i as f64 + 0.5) / 5.0,
                        yr[0] + (yr[1] - yr[0]) * (j as f64 + 0.5) / 5.0,
                        z,
                    ];
                    arrow(out, p, c.velocity(p), CURRENT);
                }
            }
        }
        if c.kind == FlowKind::Vortex {
            out.glyphs.push(Glyph {
                kind: GlyphKind::Marker { radius: 1.5 },
                p_in_world: DVec3::new(c.center[0], c.center[1], 0.0),
                world_from_body: DQuat::IDENTITY,
                color: CURRENT,
            });
        }
    }
    let Some(nav) = s.and_then(|s| s.nav) else { return };
    let c = DVec3::new(nav.estimate[0], nav.estimate[1], nav.estimate[2]);
    let r = [3.0 * nav.sigma[0], 3.0 * nav.sigma[1], 3.0 * nav.sigma[2]];
    let n = 48;
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let points = (0..=n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                let mut d = [0.0; 3];
                d[a] = r[a] * t.cos();
                d[b] = r[b] * t.sin();
                c + DVec3::from_array(d)
            })
            .collect();
        out.lines.push(Polyline { points, color: ESTIMATE, width: 1.5, dashed: false });
    }
}

/// An arrow from `p` along `v` (scaled by [`ARROW_SCALE`]) with a two-stroke head.
fn arrow(out: &mut DrawList, p: [f64; 3], v: [f64; 3], color: Rgba) {
    let (a, d) = (DVec3::from_array(p), DVec3::from_array(v) * ARROW_SCALE);
    let len = d.length();
    if !(len > 1e-6 && len.is_finite()) {
        return;
    }
    let b = a + d;
    let side = d.cross(DVec3::Z).try_normalize().unwrap_or(DVec3::X) * 0.25 * len;
    out.lines.push(Polyline { points: vec![a, b], color, width: 1.5, dashed: false });
    out.lines.push(Polyline {
        points: vec![b - 0.3 * d + side, b, b - 0.3 * d - side],
        color,
        width: 1.5,
        dashed: false,
    });
}
