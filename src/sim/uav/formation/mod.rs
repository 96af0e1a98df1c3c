//! Section 7.3: cooperative formation control of unicycle UAVs.
//!
//! Per UAV i (7.3.1): φ_i = (x_i + L cos θ_i, y_i + L sin θ_i), φ̇_i = γ_i with
//! γ_i = [[cos θ, −L sin θ], [sin θ, L cos θ]] (v_i, ω_i). The desired point (7.3.2) is
//! φ_i^d = φ^d + d_i1 e1 + d_i2 e2 in the Frenet frame of the desired trajectory; (7.3.3) sets
//! ζ_i = φ_i − φ_i^d and γ_i = φ̇_i^d − ζ_i + u_i′, so ζ̇_i = −ζ_i + u_i′ (7.3.4). The cooperative
//! control with the virtual leader (η_0 ≡ 0) is (7.3.7):
//! u_i = Σ_j s_ij/(Σ_k s_ik) K_c (s_ij η_j), j, k = 0..q, and u_i′ adds the repulsion (7.3.9).
//!
//! The folder, in the order a reader meets the law:
//! - [`params`]: [`params::FormationParams`] (team, shape, trajectory, law, repulsion, limits),
//!   validation and the panel's entries;
//! - [`trajectory`]: the virtual leader ((7.3.8), circles) and its Frenet frame;
//! - [`sensing`]: the sampled sensing graph s_ij (S1–S3 or range) and the weights of (7.3.7);
//! - [`law`]: (7.3.1), (7.3.3), (7.3.7) and the repulsion (7.3.9) at one RK4 stage;
//! - [`candidates`], [`headings`]: what the law is handed each stage without recomputing it (the
//!   pairs within reach, the headings' sines);
//! - [`flight`]: [`flight::Formation`], one sampling period at a time in RK4 substeps;
//! - [`run`]: recorded runs ([`run::run_formation`]) and independent groups on threads, with
//!   [`separation`] measuring the least distance between UAVs every step.
//!
//! Readings:
//! - **Sensing.** [`params::SensingMode::Switching`] draws S1, S2 or S3 of section 7.4.1 (6 UAVs) uniformly
//!   with a seeded generator at each sampling period; [`params::SensingMode::Range`] sets s_ij = 1 when
//!   UAV j is within `sensing_range` of UAV i, found through a uniform grid. Which UAVs sense the
//!   virtual leader (s_i0) is `leader_sensed_by`; the default is UAV 1 only, since row 1 of
//!   S1–S3 senses nobody else and every other UAV reaches UAV 1 through them.
//! - **Sampled graph.** The sensing graph and the repulsion neighbour candidates are taken at the
//!   start of each step (the sampling period is dt) and held through the RK4 stages.
//! - **Repulsion (7.3.9).** The printed ρ = α (l − ‖D‖)/(‖D‖ − (r_i + r_k)) is infinite at
//!   contact and negative inside; we cap it at `rho_max` (also for ‖D‖ ≤ contact). Because the
//!   law acts on φ_i, L ahead of the UAV, the contact distance uses r_i + r_k + 2L (and
//!   r_i + L + R_k for obstacles), so that keeping the φ's apart keeps the UAVs' envelopes apart.
//! - **Waypoint trajectory (7.3.8).** The printed ẏ^d = V_s/√(1 + (dx/dy)²) loses the sign of
//!   dy/dx; we use ẏ^d = (dy^d/dx^d) ẋ^d. ẋ^d carries the sign of x_n − x_1 and e1 (printed for
//!   increasing x) is flipped with it, e2 = e1 turned +90°. The leader stops at the last waypoint.
//! - **Circle (section 7.3.3).** e1 = (−sin ωt, cos ωt), e2 = (cos ωt, sin ωt) as printed (e2 is
//!   e1 turned −90° there).
//! - **Limits.** With `limits` on, v is clamped to [v_min, v_max] and |ω| to omega_max; off (the
//!   default) reproduces the text.
//! - **Lossy links (issue 18).** With `links` set, each period every sensing link j → i and
//!   every s_i0 is lost with probability `drop_probability` (a keyed draw,
//!   [`crate::sim::robust::link`]): a lost link is out of N_i and its weight out of (7.3.7) for
//!   that period. With `delay` = k the neighbours' η_j are the ζ_j measured at the start of the
//!   period k periods before (UAV i's own ζ_i stays current). Off by default: the text.
//! - **Wind (issue 18).** With `wind` set, its velocity at each UAV is added to the UAV's ground
//!   velocity in (7.1.1); the law's (v, ω) are air-relative and it does not know of the wind, so
//!   (7.3.4) gains `+ w` and the error settles to an offset instead of zero.

pub mod candidates;
pub mod flight;
pub mod headings;
pub mod law;
pub mod params;
pub mod run;
pub mod sensing;
pub mod separation;
pub mod trajectory;
