//! Scene files: TOML -> validated configuration -> a [`crate::sim::scenario::Scenario`].
