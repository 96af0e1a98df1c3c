//! Planners (chapter 6 onward).

pub mod auv_plane;
pub mod auv_poly;
