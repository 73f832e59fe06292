//! The support region of a set of active soles, in the form the contact constraint uses.

use super::{convex_hull_2d, convex_hull_3d};
use crate::plan::HEIGHT_EPSILON;

/// A half-space `normal·p ≤ offset`, `normal` of unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace {
    /// Unit outward normal (3-D; `z = 0` for a 2-D support's edges).
    pub normal: [f64; 3],
    /// Offset `b`.
    pub offset: f64,
}

impl HalfSpace {
    /// Signed distance of `p` past the boundary (positive outside).
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        self.normal[0] * p[0] + self.normal[1] * p[1] + self.normal[2] * p[2] - self.offset
    }
}

/// Where the eCMP may be at one node.
#[derive(Debug, Clone, PartialEq)]
pub enum SupportRegion {
    /// All soles at one height: `(x, y)` in the polygon's edges' half-spaces, `z = height`.
    Planar {
        /// The ground height.
        height: f64,
        /// The edges of the 2-D hull (normals with `z = 0`).
        edges: Vec<HalfSpace>,
        /// The hull's corners, counter-clockwise.
        corners: Vec<[f64; 2]>,
    },
    /// Soles at different heights: the 3-D hull of all their corners.
    Volume {
        /// The hull's facets.
        facets: Vec<HalfSpace>,
        /// The corners it was built from.
        points: Vec<[f64; 3]>,
    },
}

impl SupportRegion {
    /// The support of soles whose world corners are `corners` (one list per sole).
    /// `None` if they enclose no area (or no volume, at different heights).
    pub fn from_soles(corners: &[Vec<[f64; 3]>]) -> Option<Self> {
        let points: Vec<[f64; 3]> = corners.iter().flatten().copied().collect();
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[2]), h.max(p[2]))
            });
        if points.is_empty() {
            return None;
        }
        if hi - lo <= HEIGHT_EPSILON {
            let hull = convex_hull_2d(&points.iter().map(|p| [p[0], p[1]]).collect::<Vec<_>>());
            if hull.len() < 3 {
                return None;
            }
            let edges = (0..hull.len())
                .map(|i| {
                    let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
                    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                    let len = dx.hypot(dy);
                    // Counter-clockwise hull: the outward normal is the edge turned clockwise.
                    let normal = [dy / len, -dx / len, 0.0];
                    HalfSpace {
                        normal,
                        offset: normal[0] * a[0] + normal[1] * a[1],
                    }
                })
                .collect();
            let height = points.iter().map(|p| p[2]).sum::<f64>() / points.len() as f64;
            Some(Self::Planar {
                height,
                edges,
                corners: hull,
            })
        } else {
            let facets = convex_hull_3d(&points);
            if facets.is_empty() {
                None
            } else {
                Some(Self::Volume { facets, points })
            }
        }
    }

    /// Largest violation of the region's constraints by the point `p` (≤ 0 inside).
    pub fn violation(&self, p: [f64; 3]) -> f64 {
        match self {
            Self::Planar { height, edges, .. } => edges
                .iter()
                .map(|e| e.distance(p))
                .fold((p[2] - height).abs(), f64::max),
            Self::Volume { facets, .. } => facets
                .iter()
                .map(|f| f.distance(p))
                .fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// The point of the region nearest to `p` (Euclidean), exactly: `p` itself inside; else
    /// the nearest of the candidates every optimum is among — for a polygon, the nearest
    /// point of each edge; for a 3-D hull, `p`'s projection on each facet plane where it lies
    /// in the hull, and the nearest point of each segment between two corners (its edges
    /// among them) — every candidate a point of the region, so the answer is inside it up to
    /// round-off, however far `p` is or however thin the hull.
    pub fn nearest_point(&self, p: [f64; 3]) -> [f64; 3] {
        match self {
            Self::Planar {
                height, corners, ..
            } => {
                let q = [p[0], p[1], *height];
                if self.violation(q) <= 0.0 {
                    return q;
                }
                let n = corners.len();
                let best = (0..n)
                    .map(|i| {
                        let (a, b) = (corners[i], corners[(i + 1) % n]);
                        nearest_on_segment([a[0], a[1], *height], [b[0], b[1], *height], q)
                    })
                    .min_by(|a, b| distance2(*a, q).total_cmp(&distance2(*b, q)));
                best.unwrap_or(q)
            }
            Self::Volume { facets, points } => {
                if self.violation(p) <= 0.0 {
                    return p;
                }
                let on_facets = facets.iter().filter_map(|f| {
                    let d = f.distance(p);
                    let q: [f64; 3] = std::array::from_fn(|i| p[i] - d * f.normal[i]);
                    (self.violation(q) <= 1e-12).then_some(q)
                });
                let on_segments = (0..points.len()).flat_map(|i| {
                    (i..points.len()).map(move |j| nearest_on_segment(points[i], points[j], p))
                });
                on_facets
                    .chain(on_segments)
                    .min_by(|a, b| distance2(*a, p).total_cmp(&distance2(*b, p)))
                    .unwrap_or(p)
            }
        }
    }

    /// A point well inside: the centroid of the corners (at the ground height when planar).
    pub fn centre(&self) -> [f64; 3] {
        match self {
            Self::Planar {
                height, corners, ..
            } => {
                let n = corners.len() as f64;
                [
                    corners.iter().map(|c| c[0]).sum::<f64>() / n,
                    corners.iter().map(|c| c[1]).sum::<f64>() / n,
                    *height,
                ]
            }
            Self::Volume { points, .. } => {
                let n = points.len() as f64;
                [0, 1, 2].map(|i| points.iter().map(|p| p[i]).sum::<f64>() / n)
            }
        }
    }
}

fn distance2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]) * (a[i] - b[i])).sum()
}

/// The point of the segment `[a, b]` nearest to `p`.
fn nearest_on_segment(a: [f64; 3], b: [f64; 3], p: [f64; 3]) -> [f64; 3] {
    let ab: [f64; 3] = std::array::from_fn(|i| b[i] - a[i]);
    let len2: f64 = ab.iter().map(|v| v * v).sum();
    if len2 == 0.0 {
        return a;
    }
    let t = ((0..3).map(|i| (p[i] - a[i]) * ab[i]).sum::<f64>() / len2).clamp(0.0, 1.0);
    std::array::from_fn(|i| a[i] + t * ab[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: f64, y: f64, z: f64) -> Vec<[f64; 3]> {
        vec![
            [x + 0.1, y + 0.04, z],
            [x - 0.1, y + 0.04, z],
            [x - 0.1, y - 0.04, z],
            [x + 0.1, y - 0.04, z],
        ]
    }

    #[test]
    fn double_support_on_flat_ground_is_planar() {
        let region =
            SupportRegion::from_soles(&[rect(0.0, 0.1, 0.0), rect(0.0, -0.1, 5e-7)]).unwrap();
        match &region {
            SupportRegion::Planar { edges, corners, .. } => {
                assert_eq!(edges.len(), 4);
                assert_eq!(corners.len(), 4);
            }
            other => panic!("{other:?}"),
        }
        assert!(region.violation([0.0, 0.0, 2.5e-7]) < 1e-9);
        assert!((region.violation([0.0, 0.2, 0.0]) - 0.06).abs() < 1e-6);
        assert!(region.violation([0.0, 0.0, 0.01]) > 0.009);
    }

    #[test]
    fn a_step_up_is_a_volume() {
        let region =
            SupportRegion::from_soles(&[rect(0.0, 0.1, 0.0), rect(0.3, -0.1, 0.05)]).unwrap();
        assert!(matches!(region, SupportRegion::Volume { .. }));
        assert!(region.violation(region.centre()) < 0.0);
        assert!(region.violation([0.15, 0.0, 0.1]) > 0.0);
    }

    #[test]
    fn no_area_no_region() {
        assert!(SupportRegion::from_soles(&[vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]]).is_none());
        assert!(SupportRegion::from_soles(&[]).is_none());
    }
}
