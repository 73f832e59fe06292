//! Convex hulls of sole corners and the support regions built from them, as half-spaces.
//!
//! Written here rather than taken from a crate: the inputs are a handful of points (the
//! corners of at most two soles), and what the transcription needs is the half-space form
//! `a·p ≤ b` with unit normals and merged coplanar facets, which the hull crates do not give
//! (they return vertex lists or triangulated facets).

mod hull2d;
mod hull3d;
mod separation;
mod support;

pub use hull2d::{convex_hull_2d, is_convex_polygon, polygon_area};
pub use hull3d::convex_hull_3d;
pub use separation::{extent, gap_along, widest_gap};
pub use support::{HalfSpace, SupportRegion};
