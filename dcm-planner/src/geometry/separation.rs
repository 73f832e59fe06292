//! How far apart two convex polygons lie, by the separating axis theorem: two convex
//! polygons are disjoint exactly when the projections on one of their edges' normals are,
//! so the widest gap over those normals is their separation (negative: they overlap).

/// The direction among the edges' normals of `a` and `b` (both signs, unit length) along
/// which `b` lies farthest beyond `a`, and that gap, `min_{q∈b} n·q − max_{p∈a} n·p` (m):
/// positive when the polygons are apart, negative (the overlap's depth along the axis that
/// overlaps least) when they overlap. The corners may run either way round.
pub fn widest_gap(a: &[[f64; 2]], b: &[[f64; 2]]) -> ([f64; 2], f64) {
    let mut best = ([1.0, 0.0], f64::NEG_INFINITY);
    for polygon in [a, b] {
        for i in 0..polygon.len() {
            let (p, q) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
            let length = ex.hypot(ey);
            if length == 0.0 {
                continue;
            }
            for sign in [1.0, -1.0] {
                let n = [sign * ey / length, -sign * ex / length];
                let gap = gap_along(a, b, n);
                if gap > best.1 {
                    best = (n, gap);
                }
            }
        }
    }
    best
}

/// `min_{q∈b} n·q − max_{p∈a} n·p`: how far `b` lies beyond `a` along `n`.
pub fn gap_along(a: &[[f64; 2]], b: &[[f64; 2]], n: [f64; 2]) -> f64 {
    -extent(b, [-n[0], -n[1]]) - extent(a, n)
}

/// `max_{p∈polygon} n·p`: the polygon's support function along `n`.
pub fn extent(polygon: &[[f64; 2]], n: [f64; 2]) -> f64 {
    polygon
        .iter()
        .map(|p| n[0] * p[0] + n[1] * p[1])
        .fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, half: f64) -> Vec<[f64; 2]> {
        vec![
            [x + half, y + half],
            [x - half, y + half],
            [x - half, y - half],
            [x + half, y - half],
        ]
    }

    #[test]
    fn the_widest_gap_is_the_separation_or_the_overlap() {
        // Side by side along y, 0.06 m apart.
        let (n, gap) = widest_gap(&square(0.0, 0.0, 0.04), &square(0.0, 0.14, 0.04));
        assert!(
            (gap - 0.06).abs() < 1e-12 && (n[1] - 1.0).abs() < 1e-12,
            "{n:?} {gap}"
        );
        // Overlapping by 0.02 along x (and more along y).
        let (n, gap) = widest_gap(&square(0.0, 0.0, 0.04), &square(0.06, 0.01, 0.04));
        assert!(
            (gap + 0.02).abs() < 1e-12 && (n[0] - 1.0).abs() < 1e-12,
            "{n:?} {gap}"
        );
        // A turned square apart along a diagonal: its own edge separates them.
        let turned: Vec<[f64; 2]> = [[0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [1.0, 0.0]]
            .iter()
            .map(|d| [0.2 + 0.05 * d[0], 0.2 + 0.05 * d[1]])
            .collect();
        let (n, gap) = widest_gap(&square(0.0, 0.0, 0.04), &turned);
        let expected =
            (0.4 - 0.05) * std::f64::consts::FRAC_1_SQRT_2 - 0.08 * std::f64::consts::FRAC_1_SQRT_2;
        assert!((gap - expected).abs() < 1e-12, "{n:?} {gap} vs {expected}");
    }
}
