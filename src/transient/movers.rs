//! Moving devices: their fixed data and per-run state, the rank-one terms they add to the
//! effective matrix, and the Woodbury correction of the fixed factor.

use super::Transient;
use crate::banded::BandMatrix;
use crate::fe::PointCoupling;
use crate::model::{Absorber, Motion};

/// How the effective matrix follows a moving device (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RobotUpdate {
    /// Rank-k Woodbury correction of the fixed factor.
    #[default]
    Woodbury,
    /// Re-factor the band every step.
    Refactor,
}

/// A moving attachment's fixed data.
#[derive(Debug, Clone)]
pub(super) struct Mover {
    pub(super) index: usize,
    pub(super) rest_m: f64,
    pub(super) mass_kg: f64,
    pub(super) absorber: Option<Absorber>,
    pub(super) motion: Motion,
}

/// The per-run state of a moving device.
#[derive(Debug, Clone)]
pub(super) struct MoverState {
    pub(super) pc: PointCoupling,
    pub(super) y: f64,
    pub(super) yd: f64,
    pub(super) ydd: f64,
    /// K*⁻¹ e_d for the host element's DOFs (Woodbury only)
    pub(super) z: [Vec<f64>; crate::element::LOCAL],
    pub(super) zdofs: [Option<usize>; crate::element::LOCAL],
    pub(super) g: f64,
    pub(super) s: f64,
    pub(super) d: f64,
    pub(super) ry: f64,
}

impl Transient {
    /// Recomputes z_d = K*⁻¹ e_d for the DOFs of a moving device's host element, reusing
    /// the ones it already has.
    pub(super) fn refresh_z(&self, s: &mut MoverState) {
        let n = self.sys.len();
        let mut old: Vec<(Option<usize>, Vec<f64>)> = s
            .zdofs
            .iter()
            .zip(s.z.iter_mut())
            .map(|(d, z)| (*d, std::mem::take(z)))
            .collect();
        for a in 0..s.pc.dofs.len() {
            let d = s.pc.dofs[a];
            s.zdofs[a] = d;
            let Some(d) = d else {
                s.z[a] = Vec::new();
                continue;
            };
            if let Some(slot) = old
                .iter_mut()
                .find(|(od, z)| *od == Some(d) && !z.is_empty())
            {
                s.z[a] = std::mem::take(&mut slot.1);
            } else {
                let mut z = vec![0.0; n];
                z[d] = 1.0;
                self.ldl.solve_in_place(&mut z);
                s.z[a] = z;
            }
        }
    }
}

/// Adds `g N Nᵀ` of the point `pc` into the band `a`.
pub(super) fn add_outer(a: &mut BandMatrix<f64>, pc: &PointCoupling, g: f64) {
    for (i, j, v) in pc.outer(g) {
        a.add(i, j, v);
    }
}

/// Corrects x = K*⁻¹ rhs to (K* + U G Uᵀ)⁻¹ rhs, U = [N₁ … N_k], G = diag(gᵢ):
/// x ← x − W (G⁻¹ + UᵀW)⁻¹ Uᵀx with W = K*⁻¹U = Σₐ Nᵢₐ zₐ.
pub(super) fn woodbury(movers: &[MoverState], x: &mut [f64], cap: &mut [f64], h: &mut [f64]) {
    let k = movers.len();
    // K*⁻¹ N_j evaluated at DOF d: Σ_b N_jb z_jb[d]
    let wj_at = |j: usize, d: usize| -> f64 {
        let s = &movers[j];
        (0..s.zdofs.len())
            .filter(|&b| s.zdofs[b].is_some())
            .map(|b| s.pc.weights[b] * s.z[b][d])
            .sum()
    };
    for i in 0..k {
        h[i] = movers[i].pc.displacement(x);
        for j in 0..k {
            let si = &movers[i];
            let mut v = 0.0;
            for a in 0..si.pc.dofs.len() {
                if let Some(d) = si.pc.dofs[a] {
                    v += si.pc.weights[a] * wj_at(j, d);
                }
            }
            cap[i * k + j] = v + if i == j { 1.0 / si.g } else { 0.0 };
        }
    }
    // the capacitance is symmetric positive definite: elimination without pivoting
    for c in 0..k {
        let piv = cap[c * k + c];
        for rr in c + 1..k {
            let f = cap[rr * k + c] / piv;
            for cc in c..k {
                cap[rr * k + cc] -= f * cap[c * k + cc];
            }
            h[rr] -= f * h[c];
        }
    }
    for c in (0..k).rev() {
        let mut s = h[c];
        for cc in c + 1..k {
            s -= cap[c * k + cc] * h[cc];
        }
        h[c] = s / cap[c * k + c];
    }
    for (j, s) in movers.iter().enumerate() {
        for b in 0..s.zdofs.len() {
            if s.zdofs[b].is_some() {
                let f = h[j] * s.pc.weights[b];
                for (xi, zi) in x.iter_mut().zip(&s.z[b]) {
                    *xi -= f * zi;
                }
            }
        }
    }
}
