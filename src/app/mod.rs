//! The winit window and its event loop.
