//! Headless recording of frames to PNG.
