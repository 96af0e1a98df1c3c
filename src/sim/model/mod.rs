//! Vehicle models and canonical forms (chapter 1).

pub mod car;
pub mod chained;
pub mod hopping;
pub mod power;
pub mod unicycle;
