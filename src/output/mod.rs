//! The headless outputs: every file a command writes goes through [`atomic`] (also in builds
//! without the GPU: `nhsim run`'s CSV and JSON), under unique [`temporaries`] that a signal
//! ([`interrupt`]) or the next run removes; [`claims`] refuses an output that is an input or
//! another output of the same command. With the `app` feature, the recorder
//! ([`record`]: PNG frames, `record --ui` with the app's panels) and the dissertation's figures
//! ([`figures`]) paint on the one offscreen egui [`canvas`] and read pixels back through the
//! render layer's one [`crate::render::Readback`]. [`OutputError`] is the boundary's one error.

pub mod atomic;
pub mod claims;
mod error;
pub mod interrupt;
pub mod temporaries;

#[cfg(feature = "app")]
pub mod canvas;
#[cfg(feature = "app")]
pub mod figures;
#[cfg(feature = "render")]
pub mod gif;
#[cfg(feature = "app")]
pub mod png;
#[cfg(feature = "app")]
pub mod record;
#[cfg(feature = "app")]
pub mod sweep_figure;

pub use error::{human_bytes, OutputError};
