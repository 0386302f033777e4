//! Seeded generators for the linear-algebra unit tests (`ldl`, `sn`): one uniform stream and
//! one random quasi-definite KKT matrix, so the tests of both factors draw the same matrices.
extern crate std;
use std::{vec, vec::Vec};

/// Seeded xorshift64 uniform numbers in [0, 1).
pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A seeded random permutation of `0..dim` (Fisher–Yates).
pub(crate) fn random_perm(rnd: &mut impl FnMut() -> f64, dim: usize) -> Vec<u32> {
    let mut perm: Vec<u32> = (0..dim as u32).collect();
    for i in (1..dim).rev() {
        let j = (rnd() * (i + 1) as f64) as usize % (i + 1);
        perm.swap(i, j);
    }
    perm
}

/// A seeded random quasi-definite upper CSC matrix of dimension `dim` whose pivots are
/// mixed primal/dual through a random `perm` (`perm[k] < np`: primal).
pub(crate) fn random_kkt(
    rnd: &mut impl FnMut() -> f64,
    dim: usize,
    density: f64,
) -> (Vec<u32>, Vec<u32>, Vec<f64>, Vec<u32>, usize) {
    let np = dim / 2;
    let perm = random_perm(rnd, dim);
    let (mut kp, mut ki, mut kx) = (vec![0u32], Vec::new(), Vec::new());
    for j in 0..dim {
        for i in 0..j {
            if rnd() < density {
                ki.push(i as u32);
                kx.push(rnd() - 0.5);
            }
        }
        ki.push(j as u32);
        let primal = (perm[j] as usize) < np;
        kx.push(if primal { 3.0 + rnd() } else { -3.0 - rnd() } * dim as f64);
        kp.push(ki.len() as u32);
    }
    (kp, ki, kx, perm, np)
}
