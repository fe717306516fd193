//! Compressed sparse column storage for the symmetric global matrices.
//!
//! K, M and C of one discretisation share a single [`Pattern`] (both triangles stored), so
//! combinations such as K − σM or K + iωC − ω²M are formed value by value without
//! re-deriving any structure. The pattern also yields the half-bandwidth that sizes the
//! banded factorisation in [`crate::banded`].

use std::io::Write;
use std::sync::Arc;

/// The nonzero structure of a symmetric n×n matrix, both triangles, columns sorted.
#[derive(Debug, Clone, PartialEq)]
pub struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Largest |i − j| over the stored entries (every banded factorisation asks).
    half_bandwidth: usize,
}

impl Pattern {
    /// Builds the pattern from (row, column) pairs; each pair is mirrored, duplicates merge.
    pub fn from_pairs(n: usize, pairs: impl IntoIterator<Item = (usize, usize)>) -> Pattern {
        // one flat array, counted then filled column by column (no per-column vectors: a
        // study builds a pattern per configuration, and the allocations dominated)
        let pairs: Vec<(usize, usize)> = pairs.into_iter().collect();
        let mut count = vec![0usize; n + 1];
        for &(i, j) in &pairs {
            assert!(i < n && j < n, "pattern entry ({i}, {j}) outside {n}×{n}");
            count[j + 1] += 1;
            if i != j {
                count[i + 1] += 1;
            }
        }
        for j in 0..n {
            count[j + 1] += count[j];
        }
        let mut next = count.clone();
        let mut rows = vec![0usize; count[n]];
        for &(i, j) in &pairs {
            rows[next[j]] = i;
            next[j] += 1;
            if i != j {
                rows[next[i]] = j;
                next[i] += 1;
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        let mut kept = 0;
        for j in 0..n {
            let (start, end) = (count[j], count[j + 1]);
            rows[start..end].sort_unstable();
            let mut last = None;
            for k in start..end {
                let r = rows[k];
                if last != Some(r) {
                    rows[kept] = r;
                    kept += 1;
                    last = Some(r);
                }
            }
            col_ptr.push(kept);
        }
        rows.truncate(kept);
        // rows are sorted: the first and last of each column are its farthest
        let half_bandwidth = (0..n)
            .filter_map(|j| {
                let c = &rows[col_ptr[j]..col_ptr[j + 1]];
                Some(c.first()?.abs_diff(j).max(c.last()?.abs_diff(j)))
            })
            .max()
            .unwrap_or(0);
        Pattern {
            n,
            col_ptr,
            row_idx: rows,
            half_bandwidth,
        }
    }

    /// Matrix dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Stored entries (both triangles).
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Largest |i − j| over the stored entries.
    pub fn half_bandwidth(&self) -> usize {
        self.half_bandwidth
    }

    /// Row indices stored in column `j`, ascending.
    pub fn column_rows(&self, j: usize) -> &[usize] {
        &self.row_idx[self.col_ptr[j]..self.col_ptr[j + 1]]
    }

    /// Index into the value array of entry (i, j), if it is in the pattern.
    pub fn position(&self, i: usize, j: usize) -> Option<usize> {
        let start = self.col_ptr[j];
        self.column_rows(j)
            .binary_search(&i)
            .ok()
            .map(|p| start + p)
    }

    /// Value positions of entries (i, j) and (j, i) (equal on the diagonal), if in the
    /// pattern: found once for several matrices on this pattern ([`SymCsc::add_at`]).
    pub fn sym_positions(&self, i: usize, j: usize) -> Option<(usize, usize)> {
        Some((self.position(i, j)?, self.position(j, i)?))
    }

    /// Column pointer array (length n + 1).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row index array (length nnz).
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
}

/// A symmetric sparse matrix: a shared [`Pattern`] and one value per stored entry.
#[derive(Debug, Clone, PartialEq)]
pub struct SymCsc {
    pattern: Arc<Pattern>,
    values: Vec<f64>,
}

impl SymCsc {
    /// All-zero matrix on `pattern`.
    pub fn zeros(pattern: Arc<Pattern>) -> SymCsc {
        let values = vec![0.0; pattern.nnz()];
        SymCsc { pattern, values }
    }

    /// The shared structure.
    pub fn pattern(&self) -> &Arc<Pattern> {
        &self.pattern
    }

    /// The stored values, in pattern order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Matrix dimension.
    pub fn dim(&self) -> usize {
        self.pattern.n
    }

    /// Adds `v` to entries (i, j) and (j, i) (once on the diagonal).
    ///
    /// # Panics
    /// If (i, j) is not in the pattern: the pattern is built from the same connectivity, so
    /// that is a bug in the caller, not an input error.
    pub fn add_sym(&mut self, i: usize, j: usize, v: f64) {
        let p = self
            .pattern
            .position(i, j)
            .expect("entry outside the sparse pattern");
        self.values[p] += v;
        if i != j {
            let q = self
                .pattern
                .position(j, i)
                .expect("entry outside the sparse pattern");
            self.values[q] += v;
        }
    }

    /// Adds `v` at the value positions `at` of [`Pattern::sym_positions`] for (i, j): the
    /// same as [`SymCsc::add_sym`] of (i, j).
    pub fn add_at(&mut self, at: (usize, usize), v: f64) {
        self.values[at.0] += v;
        if at.1 != at.0 {
            self.values[at.1] += v;
        }
    }

    /// ∞-norm: the largest absolute row sum.
    pub fn norm_inf(&self) -> f64 {
        // symmetric: row sums equal column sums
        (0..self.dim())
            .map(|j| {
                self.values[self.pattern.col_ptr[j]..self.pattern.col_ptr[j + 1]]
                    .iter()
                    .map(|v| v.abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }

    /// Entry (i, j), zero outside the pattern.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.pattern.position(i, j).map_or(0.0, |p| self.values[p])
    }

    /// y = A x.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let p = &self.pattern;
        debug_assert_eq!(x.len(), p.n);
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..p.n {
            let xj = x[j];
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                y[p.row_idx[k]] += self.values[k] * xj;
            }
        }
    }

    /// xᵀ A y.
    pub fn bilinear(&self, x: &[f64], y: &[f64]) -> f64 {
        let p = &self.pattern;
        let mut s = 0.0;
        for j in 0..p.n {
            let mut c = 0.0;
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                c += self.values[k] * x[p.row_idx[k]];
            }
            s += c * y[j];
        }
        s
    }

    /// a·self + b·other, both on the same pattern.
    pub fn combine(&self, a: f64, other: &SymCsc, b: f64) -> SymCsc {
        assert!(Arc::ptr_eq(&self.pattern, &other.pattern) || self.pattern == other.pattern);
        let values = self
            .values
            .iter()
            .zip(&other.values)
            .map(|(x, y)| a * x + b * y)
            .collect();
        SymCsc {
            pattern: self.pattern.clone(),
            values,
        }
    }

    /// Dense copy, row-major (for the small-system path and for tests only).
    pub fn to_dense(&self) -> Vec<Vec<f64>> {
        let n = self.dim();
        let mut d = vec![vec![0.0; n]; n];
        let p = &self.pattern;
        for j in 0..n {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                d[p.row_idx[k]][j] = self.values[k];
            }
        }
        d
    }

    /// Writes the lower triangle in MatrixMarket `coordinate real symmetric` form.
    pub fn write_matrix_market(&self, out: &mut impl Write) -> std::io::Result<()> {
        let p = &self.pattern;
        let lower: usize = (0..p.n)
            .map(|j| p.column_rows(j).iter().filter(|&&i| i >= j).count())
            .sum();
        writeln!(out, "%%MatrixMarket matrix coordinate real symmetric")?;
        writeln!(out, "{} {} {}", p.n, p.n, lower)?;
        for j in 0..p.n {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[k];
                if i >= j {
                    writeln!(out, "{} {} {:e}", i + 1, j + 1, self.values[k])?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assembly_mirrors_and_products_match_dense() {
        let pattern = Arc::new(Pattern::from_pairs(
            3,
            [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)],
        ));
        assert_eq!(pattern.half_bandwidth(), 1);
        let mut a = SymCsc::zeros(pattern);
        a.add_sym(0, 0, 2.0);
        a.add_sym(1, 0, -1.0);
        a.add_sym(1, 1, 2.0);
        a.add_sym(2, 1, -1.0);
        a.add_sym(2, 2, 2.0);
        let d = a.to_dense();
        assert_eq!(d[0][1], -1.0);
        assert_eq!(d[1][0], -1.0);
        let x = [1.0, 2.0, 3.0];
        let mut y = [0.0; 3];
        a.mul_vec(&x, &mut y);
        assert_eq!(y, [0.0, 0.0, 4.0]);
        assert_eq!(a.bilinear(&x, &x), 12.0);
        let mut mm = Vec::new();
        a.write_matrix_market(&mut mm).unwrap();
        let text = String::from_utf8(mm).unwrap();
        assert!(text.starts_with("%%MatrixMarket matrix coordinate real symmetric\n3 3 5\n"));
    }

    #[test]
    fn pattern_matches_a_set_of_mirrored_pairs() {
        // duplicates, both orders, diagonal entries and an empty column, against sets
        let n = 9;
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as usize
        };
        let pairs: Vec<(usize, usize)> = (0..60)
            .map(|_| (next() % (n - 1), next() % (n - 1)))
            .collect();
        let p = Pattern::from_pairs(n, pairs.clone());
        let mut cols = vec![std::collections::BTreeSet::new(); n];
        for (i, j) in pairs {
            cols[j].insert(i);
            cols[i].insert(j);
        }
        let mut band = 0;
        for (j, c) in cols.iter().enumerate() {
            let want: Vec<usize> = c.iter().copied().collect();
            assert_eq!(p.column_rows(j), &want[..], "column {j}");
            band = c.iter().fold(band, |b, &i| b.max(i.abs_diff(j)));
        }
        assert!(p.column_rows(n - 1).is_empty());
        assert_eq!(p.nnz(), cols.iter().map(|c| c.len()).sum::<usize>());
        assert_eq!(p.half_bandwidth(), band);
    }
}
