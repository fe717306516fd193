//! The one sparse pattern and the one symmetric scatter of element and device blocks.
//!
//! The pattern holds every element's block (4×4 on (w, θ) taut, 6×6 on (w, θ) and the two
//! bubbles of the taut quintic, 7×7 on (u, w, θ) and the
//! axial bubble sagged, 6×6 on the static problem's (u, w, θ)), every absorber with its
//! host element's transverse unknowns and every Stockbridge damper's arm tips with theirs,
//! so that K, M and every
//! damping matrix share it. Blocks are scattered element by element, in mesh order, then the
//! devices in model order: each entry's sum is formed in that order, the same for every
//! command.

use super::coupling::{ClampCoupling, PointCoupling};
use super::dofs::DofMap;
use crate::mesh::Mesh;
use crate::sparse::{Pattern, SymCsc};
use std::sync::Arc;

/// The pattern of the system numbered by `dofs` on `mesh`, with the absorbers of
/// `attachments` (couplings in model order; empty for the static problem) and the arm tips
/// of the Stockbridge dampers at `clamps` (model order), each coupled to its clamp's element.
pub fn pattern(
    dofs: &DofMap,
    mesh: &Mesh,
    attachments: &[PointCoupling],
    clamps: &[ClampCoupling],
) -> Arc<Pattern> {
    let mut pairs = Vec::new();
    let mut block = |d: &[Option<usize>]| {
        for a in d.iter().flatten() {
            for b in d.iter().flatten() {
                pairs.push((*a, *b));
            }
        }
    };
    for e in 0..mesh.elements() {
        block(&dofs.block_dofs(e));
    }
    for (a, pc) in attachments.iter().enumerate() {
        if let Some(y) = dofs.absorber[a] {
            pairs.push((y, y));
            for d in pc.dofs.iter().flatten() {
                pairs.push((y, *d));
            }
        }
    }
    for (cc, tips) in clamps.iter().zip(&dofs.stockbridge) {
        let all: Vec<usize> = cc
            .point
            .dofs
            .iter()
            .chain(tips)
            .flatten()
            .copied()
            .collect();
        for a in &all {
            for b in &all {
                pairs.push((*a, *b));
            }
        }
    }
    Arc::new(Pattern::from_pairs(dofs.len, pairs))
}

/// Adds the symmetric block `blk` on the global unknowns `d` (`None`: held, skipped) to
/// `mat`, from its lower triangle.
pub fn add_block<const N: usize>(mat: &mut SymCsc, d: &[Option<usize>; N], blk: &[[f64; N]; N]) {
    for a in 0..N {
        for b in 0..=a {
            if let (Some(i), Some(j)) = (d[a], d[b]) {
                mat.add_sym(i, j, blk[a][b]);
            }
        }
    }
}
