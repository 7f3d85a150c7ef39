//! Dense vector kernels used by the Krylov solvers and the AMG cycle.
//!
//! Everything is memory-bandwidth bound, so vectors longer than [`PAR_MIN`] are split into
//! rayon chunks of [`CHUNK`] entries; shorter ones (coarse AMG levels) run sequentially to
//! avoid task overhead. Reductions sum per-chunk partials in a fixed chunk order, so results
//! are deterministic for a given length regardless of thread count.

use rayon::prelude::*;

/// Below this length vector kernels run sequentially.
pub const PAR_MIN: usize = 16 * 1024;
/// Chunk length for parallel vector kernels.
pub const CHUNK: usize = 4096;

#[inline]
fn seq_dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Euclidean inner product.
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    debug_assert_eq!(x.len(), y.len());
    if x.len() < PAR_MIN {
        return seq_dot(x, y);
    }
    let parts: Vec<f64> = x
        .par_chunks(CHUNK)
        .zip(y.par_chunks(CHUNK))
        .map(|(a, b)| seq_dot(a, b))
        .collect();
    parts.iter().sum()
}

/// Two inner products `(x·y, x·z)` in one pass over `x`.
pub fn dot2(x: &[f64], y: &[f64], z: &[f64]) -> (f64, f64) {
    let f = |a: &[f64], b: &[f64], c: &[f64]| {
        a.iter()
            .zip(b)
            .zip(c)
            .fold((0.0, 0.0), |(s, t), ((a, b), c)| (s + a * b, t + a * c))
    };
    if x.len() < PAR_MIN {
        return f(x, y, z);
    }
    let parts: Vec<(f64, f64)> = x
        .par_chunks(CHUNK)
        .zip(y.par_chunks(CHUNK))
        .zip(z.par_chunks(CHUNK))
        .map(|((a, b), c)| f(a, b, c))
        .collect();
    parts
        .iter()
        .fold((0.0, 0.0), |(s, t), (a, b)| (s + a, t + b))
}

/// Euclidean norm.
pub fn norm2(x: &[f64]) -> f64 {
    dot(x, x).sqrt()
}

/// Applies `f(i_chunk_start, chunk_of_y, ...)` element-wise in parallel. Internal helper for
/// the in-place updates below.
#[inline]
fn zip_mut1(y: &mut [f64], x: &[f64], f: impl Fn(&mut f64, f64) + Sync) {
    if y.len() < PAR_MIN {
        y.iter_mut().zip(x).for_each(|(y, &x)| f(y, x));
    } else {
        y.par_chunks_mut(CHUNK)
            .zip(x.par_chunks(CHUNK))
            .for_each(|(y, x)| y.iter_mut().zip(x).for_each(|(y, &x)| f(y, x)));
    }
}

/// `y += a x`.
pub fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    zip_mut1(y, x, |y, x| *y += a * x);
}

/// `y = x + b y`.
pub fn xpby(x: &[f64], b: f64, y: &mut [f64]) {
    zip_mut1(y, x, |y, x| *y = x + b * *y);
}

/// `y = x` (parallel copy).
pub fn copy(x: &[f64], y: &mut [f64]) {
    zip_mut1(y, x, |y, x| *y = x);
}

/// `y *= a`.
pub fn scale(a: f64, y: &mut [f64]) {
    if y.len() < PAR_MIN {
        y.iter_mut().for_each(|v| *v *= a);
    } else {
        y.par_chunks_mut(CHUNK)
            .for_each(|c| c.iter_mut().for_each(|v| *v *= a));
    }
}

/// `y = 0`.
pub fn fill_zero(y: &mut [f64]) {
    if y.len() < PAR_MIN {
        y.fill(0.0);
    } else {
        y.par_chunks_mut(CHUNK).for_each(|c| c.fill(0.0));
    }
}

/// `y = d ∘ x` (element-wise product, e.g. a diagonal preconditioner).
pub fn hadamard(d: &[f64], x: &[f64], y: &mut [f64]) {
    if y.len() < PAR_MIN {
        for ((y, d), x) in y.iter_mut().zip(d).zip(x) {
            *y = d * x;
        }
    } else {
        y.par_chunks_mut(CHUNK)
            .zip(d.par_chunks(CHUNK))
            .zip(x.par_chunks(CHUNK))
            .for_each(|((y, d), x)| {
                for ((y, d), x) in y.iter_mut().zip(d).zip(x) {
                    *y = d * x;
                }
            });
    }
}

/// Runs `f(offset, chunk_of_y)` over `y` in parallel chunks (sequentially when short) and
/// sums the returned partials in chunk order.
#[inline]
fn chunked_sum(y: &mut [f64], f: impl Fn(usize, &mut [f64]) -> f64 + Sync) -> f64 {
    if y.len() < PAR_MIN {
        return f(0, y);
    }
    let parts: Vec<f64> = y
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(k, c)| f(k * CHUNK, c))
        .collect();
    parts.iter().sum()
}

/// `y += a x`, returning `‖y‖₂` of the result (one pass).
pub fn axpy_norm(a: f64, x: &[f64], y: &mut [f64]) -> f64 {
    chunked_sum(y, |o, yc| {
        let mut s = 0.0;
        let n = yc.len();
        for (yi, xi) in yc.iter_mut().zip(&x[o..o + n]) {
            *yi += a * xi;
            s += *yi * *yi;
        }
        s
    })
    .sqrt()
}

/// `y += a x + b z`.
pub fn axpbypz(a: f64, x: &[f64], b: f64, z: &[f64], y: &mut [f64]) {
    chunked_sum(y, |o, yc| {
        let n = yc.len();
        for ((yi, xi), zi) in yc.iter_mut().zip(&x[o..o + n]).zip(&z[o..o + n]) {
            *yi += a * xi + b * zi;
        }
        0.0
    });
}

/// BiCGSTAB direction update `p = r + β (p − ω v)`.
pub fn bicg_direction(r: &[f64], beta: f64, omega: f64, v: &[f64], p: &mut [f64]) {
    chunked_sum(p, |o, pc| {
        let n = pc.len();
        for ((pi, ri), vi) in pc.iter_mut().zip(&r[o..o + n]).zip(&v[o..o + n]) {
            *pi = ri + beta * (*pi - omega * vi);
        }
        0.0
    });
}

/// `y = a x` (scaled copy).
pub fn scaled_copy(a: f64, x: &[f64], y: &mut [f64]) {
    zip_mut1(y, x, |y, x| *y = a * x);
}

/// True when every entry is finite.
pub fn all_finite(x: &[f64]) -> bool {
    if x.len() < PAR_MIN {
        x.iter().all(|v| v.is_finite())
    } else {
        x.par_chunks(CHUNK).all(|c| c.iter().all(|v| v.is_finite()))
    }
}

/// Subtracts from every entry of `x` the mean of `x` over `set` (all entries when `set` is
/// empty). This removes the component along the constant vector, normalised to a zero mean
/// on `set`; it is the null-space projection for Laplacian-like operators whose rows sum to
/// zero.
pub fn remove_mean(x: &mut [f64], set: &[usize]) {
    if x.is_empty() {
        return;
    }
    let mean = if set.is_empty() {
        let s: f64 = if x.len() < PAR_MIN {
            x.iter().sum()
        } else {
            let p: Vec<f64> = x.par_chunks(CHUNK).map(|c| c.iter().sum()).collect();
            p.iter().sum()
        };
        s / x.len() as f64
    } else {
        set.iter().map(|&i| x[i]).sum::<f64>() / set.len() as f64
    };
    if x.len() < PAR_MIN {
        x.iter_mut().for_each(|v| *v -= mean);
    } else {
        x.par_chunks_mut(CHUNK)
            .for_each(|c| c.iter_mut().for_each(|v| *v -= mean));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernels_match_sequential() {
        let n = 3 * PAR_MIN + 17;
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let y: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        let d = seq_dot(&x, &y);
        assert!((dot(&x, &y) - d).abs() < 1e-9 * d.abs().max(1.0));
        let (a, b) = dot2(&x, &y, &x);
        assert!((a - d).abs() < 1e-9 * d.abs().max(1.0));
        assert!((b - seq_dot(&x, &x)).abs() < 1e-9 * b);
        let mut z = y.clone();
        axpy(2.0, &x, &mut z);
        assert!((z[n - 1] - (y[n - 1] + 2.0 * x[n - 1])).abs() < 1e-15);
        let mut z = x.clone();
        remove_mean(&mut z, &[]);
        assert!(z.iter().sum::<f64>().abs() < 1e-8);
        let mut z = x.clone();
        remove_mean(&mut z, &[3, 5]);
        assert!((z[3] + z[5]).abs() < 1e-14);
    }
}
