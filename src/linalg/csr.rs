//! Compressed sparse row matrix: parallel assembly, SpMV, transpose and sparse products.
//!
//! Invariants (checked by every constructor): `row_ptr.len() == nrows + 1`, column indices
//! within a row are strictly increasing and `< ncols`. Column indices are `u32` — 12 instead
//! of 16 bytes per entry in SpMV, which is bandwidth bound — so dimensions are limited to
//! `u32::MAX`.

use super::vecops::{CHUNK, PAR_MIN};
use super::{LinalgError, LinearOperator};
use rayon::prelude::*;

/// Rows per rayon task in row-parallel kernels.
const ROW_CHUNK: usize = 1024;

/// A sparse matrix in CSR format. See the module docs for the invariants.
#[derive(Debug, Clone, PartialEq)]
pub struct CsrMatrix {
    nrows: usize,
    ncols: usize,
    row_ptr: Vec<usize>,
    col_idx: Vec<u32>,
    values: Vec<f64>,
}

/// One block of rows assembled by one task: row lengths, columns, values.
type Block = (Vec<usize>, Vec<u32>, Vec<f64>);

impl CsrMatrix {
    /// The `n × n` identity.
    pub fn identity(n: usize) -> Self {
        CsrMatrix {
            nrows: n,
            ncols: n,
            row_ptr: (0..=n).collect(),
            col_idx: (0..n as u32).collect(),
            values: vec![1.0; n],
        }
    }

    /// An `nrows × ncols` matrix without entries.
    pub fn zeros(nrows: usize, ncols: usize) -> Self {
        CsrMatrix {
            nrows,
            ncols,
            row_ptr: vec![0; nrows + 1],
            col_idx: Vec::new(),
            values: Vec::new(),
        }
    }

    /// Builds from raw CSR arrays, validating the invariants (sorted, unique, in-range columns).
    pub fn from_csr_parts(
        nrows: usize,
        ncols: usize,
        row_ptr: Vec<usize>,
        col_idx: Vec<u32>,
        values: Vec<f64>,
    ) -> Result<Self, LinalgError> {
        check_dims(nrows, ncols)?;
        if row_ptr.len() != nrows + 1 {
            return Err(LinalgError::DimensionMismatch {
                what: "row_ptr length",
                got: row_ptr.len(),
                expected: nrows + 1,
            });
        }
        let nnz = *row_ptr.last().unwrap_or(&0);
        if row_ptr[0] != 0 || col_idx.len() != nnz || values.len() != nnz {
            return Err(LinalgError::DimensionMismatch {
                what: "col_idx/values length vs row_ptr[nrows]",
                got: col_idx.len().min(values.len()),
                expected: nnz,
            });
        }
        for i in 0..nrows {
            let (s, e) = (row_ptr[i], row_ptr[i + 1]);
            if e < s || e > nnz {
                return Err(LinalgError::DimensionMismatch {
                    what: "row_ptr not monotone",
                    got: e,
                    expected: s,
                });
            }
            let cols = &col_idx[s..e];
            for (k, &c) in cols.iter().enumerate() {
                if c as usize >= ncols || (k > 0 && cols[k - 1] >= c) {
                    return Err(LinalgError::ColumnOutOfRange {
                        row: i,
                        col: c as usize,
                        ncols,
                    });
                }
            }
        }
        Ok(CsrMatrix {
            nrows,
            ncols,
            row_ptr,
            col_idx,
            values,
        })
    }

    /// Builds from per-row entry lists (any order; duplicates are summed). `nrows = rows.len()`.
    pub fn from_rows(ncols: usize, rows: Vec<Vec<(usize, f64)>>) -> Result<Self, LinalgError> {
        let cap = rows.iter().map(|r| r.len()).max().unwrap_or(0);
        Self::from_row_fn(rows.len(), ncols, cap, |i, row| {
            row.extend_from_slice(&rows[i])
        })
    }

    /// Parallel assembly: `fill(i, row)` pushes the entries `(col, value)` of row `i` (any
    /// order; duplicates are summed) into an empty buffer. Rows are filled concurrently in
    /// blocks by rayon, each block with its own buffer of capacity `max_nnz_hint`, then the
    /// blocks are concatenated; no per-row allocation.
    pub fn from_row_fn<F>(
        nrows: usize,
        ncols: usize,
        max_nnz_hint: usize,
        fill: F,
    ) -> Result<Self, LinalgError>
    where
        F: Fn(usize, &mut Vec<(usize, f64)>) + Sync,
    {
        check_dims(nrows, ncols)?;
        build_par(
            nrows,
            ncols,
            max_nnz_hint,
            || Vec::<(usize, f64)>::with_capacity(max_nnz_hint),
            |buf, i, cols, vals| {
                buf.clear();
                fill(i, buf);
                // rows pushed in column order (common) skip the sort
                if !buf.windows(2).all(|w| w[0].0 < w[1].0) {
                    buf.sort_unstable_by_key(|e| e.0);
                }
                let mut last = usize::MAX;
                for &(c, v) in buf.iter() {
                    if c >= ncols {
                        return Err(LinalgError::ColumnOutOfRange {
                            row: i,
                            col: c,
                            ncols,
                        });
                    }
                    if c == last {
                        *vals.last_mut().unwrap() += v;
                    } else {
                        cols.push(c as u32);
                        vals.push(v);
                        last = c;
                    }
                }
                Ok(())
            },
        )
    }

    pub fn nrows(&self) -> usize {
        self.nrows
    }
    pub fn ncols(&self) -> usize {
        self.ncols
    }
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }
    pub fn row_ptr(&self) -> &[usize] {
        &self.row_ptr
    }
    pub fn col_idx(&self) -> &[u32] {
        &self.col_idx
    }
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Mutable values (the sparsity pattern stays fixed), e.g. to refill a matrix in place.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// Columns and values of row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let (s, e) = (self.row_ptr[i], self.row_ptr[i + 1]);
        (&self.col_idx[s..e], &self.values[s..e])
    }

    /// Entry `(i, j)`, zero when not stored (binary search in the row).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (c, v) = self.row(i);
        match c.binary_search(&(j as u32)) {
            Ok(k) => v[k],
            Err(_) => 0.0,
        }
    }

    /// The diagonal (zero where not stored); length `min(nrows, ncols)`.
    pub fn diag(&self) -> Vec<f64> {
        let n = self.nrows.min(self.ncols);
        let mut d = vec![0.0; n];
        self.par_rows_into(&mut d, |i, _, _| self.get(i, i));
        d
    }

    /// Multiplies every entry by `s` (e.g. `s = −1` to turn the PPE into a positive-diagonal
    /// system; negate `b` too).
    pub fn scale(&mut self, s: f64) {
        self.values.par_iter_mut().for_each(|v| *v *= s);
    }

    /// `y = A x` (parallel over row blocks).
    pub fn spmv(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.ncols, "spmv: x length");
        assert_eq!(y.len(), self.nrows, "spmv: y length");
        self.par_rows_into(y, |_, c, v| row_dot(c, v, x));
    }

    /// `y += α A x`.
    pub fn spmv_add(&self, alpha: f64, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.ncols, "spmv_add: x length");
        assert_eq!(y.len(), self.nrows, "spmv_add: y length");
        let body = |base: usize, ys: &mut [f64]| {
            for (o, yi) in ys.iter_mut().enumerate() {
                let (c, v) = self.row(base + o);
                *yi += alpha * row_dot(c, v, x);
            }
        };
        if self.nnz() < PAR_MIN * 8 {
            body(0, y);
        } else {
            y.par_chunks_mut(ROW_CHUNK)
                .enumerate()
                .for_each(|(k, ys)| body(k * ROW_CHUNK, ys));
        }
    }

    /// Returns `diag(s) · A` (row `i` scaled by `s[i]`).
    pub fn row_scaled(&self, s: &[f64]) -> CsrMatrix {
        assert_eq!(s.len(), self.nrows, "row_scaled: s length");
        let mut m = self.clone();
        let rp = &self.row_ptr;
        if self.nnz() < PAR_MIN * 8 {
            for (i, &si) in s.iter().enumerate() {
                m.values[rp[i]..rp[i + 1]].iter_mut().for_each(|v| *v *= si);
            }
        } else {
            // rows are contiguous: split values by row blocks
            let mut rest = &mut m.values[..];
            let mut pieces = Vec::with_capacity(self.nrows.div_ceil(ROW_CHUNK));
            for k in 0..self.nrows.div_ceil(ROW_CHUNK) {
                let (lo, hi) = (k * ROW_CHUNK, ((k + 1) * ROW_CHUNK).min(self.nrows));
                let (a, b) = rest.split_at_mut(rp[hi] - rp[lo]);
                pieces.push((lo, hi, a));
                rest = b;
            }
            pieces.into_par_iter().for_each(|(lo, hi, vals)| {
                let base = rp[lo];
                for i in lo..hi {
                    vals[rp[i] - base..rp[i + 1] - base]
                        .iter_mut()
                        .for_each(|v| *v *= s[i]);
                }
            });
        }
        m
    }

    /// `r = b − A x`.
    pub fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        assert_eq!(b.len(), self.nrows, "residual: b length");
        assert_eq!(x.len(), self.ncols, "residual: x length");
        self.par_rows_into(r, |i, c, v| b[i] - row_dot(c, v, x));
    }

    /// `‖b − A x‖₂` without a temporary vector.
    pub fn residual_norm(&self, b: &[f64], x: &[f64]) -> f64 {
        assert_eq!(b.len(), self.nrows, "residual_norm: b length");
        assert_eq!(x.len(), self.ncols, "residual_norm: x length");
        let part = |lo: usize, hi: usize| -> f64 {
            (lo..hi)
                .map(|i| {
                    let (c, v) = self.row(i);
                    let r = b[i] - row_dot(c, v, x);
                    r * r
                })
                .sum()
        };
        if self.nnz() < PAR_MIN * 8 {
            return part(0, self.nrows).sqrt();
        }
        let parts: Vec<f64> = (0..self.nrows.div_ceil(ROW_CHUNK))
            .into_par_iter()
            .map(|k| part(k * ROW_CHUNK, ((k + 1) * ROW_CHUNK).min(self.nrows)))
            .collect();
        parts.iter().sum::<f64>().sqrt()
    }

    /// `‖b − A x‖₂ / ‖b‖₂` (or the absolute residual norm when `b = 0`).
    pub fn relative_residual(&self, b: &[f64], x: &[f64]) -> f64 {
        let nb = super::vecops::norm2(b);
        let nr = self.residual_norm(b, x);
        if nb > 0.0 {
            nr / nb
        } else {
            nr
        }
    }

    /// `Aᵀ` (counting sort, O(nnz); output columns sorted because rows are visited in order).
    pub fn transpose(&self) -> CsrMatrix {
        let mut count = vec![0usize; self.ncols + 1];
        for &c in &self.col_idx {
            count[c as usize + 1] += 1;
        }
        for j in 0..self.ncols {
            count[j + 1] += count[j];
        }
        let row_ptr = count.clone();
        let mut next = count;
        let mut col_idx = vec![0u32; self.nnz()];
        let mut values = vec![0.0; self.nnz()];
        for i in 0..self.nrows {
            let (c, v) = self.row(i);
            for (&j, &a) in c.iter().zip(v) {
                let p = &mut next[j as usize];
                col_idx[*p] = i as u32;
                values[*p] = a;
                *p += 1;
            }
        }
        CsrMatrix {
            nrows: self.ncols,
            ncols: self.nrows,
            row_ptr,
            col_idx,
            values,
        }
    }

    /// Sparse product `A · B` (row-parallel Gustavson with a dense accumulator per task).
    pub fn matmul(&self, b: &CsrMatrix) -> Result<CsrMatrix, LinalgError> {
        if self.ncols != b.nrows {
            return Err(LinalgError::DimensionMismatch {
                what: "matmul inner dimension",
                got: b.nrows,
                expected: self.ncols,
            });
        }
        let m = b.ncols;
        let hint = 64;
        build_par(
            self.nrows,
            m,
            hint,
            || {
                (
                    vec![0.0f64; m],
                    vec![u32::MAX; m],
                    Vec::<u32>::with_capacity(hint),
                )
            },
            |(acc, mark, list), i, cols, vals| {
                list.clear();
                let (ca, va) = self.row(i);
                for (&k, &a) in ca.iter().zip(va) {
                    let (cb, vb) = b.row(k as usize);
                    for (&j, &bv) in cb.iter().zip(vb) {
                        let j = j as usize;
                        if mark[j] != i as u32 {
                            mark[j] = i as u32;
                            list.push(j as u32);
                            acc[j] = a * bv;
                        } else {
                            acc[j] += a * bv;
                        }
                    }
                }
                list.sort_unstable();
                for &j in list.iter() {
                    cols.push(j);
                    vals.push(acc[j as usize]);
                }
                Ok(())
            },
        )
    }

    /// `y[i] = f(i, cols_i, vals_i)` for every row, in parallel for large matrices.
    pub(crate) fn par_rows_into(
        &self,
        y: &mut [f64],
        f: impl Fn(usize, &[u32], &[f64]) -> f64 + Sync,
    ) {
        let n = y.len();
        debug_assert!(n <= self.nrows);
        if self.nnz() < PAR_MIN * 8 {
            for (i, yi) in y.iter_mut().enumerate() {
                let (c, v) = self.row(i);
                *yi = f(i, c, v);
            }
            return;
        }
        y.par_chunks_mut(ROW_CHUNK).enumerate().for_each(|(k, ys)| {
            let base = k * ROW_CHUNK;
            for (o, yi) in ys.iter_mut().enumerate() {
                let (c, v) = self.row(base + o);
                *yi = f(base + o, c, v);
            }
        });
    }
}

/// `Σ_k v_k x[c_k]`.
#[inline]
pub(crate) fn row_dot(c: &[u32], v: &[f64], x: &[f64]) -> f64 {
    let mut s = 0.0;
    for (&j, &a) in c.iter().zip(v) {
        s += a * x[j as usize];
    }
    s
}

fn check_dims(nrows: usize, ncols: usize) -> Result<(), LinalgError> {
    let m = nrows.max(ncols);
    if m >= u32::MAX as usize {
        return Err(LinalgError::TooLarge(m));
    }
    Ok(())
}

/// Row-parallel assembly shared by [`CsrMatrix::from_row_fn`] and [`CsrMatrix::matmul`]:
/// `fill(state, i, cols, vals)` appends row `i` (sorted, unique columns) to the block's arrays.
fn build_par<S, I, F>(
    nrows: usize,
    ncols: usize,
    nnz_hint: usize,
    init: I,
    fill: F,
) -> Result<CsrMatrix, LinalgError>
where
    I: Fn() -> S + Sync,
    F: Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<f64>) -> Result<(), LinalgError> + Sync,
{
    let threads = rayon::current_num_threads().max(1);
    let block = (nrows / (threads * 8)).clamp(256, 16 * 1024);
    let nblocks = nrows.div_ceil(block);
    let run_block = |k: usize, st: &mut S| -> Result<Block, LinalgError> {
        let (lo, hi) = (k * block, ((k + 1) * block).min(nrows));
        let mut lens = Vec::with_capacity(hi - lo);
        let mut cols = Vec::with_capacity((hi - lo) * nnz_hint.min(256));
        let mut vals = Vec::with_capacity((hi - lo) * nnz_hint.min(256));
        for i in lo..hi {
            let before = cols.len();
            fill(st, i, &mut cols, &mut vals)?;
            lens.push(cols.len() - before);
        }
        Ok((lens, cols, vals))
    };
    let blocks: Vec<Block> = if nblocks <= 1 {
        let mut st = init();
        (0..nblocks)
            .map(|k| run_block(k, &mut st))
            .collect::<Result<_, _>>()?
    } else {
        (0..nblocks)
            .into_par_iter()
            .map_init(&init, |st, k| run_block(k, st))
            .collect::<Result<_, _>>()?
    };
    let mut row_ptr = Vec::with_capacity(nrows + 1);
    row_ptr.push(0usize);
    let mut offsets = Vec::with_capacity(blocks.len());
    for (lens, _, _) in &blocks {
        offsets.push(*row_ptr.last().unwrap());
        for &l in lens {
            let last = *row_ptr.last().unwrap();
            row_ptr.push(last + l);
        }
    }
    let nnz = *row_ptr.last().unwrap();
    let mut col_idx = vec![0u32; nnz];
    let mut values = vec![0.0f64; nnz];
    // Split the output into one disjoint slice per block and copy in parallel.
    let mut cslices = Vec::with_capacity(blocks.len());
    let mut vslices = Vec::with_capacity(blocks.len());
    let (mut crest, mut vrest) = (&mut col_idx[..], &mut values[..]);
    for (_, c, _) in &blocks {
        let (a, b) = crest.split_at_mut(c.len());
        cslices.push(a);
        crest = b;
        let (a, b) = vrest.split_at_mut(c.len());
        vslices.push(a);
        vrest = b;
    }
    let copy = |((dc, dv), (_, c, v)): ((&mut [u32], &mut [f64]), &Block)| {
        dc.copy_from_slice(c);
        dv.copy_from_slice(v);
    };
    if nnz < CHUNK * 64 {
        cslices
            .into_iter()
            .zip(vslices)
            .zip(blocks.iter())
            .for_each(copy);
    } else {
        cslices
            .into_par_iter()
            .zip(vslices)
            .zip(blocks.par_iter())
            .for_each(copy);
    }
    Ok(CsrMatrix {
        nrows,
        ncols,
        row_ptr,
        col_idx,
        values,
    })
}

impl LinearOperator for CsrMatrix {
    fn nrows(&self) -> usize {
        self.nrows
    }
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.spmv(x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> CsrMatrix {
        // [ 4 -1  0 ]
        // [ 0  3  2 ]
        // [-1  0  5 ]
        CsrMatrix::from_rows(
            3,
            vec![
                vec![(1, -1.0), (0, 4.0)],
                vec![(2, 1.0), (1, 3.0), (2, 1.0)],
                vec![(0, -1.0), (2, 5.0)],
            ],
        )
        .unwrap()
    }

    #[test]
    fn build_sorts_and_merges() {
        let a = small();
        assert_eq!(a.nnz(), 6);
        assert_eq!(a.row(1).0, &[1, 2]);
        assert_eq!(a.get(1, 2), 2.0);
        assert_eq!(a.diag(), vec![4.0, 3.0, 5.0]);
        let e = CsrMatrix::from_rows(2, vec![vec![(2, 1.0)]]);
        assert!(matches!(e, Err(LinalgError::ColumnOutOfRange { .. })));
        assert!(CsrMatrix::from_rows(0, vec![]).unwrap().nnz() == 0);
    }

    #[test]
    fn spmv_transpose_matmul() {
        let a = small();
        let mut y = vec![0.0; 3];
        a.spmv(&[1.0, 2.0, 3.0], &mut y);
        assert_eq!(y, vec![2.0, 12.0, 14.0]);
        let t = a.transpose();
        assert_eq!(t.get(2, 1), 2.0);
        assert_eq!(t.get(0, 2), -1.0);
        assert_eq!(t.transpose(), a);
        let p = a.matmul(&CsrMatrix::identity(3)).unwrap();
        assert_eq!(p, a);
        let aa = a.matmul(&a).unwrap();
        // (A²)_{0,0} = 16, (A²)_{0,2} = -2, (A²)_{2,0} = -4-5 = -9
        assert_eq!(aa.get(0, 0), 16.0);
        assert_eq!(aa.get(0, 2), -2.0);
        assert_eq!(aa.get(2, 0), -9.0);
        assert!(a.matmul(&CsrMatrix::identity(2)).is_err());
        assert!(a.residual_norm(&y, &[1.0, 2.0, 3.0]) < 1e-15);
    }

    #[test]
    fn parallel_build_matches_serial() {
        let n = 50_000;
        let f = |i: usize, row: &mut Vec<(usize, f64)>| {
            row.push((i, 2.0));
            if i > 0 {
                row.push((i - 1, -1.0));
            }
            if i + 1 < n {
                row.push((i + 1, -1.0));
            }
        };
        let a = CsrMatrix::from_row_fn(n, n, 3, f).unwrap();
        assert_eq!(a.nnz(), 3 * n - 2);
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut y = vec![0.0; n];
        a.spmv(&x, &mut y);
        assert_eq!(y[0], -1.0);
        assert_eq!(y[n - 1], n as f64);
        assert!(y[1..n - 1].iter().all(|&v| v == 0.0));
        let at = a.transpose();
        assert_eq!(at, a);
        let a2 = a.matmul(&a).unwrap();
        assert_eq!(a2.get(10, 10), 6.0);
        assert_eq!(a2.get(10, 12), 1.0);
    }
}
