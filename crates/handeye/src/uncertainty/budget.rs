//! Error budgets: first-order errors as linear functions of named, independent error sources.
//!
//! An estimate's left-tangent error (`exp(ε)·T̂ = T`, `ε = (ω, v)`, rad and mm) is modelled as
//! `ε = Σ_k J_k·δ_k` with independent sources `δ_k ~ N(0, Σ_k)` ([`Sources`]). Unlike a bare
//! covariance, a [`Linear`] error keeps which source each part comes from, so that estimates
//! that share a source (every configuration of the static method shares the board, the world
//! and flange frames and the intrinsics) are correlated correctly when they are combined — as
//! in a mean, whose error is `(1/N)·Σ ε_i` to first order — and so that the covariance can be
//! split into each source's contribution `J_k·Σ_k·J_kᵀ`.

use nalgebra::{DMatrix, Matrix6};

/// The independent error sources, by index.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sources {
    names: Vec<String>,
    covariances: Vec<DMatrix<f64>>,
}

impl Sources {
    /// No sources.
    pub fn new() -> Self {
        Self::default()
    }

    /// Register a source with its covariance (`d × d`); returns its index.
    pub fn add(&mut self, name: impl Into<String>, covariance: DMatrix<f64>) -> usize {
        self.names.push(name.into());
        self.covariances.push(covariance);
        self.names.len() - 1
    }

    /// A source's name.
    pub fn name(&self, k: usize) -> &str {
        &self.names[k]
    }

    /// A source's covariance.
    pub fn covariance(&self, k: usize) -> &DMatrix<f64> {
        &self.covariances[k]
    }

    /// Number of sources.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// `true` if there is none.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// A 6-vector error `ε = Σ_k J_k·δ_k` (each `J_k` is `6 × d_k`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Linear {
    terms: Vec<(usize, DMatrix<f64>)>,
}

impl Linear {
    /// No error.
    pub fn zero() -> Self {
        Self::default()
    }

    /// `ε = J·δ_k`.
    pub fn of(source: usize, jacobian: DMatrix<f64>) -> Self {
        Self {
            terms: vec![(source, jacobian)],
        }
    }

    /// `ε = δ_k` for a 6-dimensional source.
    pub fn identity(source: usize) -> Self {
        Self::of(source, DMatrix::identity(6, 6))
    }

    /// `self + other` (terms of one source are added).
    pub fn plus(mut self, other: &Linear) -> Self {
        for (k, j) in &other.terms {
            match self.terms.iter_mut().find(|(s, _)| s == k) {
                Some((_, m)) => *m += j,
                None => self.terms.push((*k, j.clone())),
            }
        }
        self
    }

    /// `M·ε`.
    pub fn map(&self, m: &Matrix6<f64>) -> Self {
        let m = DMatrix::from_column_slice(6, 6, m.as_slice());
        Self {
            terms: self.terms.iter().map(|(k, j)| (*k, &m * j)).collect(),
        }
    }

    /// The Jacobian `J_k` of source `k`, if the error depends on it.
    pub fn jacobian(&self, source: usize) -> Option<&DMatrix<f64>> {
        self.terms.iter().find(|(k, _)| *k == source).map(|(_, j)| j)
    }

    /// `s·ε`.
    pub fn scaled(&self, s: f64) -> Self {
        Self {
            terms: self.terms.iter().map(|(k, j)| (*k, j * s)).collect(),
        }
    }

    /// The mean `(1/N)·Σ ε_i` of errors (of estimates close enough to share a tangent space).
    pub fn mean(items: &[Linear]) -> Self {
        let n = items.len().max(1) as f64;
        items.iter().fold(Linear::zero(), |acc, e| acc.plus(e)).scaled(1.0 / n)
    }

    /// Each source's contribution `J_k·Σ_k·J_kᵀ`, in the order of the terms.
    pub fn contributions(&self, sources: &Sources) -> Vec<(usize, Matrix6<f64>)> {
        self.terms
            .iter()
            .map(|(k, j)| {
                let c = j * &sources.covariances[*k] * j.transpose();
                (*k, Matrix6::from_iterator(c.iter().copied()))
            })
            .collect()
    }

    /// The covariance `Σ_k J_k·Σ_k·J_kᵀ`.
    pub fn covariance(&self, sources: &Sources) -> Matrix6<f64> {
        self.contributions(sources).iter().map(|(_, c)| c).sum()
    }

    /// The covariance between two errors, `E[ε_a·ε_bᵀ] = Σ_k J_ak·Σ_k·J_bkᵀ`.
    pub fn cross_covariance(&self, other: &Linear, sources: &Sources) -> Matrix6<f64> {
        let mut c = DMatrix::zeros(6, 6);
        for (k, ja) in &self.terms {
            if let Some((_, jb)) = other.terms.iter().find(|(s, _)| s == k) {
                c += ja * &sources.covariances[*k] * jb.transpose();
            }
        }
        Matrix6::from_iterator(c.iter().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    #[test]
    fn shared_sources_do_not_average_out() {
        let mut s = Sources::new();
        let shared = s.add("shared", DMatrix::identity(6, 6) * 4.0);
        let own: Vec<usize> = (0..4)
            .map(|i| s.add(format!("own {i}"), DMatrix::identity(6, 6)))
            .collect();
        let items: Vec<Linear> = own
            .iter()
            .map(|k| Linear::identity(shared).plus(&Linear::identity(*k)))
            .collect();
        let m = Linear::mean(&items);
        // var = 4 (shared, not reduced) + 1/4 (independent, reduced by N).
        let c = m.covariance(&s);
        assert!((c - Matrix6::identity() * 4.25).norm() < 1e-12, "{c}");
        assert!((items[0].cross_covariance(&items[1], &s) - Matrix6::identity() * 4.0).norm() < 1e-12);
        let parts = m.contributions(&s);
        assert_eq!(parts.len(), 5);
        assert!((parts[0].1 - Matrix6::identity() * 4.0).norm() < 1e-12);
    }

    #[test]
    fn a_linear_map_transforms_the_covariance() {
        let mut s = Sources::new();
        let k = s.add("a", DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 2.0, 3.0])));
        let mut j = DMatrix::zeros(6, 3);
        j[(0, 0)] = 1.0;
        j[(4, 1)] = 2.0;
        j[(5, 2)] = -1.0;
        let e = Linear::of(k, j.clone());
        let m = Matrix6::from_fn(|r, c| (r * 6 + c) as f64 * 0.1 - 1.0);
        let direct = {
            let md = DMatrix::from_column_slice(6, 6, m.as_slice());
            let jj = &md * &j;
            let c = &jj * s.covariances[k].clone() * jj.transpose();
            Matrix6::from_iterator(c.iter().copied())
        };
        assert!((e.map(&m).covariance(&s) - direct).norm() < 1e-12);
    }
}
