//! nhsim — an interactive simulator and teaching tool for the control of nonholonomic systems,
//! after Yuan, *Control of Nonholonomic Systems* (2009).
//!
//! The layers (see `ARCHITECTURE.md`):
//!
//! ```text
//!       app (winit window, egui panels)      output (run files, record PNGs, figures)
//!                  \                              /
//!                   render  (wgpu: one Renderer, draws into a Target it is handed)
//!                                    |
//!                  scene (TOML -> validated config -> a Scenario)
//!                                    |
//!    sim: scenarios, vehicles, controllers, world, integrators, math
//! ```
//!
//! `sim` and `scene` never import wgpu, winit, egui or image; they build and test with
//! `cargo test --lib --no-default-features`.
#![warn(missing_docs)]
// Index loops over state components read like the equations they implement.
#![allow(clippy::needless_range_loop)]
// On wasm32 a `std::fs::File` has no `Drop` (no file system): the explicit closes before a
// rename or a discard are for the native targets.
#![cfg_attr(target_arch = "wasm32", allow(clippy::drop_non_drop))]

pub mod lesson;
pub mod scene;
pub mod sim;

#[cfg(feature = "render")]
pub mod render;

pub mod output;

pub mod sweep;

#[cfg(feature = "app")]
pub mod ui;

#[cfg(feature = "app")]
pub mod app;
