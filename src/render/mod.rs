//! The wgpu renderer: one [`Renderer`] draws a [`crate::sim::draw::DrawList`] into a [`Target`].
