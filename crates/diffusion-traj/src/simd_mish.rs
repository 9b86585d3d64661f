//! Mish, x tanh(softplus(x)), over SIMD vectors (pulp), for the packed samplers: the U-Net's
//! conv blocks and the MLP's layers.
//!
//! libm's `expf` is one call per value, and the samplers apply Mish to every activation of
//! every layer (their cost is in docs/RESULTS.md, "Compute"). Here e^x is computed
//! in the vectors: x log2(e) is split into an integer n (rounded by adding and subtracting
//! 1.5 * 2^23) and a remainder r in [-ln2 / 2, ln2 / 2], e^r by its Taylor polynomial of
//! degree 7 (relative error under 2e-8 on that range), and 2^n by writing n + 127 into the
//! exponent bits. Then, with m = e^x (e^x + 2), tanh(softplus(x)) = m / (m + 2).

use pulp::{Arch, Simd, WithSimd};

/// The argument range of the exponential: past 20, m / (m + 2) is 1 in f32 and Mish is x;
/// below -30, Mish is under 3e-12 in size.
const EXP_LOW: f32 = -30.0;
const EXP_HIGH: f32 = 20.0;
/// 1.5 * 2^23: adding it rounds a float under 2^22 in size to an integer in the low
/// mantissa bits.
const ROUND: f32 = 12_582_912.0;
/// ln 2 split in two, so that n ln 2 is subtracted without rounding its large part.
const LN2_HI: f32 = 0.693_145_75;
const LN2_LO: f32 = 1.428_606_8e-6;
/// 1 / k!, k = 7 down to 2.
const TAYLOR: [f32; 6] = [
    1.0 / 5040.0,
    1.0 / 720.0,
    1.0 / 120.0,
    1.0 / 24.0,
    1.0 / 6.0,
    0.5,
];

/// e^x for x in [EXP_LOW, EXP_HIGH].
#[inline(always)]
fn exp<S: Simd>(simd: S, x: S::f32s) -> S::f32s {
    let y = simd.mul_f32s(x, simd.splat_f32s(std::f32::consts::LOG2_E));
    let shifted = simd.add_f32s(y, simd.splat_f32s(ROUND));
    let n = simd.sub_f32s(shifted, simd.splat_f32s(ROUND));
    // r = x - n ln2, in two steps.
    let r = simd.negate_mul_add_e_f32s(n, simd.splat_f32s(LN2_HI), x);
    let r = simd.negate_mul_add_e_f32s(n, simd.splat_f32s(LN2_LO), r);
    let mut p = simd.splat_f32s(TAYLOR[0]);
    for c in &TAYLOR[1..] {
        p = simd.mul_add_e_f32s(p, r, simd.splat_f32s(*c));
    }
    p = simd.mul_add_e_f32s(p, r, simd.splat_f32s(1.0));
    p = simd.mul_add_e_f32s(p, r, simd.splat_f32s(1.0));
    // 2^n: the shifted value's low bits hold n (two's complement); (n + 127) << 23 is 2^n's
    // bit pattern, the rest of the shifted value's bits being shifted out.
    let bits = simd.add_u32s(simd.transmute_u32s_f32s(shifted), simd.splat_u32s(127));
    let two_n = simd.transmute_f32s_u32s(simd.wrapping_dyn_shl_u32s(bits, simd.splat_u32s(23)));
    simd.mul_f32s(p, two_n)
}

/// Mish of each lane.
#[inline(always)]
pub(crate) fn mish<S: Simd>(simd: S, x: S::f32s) -> S::f32s {
    let clamped = simd.max_f32s(
        simd.min_f32s(x, simd.splat_f32s(EXP_HIGH)),
        simd.splat_f32s(EXP_LOW),
    );
    let n = exp(simd, clamped);
    let m = simd.mul_f32s(n, simd.add_f32s(n, simd.splat_f32s(2.0)));
    simd.mul_f32s(x, simd.div_f32s(m, simd.add_f32s(m, simd.splat_f32s(2.0))))
}

/// Mish of one value, with one exponential (libm's): with n = e^x,
/// tanh(ln(1 + n)) = n (n + 2) / (n (n + 2) + 2). For the scalar tails of the vector loops.
#[inline]
pub(crate) fn mish_scalar(x: f32) -> f32 {
    if x > EXP_HIGH {
        return x;
    }
    if x < EXP_LOW {
        // e^x would underflow past -87 into libm's slow error path.
        return 0.0;
    }
    let n = x.exp();
    let m = n * (n + 2.0);
    x * m / (m + 2.0)
}

/// Replaces each value of `xs` by its Mish.
pub(crate) fn mish_in_place(arch: Arch, xs: &mut [f32]) {
    arch.dispatch(MishInPlace(xs));
}

/// `h[i] += mish(y[i])` for each i (the MLP's residual layer, h + Mish(W h + b)).
/// The two slices have the same length.
pub(crate) fn add_mish(arch: Arch, h: &mut [f32], y: &[f32]) {
    arch.dispatch(AddMish { h, y });
}

struct MishInPlace<'a>(&'a mut [f32]);

impl WithSimd for MishInPlace<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let (head, tail) = S::as_mut_simd_f32s(self.0);
        for v in head {
            *v = mish(simd, *v);
        }
        for v in tail {
            *v = mish_scalar(*v);
        }
    }
}

struct AddMish<'a> {
    h: &'a mut [f32],
    y: &'a [f32],
}

impl WithSimd for AddMish<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let (h_head, h_tail) = S::as_mut_simd_f32s(self.h);
        let (y_head, y_tail) = S::as_simd_f32s(self.y);
        for (h, y) in h_head.iter_mut().zip(y_head) {
            *h = simd.add_f32s(*h, mish(simd, *y));
        }
        for (h, y) in h_tail.iter_mut().zip(y_tail) {
            *h += mish_scalar(*y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Apply<'a>(&'a mut [f32]);

    impl WithSimd for Apply<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) {
            let (head, tail) = S::as_mut_simd_f32s(self.0);
            for v in head {
                *v = mish(simd, *v);
            }
            // 8016 values: a whole number of vectors of 1, 4, 8 or 16 lanes.
            assert!(
                tail.is_empty(),
                "the test's length is a whole number of vectors"
            );
        }
    }

    #[test]
    fn mish_matches_its_definition() {
        let xs: Vec<f32> = (-4000..4000)
            .map(|i| i as f32 * 0.01)
            .chain([-1e6, -45.0, 25.0, 1e6])
            .chain([0.0; 12])
            .collect();
        let mut got = xs.clone();
        Arch::new().dispatch(Apply(&mut got));
        for (x, got) in xs.iter().zip(&got) {
            let x64 = f64::from(*x);
            let want = x64 * x64.exp().ln_1p().tanh();
            assert!(
                (f64::from(*got) - want).abs() <= 1e-6 * (1.0 + want.abs()),
                "mish({x}) = {got}, expected {want}"
            );
        }
    }

    /// Mish by its definition, in f64.
    fn reference(x: f32) -> f64 {
        let x = f64::from(x);
        x * x.exp().ln_1p().tanh()
    }

    #[test]
    fn scalar_mish_matches_its_definition() {
        for i in -400..=400 {
            let x = i as f32 * 0.1;
            let (got, want) = (f64::from(mish_scalar(x)), reference(x));
            assert!(
                (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
                "mish({x}) = {got}, expected {want}"
            );
        }
    }

    #[test]
    fn slices_with_a_scalar_tail() {
        // 37 values: not a whole number of vectors of 4, 8 or 16 lanes.
        let xs: Vec<f32> = (0..37).map(|i| (i as f32 - 18.0) * 0.7).collect();
        let mut got = xs.clone();
        mish_in_place(Arch::new(), &mut got);
        let mut h: Vec<f32> = (0..37).map(|i| i as f32 * 0.25).collect();
        let h0 = h.clone();
        add_mish(Arch::new(), &mut h, &xs);
        for i in 0..xs.len() {
            let want = reference(xs[i]);
            assert!(
                (f64::from(got[i]) - want).abs() <= 1e-6 * (1.0 + want.abs()),
                "mish({}) = {}, expected {want}",
                xs[i],
                got[i]
            );
            let want_h = f64::from(h0[i]) + want;
            assert!(
                (f64::from(h[i]) - want_h).abs() <= 1e-5 * (1.0 + want_h.abs()),
                "h + mish at {i}: {} vs {want_h}",
                h[i]
            );
        }
    }
}
