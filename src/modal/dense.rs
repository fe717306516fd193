//! The dense path: every eigenpair of a small system, for small models and as the
//! independent cross-check of the sparse Lanczos path in tests.
//!
//! With K = L Lᵀ (Cholesky of the stiffness, positive definite once the supports hold the
//! span), K φ = λ M φ becomes the standard problem (L⁻¹ M L⁻ᵀ) y = μ y with μ = 1/λ and
//! φ = L⁻ᵀ y. Reducing with K rather than M keeps the low modes, the ones users ask for,
//! at full relative accuracy: they are the *largest* μ.

use crate::error::SolveError;
use crate::sparse::SymCsc;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Mat, Par, Side};

/// Largest system the dense path accepts: six n × n matrices of 2500² doubles are 0.3 GB, and
/// the O(n³) work a few seconds.
pub const MAX_UNKNOWNS: usize = 2500;

/// Every eigenpair (λ ascending, φ M-normalised) of the pencil (K, M); at most
/// [`MAX_UNKNOWNS`] unknowns.
pub fn all_eigenpairs(k: &SymCsc, m: &SymCsc) -> Result<Vec<(f64, Vec<f64>)>, SolveError> {
    let n = k.dim();
    if n > MAX_UNKNOWNS {
        return Err(SolveError::new(format!(
            "the dense solver takes at most {MAX_UNKNOWNS} unknowns and this system has {n}: it would hold \
             about {:.1} GB and take O(n³) = {:.1e} operations; use the Lanczos solver (the default)",
            6.0 * 8.0 * (n as f64).powi(2) / 1e9,
            (n as f64).powi(3)
        )));
    }
    let kd = k.to_dense();
    let md = m.to_dense();
    let kmat = Mat::from_fn(n, n, |i, j| kd[i][j]);
    let llt = kmat.llt(Side::Lower).map_err(|_| {
        SolveError::new(
            "the stiffness matrix is not positive definite: is the span held at both ends?",
        )
    })?;
    let l = llt.L();
    // C = L⁻¹ M L⁻ᵀ: X = L⁻¹ M, then C = L⁻¹ Xᵀ (M symmetric)
    let mut x = Mat::from_fn(n, n, |i, j| md[i][j]);
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq);
    let mut c = x.transpose().to_owned();
    solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
    // symmetrise against round-off
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| SolveError::no_convergence("dense symmetric eigensolver did not converge"))?;
    let mu = evd.S();
    let mut y = evd.U().to_owned();
    // φ = L⁻ᵀ y
    solve_upper_triangular_in_place(l.transpose(), y.as_mut(), Par::Seq);
    let mut pairs: Vec<(f64, Vec<f64>)> = Vec::with_capacity(n);
    for i in 0..n {
        let mu_i = mu[i];
        if mu_i <= 0.0 {
            return Err(SolveError::new("the mass matrix is not positive definite"));
        }
        // yᵀy = 1 gives φᵀKφ = 1 and φᵀMφ = μ
        let scale = 1.0 / mu_i.sqrt();
        pairs.push((1.0 / mu_i, (0..n).map(|r| y[(r, i)] * scale).collect()));
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(pairs)
}
