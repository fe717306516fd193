//! The one sparse pattern and the one symmetric scatter of element and device blocks.
//!
//! The pattern holds every element's block (4×4 on (w, θ) taut, 6×6 on (w, θ) and the two
//! bubbles of the taut quintic, 7×7 on (u, w, θ) and the
//! axial bubble sagged, 11×11 on (u, w, θ), the three axial and two transverse bubbles of
//! the sagged quintic, 6×6 on the static problem's (u, w, θ)), every absorber with its
//! host element's transverse unknowns and every Stockbridge damper's arm tips with theirs,
//! so that K, M and every
//! damping matrix share it. Blocks are scattered element by element, in mesh order, then the
//! devices in model order: each entry's sum is formed in that order, the same for every
//! command.

use super::coupling::{ClampCoupling, PointCoupling};
use super::dofs::{DofMap, Fields};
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
    // one element block's worth per element, reserved once
    let width = dofs.block_dofs(0).len();
    let mut pairs = Vec::with_capacity(width * width * mesh.elements());
    let mut block = |d: &[Option<usize>]| {
        for a in d.iter().flatten() {
            for b in d.iter().flatten() {
                pairs.push((*a, *b));
            }
        }
    };
    // the blocks of [`DofMap::block_dofs`], as arrays (no vector per element)
    let taut = dofs.fields() == Fields::Taut;
    let bubble = if taut {
        !dofs.interior.is_empty()
    } else {
        !dofs.bubble.is_empty()
    };
    for e in 0..mesh.elements() {
        match (taut, bubble) {
            (true, false) => block(&dofs.element_dofs(e)),
            (true, true) => block(&dofs.local_dofs(e)),
            (false, false) => block(&dofs.frame_dofs(e)),
            (false, true) if dofs.element == crate::element::Kind::Cubic => {
                block(&dofs.frame_dofs_with_bubble(e))
            }
            (false, true) => block(&dofs.frame_dofs_quintic(e)),
        }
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
    recent_or_built(dofs.len, pairs)
}

/// Patterns this thread built last, with the (dimension, pairs) each was built from, most
/// recent first.
type Recent = Vec<(usize, Vec<(usize, usize)>, Arc<Pattern>)>;

/// How many patterns each thread keeps: a study configuration discretises twice (the modal
/// mesh and the harmonic one), and its neighbours mostly repeat both element counts.
const RECENT_PATTERNS: usize = 4;

thread_local! {
    static RECENT: std::cell::RefCell<Recent> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The pattern of `pairs` on `n` unknowns: one this thread built from the same pairs, or a
/// new one. A pattern is a function of its pairs alone, so the result is the same either
/// way; a study's configurations, whose meshes mostly share their element counts, then sort
/// the pairs once per thread instead of once per configuration.
fn recent_or_built(n: usize, pairs: Vec<(usize, usize)>) -> Arc<Pattern> {
    RECENT.with(|cell| {
        let mut recent = cell.borrow_mut();
        if let Some(at) = recent.iter().position(|(m, p, _)| *m == n && *p == pairs) {
            let entry = recent.remove(at);
            let pattern = entry.2.clone();
            recent.insert(0, entry);
            return pattern;
        }
        let pattern = Arc::new(Pattern::from_pairs(n, pairs.iter().copied()));
        recent.truncate(RECENT_PATTERNS - 1);
        recent.insert(0, (n, pairs, pattern.clone()));
        pattern
    })
}

/// Adds the symmetric blocks `blk_k` to `k` and `blk_m` to `m` (on one pattern) on the global
/// unknowns `d`, as [`add_block`] of each, with each entry's place looked up once for both.
pub fn add_blocks<const N: usize>(
    k: &mut SymCsc,
    m: &mut SymCsc,
    d: &[Option<usize>; N],
    blk_k: &[[f64; N]; N],
    blk_m: &[[f64; N]; N],
) {
    debug_assert!(Arc::ptr_eq(k.pattern(), m.pattern()));
    let pattern = k.pattern().clone();
    for a in 0..N {
        for b in 0..=a {
            if let (Some(i), Some(j)) = (d[a], d[b]) {
                let at = (position(&pattern, i, j), position(&pattern, j, i));
                k.add_at(at, blk_k[a][b]);
                m.add_at(at, blk_m[a][b]);
            }
        }
    }
}

/// [`Pattern::position`] of (i, j), which must be in the pattern: read directly where
/// column j holds consecutive rows from its first one on (every column of a conductor's
/// band), searched otherwise.
///
/// # Panics
/// If (i, j) is not in the pattern (built from the same connectivity, so a bug).
fn position(pattern: &Pattern, i: usize, j: usize) -> usize {
    let rows = pattern.column_rows(j);
    if let Some(k) = rows.first().and_then(|&first| i.checked_sub(first)) {
        if rows.get(k) == Some(&i) {
            return pattern.col_ptr()[j] + k;
        }
    }
    pattern
        .position(i, j)
        .expect("entry outside the sparse pattern")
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

#[cfg(test)]
mod tests {
    use crate::fe::discretise;
    use crate::mesh::Mesh;
    use crate::model::Model;
    use crate::sparse::Pattern;
    use std::sync::Arc;

    fn bench(element: &str, absorber: bool) -> Model {
        let device = if absorber {
            "[[attachments]]\nposition = 2.0\nabsorber = { mass = 0.3, stiffness = 900.0 }\n"
        } else {
            "[[attachments]]\nposition = 2.0\nmass = 0.4\n"
        };
        Model::from_toml_str(
            &format!(
                "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
                 diameter = 0.0144\nyoungs_modulus = 71e9\n\
                 [supports]\nleft = \"pinned\"\nright = \"clamped\"\n\
                 [mesh]\nelement = \"{element}\"\n{device}"
            ),
            "t.toml",
        )
        .unwrap()
    }

    /// The pattern built from the system's own pairs, without the thread's recent ones.
    fn fresh(sys: &crate::fe::System) -> Pattern {
        let p = sys.k.pattern();
        let pairs = (0..p.dim()).flat_map(|j| p.column_rows(j).iter().map(move |&i| (i, j)));
        Pattern::from_pairs(p.dim(), pairs)
    }

    #[test]
    fn a_repeated_structure_shares_its_pattern_and_another_does_not() {
        for element in ["cubic", "quintic"] {
            let (plain, absorbed) = (bench(element, false), bench(element, true));
            let a = discretise(&plain, Mesh::uniform(7.32, 12)).unwrap();
            let b = discretise(&absorbed, Mesh::uniform(7.32, 12)).unwrap();
            let c = discretise(&plain, Mesh::uniform(7.32, 13)).unwrap();
            let again = discretise(&plain, Mesh::uniform(7.32, 12)).unwrap();
            assert!(Arc::ptr_eq(a.k.pattern(), again.k.pattern()), "{element}");
            for (s, other) in [(&a, &b), (&a, &c), (&b, &c)] {
                assert!(!Arc::ptr_eq(s.k.pattern(), other.k.pattern()));
                assert_ne!(**s.k.pattern(), **other.k.pattern());
            }
            // each is the pattern its pairs build, and the matrices on it are the same
            for s in [&a, &b, &c, &again] {
                assert_eq!(**s.k.pattern(), fresh(s), "{element}");
            }
            assert_eq!(a.k.values(), again.k.values());
            assert_eq!(a.m.values(), again.m.values());
        }
    }
}
