//! egui panels over the scenario parameter structs.
