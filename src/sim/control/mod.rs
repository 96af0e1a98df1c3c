//! Controllers and open-loop steering (chapter 3 onward).

pub mod auv_tracking;
pub mod chained;
pub mod imperfect;
pub mod open_loop;
pub mod open_loop_stages;
