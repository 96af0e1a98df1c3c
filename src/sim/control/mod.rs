//! Controllers and open-loop steering (chapter 3 onward).

pub mod chained;
pub mod open_loop;
