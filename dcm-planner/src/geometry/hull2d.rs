//! 2-D convex hull (Andrew's monotone chain) and polygon tests.

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// The convex hull of `points`, counter-clockwise, without collinear or repeated points.
/// Fewer than three points come back for degenerate input (all equal or collinear).
pub fn convex_hull_2d(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
    if pts.len() < 3 {
        return pts;
    }
    // Tolerance on the turn test, scaled to the point set, so near-collinear points drop out.
    let scale = pts
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(1.0);
    let eps = 1e-12 * scale * scale;
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= eps
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    if hull.len() < 3 {
        // All collinear: the two extremes.
        hull.truncate(2);
    }
    hull
}

/// Signed area (positive for counter-clockwise order).
pub fn polygon_area(corners: &[[f64; 2]]) -> f64 {
    let n = corners.len();
    (0..n)
        .map(|i| {
            let (a, b) = (corners[i], corners[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

/// Whether `corners`, in the given order, form a strictly convex polygon with area
/// (either orientation; no three consecutive corners collinear, no self-intersection).
pub fn is_convex_polygon(corners: &[[f64; 2]]) -> bool {
    let n = corners.len();
    if n < 3 {
        return false;
    }
    let area = polygon_area(corners);
    if area.abs() < 1e-12 {
        return false;
    }
    let sign = area.signum();
    let turns_ok = (0..n)
        .all(|i| cross(corners[i], corners[(i + 1) % n], corners[(i + 2) % n]) * sign > 1e-14);
    // Turning one way is not enough (a pentagram does): the corners must also go round in
    // the hull's order, i.e. be a rotation of the counter-clockwise hull.
    let mut ccw = corners.to_vec();
    if sign < 0.0 {
        ccw.reverse();
    }
    let hull = convex_hull_2d(&ccw);
    turns_ok
        && hull.len() == n
        && hull
            .iter()
            .position(|h| *h == ccw[0])
            .is_some_and(|s| (0..n).all(|i| hull[(s + i) % n] == ccw[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_inner_and_edge_points() {
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
            [0.5, 0.0],
            [1.0, 1.0],
        ];
        let hull = convex_hull_2d(&pts);
        assert_eq!(hull, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert!((polygon_area(&hull) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn degenerate_hulls() {
        assert_eq!(convex_hull_2d(&[]).len(), 0);
        assert_eq!(convex_hull_2d(&[[1.0, 1.0], [1.0, 1.0]]).len(), 1);
        assert_eq!(
            convex_hull_2d(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [0.5, 0.5]]),
            vec![[0.0, 0.0], [2.0, 2.0]]
        );
    }

    #[test]
    fn convexity() {
        assert!(is_convex_polygon(&[
            [0.1, 0.04],
            [0.1, -0.04],
            [-0.1, -0.04],
            [-0.1, 0.04]
        ]));
        assert!(is_convex_polygon(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]));
        // A dart (not convex), a bow tie (self-intersecting), collinear, too few corners.
        assert!(!is_convex_polygon(&[
            [0.0, 0.0],
            [2.0, 1.0],
            [0.0, 2.0],
            [0.5, 1.0]
        ]));
        assert!(!is_convex_polygon(&[
            [0.0, 0.0],
            [1.0, 1.0],
            [1.0, 0.0],
            [0.0, 1.0]
        ]));
        assert!(!is_convex_polygon(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]));
        assert!(!is_convex_polygon(&[[0.0, 0.0], [1.0, 0.0]]));
        // A pentagram traced with consistent turns winds twice: not convex.
        let star: Vec<[f64; 2]> = (0..5)
            .map(|i| {
                let a = std::f64::consts::TAU * (2 * i) as f64 / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(!is_convex_polygon(&star));
    }
}
