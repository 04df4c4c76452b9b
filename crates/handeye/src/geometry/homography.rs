//! Plane-to-image homographies by the normalized direct linear transform (Hartley).

use nalgebra::{DMatrix, Matrix3, Point2, Vector3};

/// The homography `H` with `q ~ H·(p, 1)` that best fits the pairs in the algebraic sense after
/// Hartley normalization (centroid to the origin, mean distance √2), scaled to `H[(2,2)] = 1`
/// where possible. `None` with fewer than 4 pairs or a degenerate configuration.
pub fn fit_homography(from: &[Point2<f64>], to: &[Point2<f64>]) -> Option<Matrix3<f64>> {
    if from.len() != to.len() || from.len() < 4 {
        return None;
    }
    let (tf, nf) = normalization(from)?;
    let (tt, nt) = normalization(to)?;
    let n = from.len();
    let mut a = DMatrix::<f64>::zeros(2 * n, 9);
    for k in 0..n {
        let (x, y) = (nf[k].x, nf[k].y);
        let (u, v) = (nt[k].x, nt[k].y);
        let rows = [
            [x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, -u],
            [0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, -v],
        ];
        for (r, row) in rows.iter().enumerate() {
            for (c, val) in row.iter().enumerate() {
                a[(2 * k + r, c)] = *val;
            }
        }
    }
    // Null vector of A: eigenvector of AᵀA with the smallest eigenvalue (picked, not assumed
    // sorted).
    let ata = a.transpose() * &a;
    let eig = ata.symmetric_eigen();
    let i = eig.eigenvalues.imin();
    let h = eig.eigenvectors.column(i);
    let hn = Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);
    let h = tt.try_inverse()? * hn * tf;
    let scale = if h[(2, 2)].abs() > 1e-12 { h[(2, 2)] } else { h.norm() };
    let h = h / scale;
    h.iter().all(|x| x.is_finite()).then_some(h)
}

/// Apply a homography to a point; `None` at infinity.
pub fn apply(h: &Matrix3<f64>, p: &Point2<f64>) -> Option<Point2<f64>> {
    let q = h * Vector3::new(p.x, p.y, 1.0);
    (q.z.abs() > 1e-300).then(|| Point2::new(q.x / q.z, q.y / q.z))
}

fn normalization(p: &[Point2<f64>]) -> Option<(Matrix3<f64>, Vec<Point2<f64>>)> {
    let n = p.len() as f64;
    let c = p.iter().fold(nalgebra::Vector2::zeros(), |a, q| a + q.coords) / n;
    let d = p.iter().map(|q| (q.coords - c).norm()).sum::<f64>() / n;
    if !(d > 1e-12 && d.is_finite()) {
        return None;
    }
    let s = std::f64::consts::SQRT_2 / d;
    let t = Matrix3::new(s, 0.0, -s * c.x, 0.0, s, -s * c.y, 0.0, 0.0, 1.0);
    Some((t, p.iter().map(|q| Point2::from((q.coords - c) * s)).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_homography() {
        let h = Matrix3::new(520.0, 12.0, 300.0, -8.0, 510.0, 220.0, 0.0003, -0.0002, 1.0);
        let from: Vec<Point2<f64>> = (0..6)
            .flat_map(|r| (0..9).map(move |c| Point2::new(c as f64 * 0.03, r as f64 * 0.03)))
            .collect();
        let to: Vec<Point2<f64>> = from.iter().map(|p| apply(&h, p).unwrap()).collect();
        let est = fit_homography(&from, &to).unwrap();
        assert!((est - h).norm() / h.norm() < 1e-9, "{est}");
        assert!(fit_homography(&from[..3], &to[..3]).is_none());
        let same = vec![Point2::new(1.0, 1.0); 5];
        assert!(fit_homography(&same, &same).is_none());
    }
}
