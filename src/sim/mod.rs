//! The simulation core: math, vehicle models, controllers and scenarios.
//!
//! Nothing here depends on the GPU, the window or the UI. What a scenario wants shown it says
//! through [`draw::DrawList`].

pub mod budget;
pub mod control;
pub mod draw;
pub mod error;
pub mod math;
pub mod mission;
pub mod model;
pub mod parallel;
pub mod params;
pub mod physics;
pub mod plan;
pub mod robust;
pub mod run;
pub mod scenario;
pub mod uav;
pub mod world;

pub use error::SimError;
