//! Controllers and open-loop steering (chapter 3 onward).

pub mod open_loop;
pub mod chained;
