//! The headless outputs: every file a command writes goes through [`atomic`] (also in builds
//! without the GPU: `nhsim run`'s CSV and JSON); with the `app` feature, the recorder
//! ([`record`]: PNG frames, `record --ui` with the app's panels) and the dissertation's figures
//! ([`figures`]) paint on the one offscreen egui [`canvas`] and read pixels back through the
//! render layer's one [`crate::render::Readback`]. [`OutputError`] is the boundary's one error.

pub mod atomic;
mod error;

#[cfg(feature = "app")]
pub mod canvas;
#[cfg(feature = "app")]
pub mod figures;
#[cfg(feature = "app")]
pub mod png;
#[cfg(feature = "app")]
pub mod record;

pub use error::OutputError;
