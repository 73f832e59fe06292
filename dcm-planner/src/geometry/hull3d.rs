//! 3-D convex hull as half-spaces, by brute force over point triples.
//!
//! O(n⁴) in the number of points, which is fine for the at most a few dozen sole corners it
//! is used on, and robust: no incremental structure to corrupt on near-degenerate input.

use super::support::HalfSpace;

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The facets of the convex hull of `points` as half-spaces `n·p ≤ b` with unit outward
/// normals, one per facet plane. Empty when the points span no volume.
pub fn convex_hull_3d(points: &[[f64; 3]]) -> Vec<HalfSpace> {
    let n = points.len();
    let scale = points
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(1.0);
    let tol = 1e-10 * scale;
    let mut facets: Vec<HalfSpace> = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let normal = cross(sub(points[j], points[i]), sub(points[k], points[i]));
                let len = dot(normal, normal).sqrt();
                if len < 1e-12 * scale * scale {
                    continue; // collinear triple
                }
                let mut normal = normal.map(|v| v / len);
                let mut offset = dot(normal, points[i]);
                let (mut above, mut below) = (false, false);
                for p in points {
                    let d = dot(normal, *p) - offset;
                    above |= d > tol;
                    below |= d < -tol;
                }
                if above && below {
                    continue; // not a supporting plane
                }
                if above {
                    normal = normal.map(|v| -v);
                    offset = -offset;
                }
                let duplicate = facets.iter().any(|f| {
                    (f.offset - offset).abs() < tol
                        && f.normal
                            .iter()
                            .zip(normal)
                            .all(|(a, b)| (a - b).abs() < 1e-9)
                });
                if !duplicate {
                    facets.push(HalfSpace { normal, offset });
                }
            }
        }
    }
    // A flat point set gives two opposite planes through it and nothing else: no volume.
    let has_volume = points
        .iter()
        .any(|p| facets.iter().all(|f| f.distance(*p) < tol))
        && facets.len() >= 4;
    if has_volume { facets } else { Vec::new() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cube_has_six_facets() {
        let mut pts = Vec::new();
        for x in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for z in [0.0, 1.0] {
                    pts.push([x, y, z]);
                }
            }
        }
        pts.push([0.5, 0.5, 0.5]); // inside
        pts.push([0.5, 0.0, 0.0]); // on an edge
        let facets = convex_hull_3d(&pts);
        assert_eq!(facets.len(), 6);
        for f in &facets {
            assert!((f.normal.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(pts.iter().all(|p| f.distance(*p) < 1e-12));
        }
        assert!(facets.iter().any(|f| f.distance([1.5, 0.5, 0.5]) > 0.49));
    }

    #[test]
    fn two_soles_at_different_heights() {
        // A step: rectangles at z = 0 and z = 0.05, offset in x: a prism-like hull.
        let mut pts = Vec::new();
        for (x0, z) in [(0.0, 0.0), (0.3, 0.05)] {
            for (dx, dy) in [(0.1, 0.04), (-0.1, 0.04), (-0.1, -0.04), (0.1, -0.04)] {
                pts.push([x0 + dx, dy, z]);
            }
        }
        let facets = convex_hull_3d(&pts);
        // bottom, top, two sides (y = ±0.04), back and front slanted faces.
        assert_eq!(facets.len(), 6);
        let inside = [0.15, 0.0, 0.025];
        assert!(facets.iter().all(|f| f.distance(inside) < 0.0));
        assert!(facets.iter().any(|f| f.distance([0.15, 0.0, 0.06]) > 0.0));
    }

    #[test]
    fn flat_or_tiny_sets_have_no_volume() {
        assert!(
            convex_hull_3d(&[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0]
            ])
            .is_empty()
        );
        assert!(convex_hull_3d(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]).is_empty());
        assert!(convex_hull_3d(&[]).is_empty());
    }
}
