//! Piecewise-linear span-wise properties and their exact integrals.

use crate::properties::Distribution;

/// A piecewise-linear function on `[0, L]`.
pub(crate) struct Piecewise {
    r: Vec<f64>,
    v: Vec<f64>,
}

impl Piecewise {
    pub(crate) fn new(d: &Distribution, length: f64) -> Self {
        match d {
            Distribution::Uniform(v) => Piecewise { r: vec![0.0, length], v: vec![*v, *v] },
            Distribution::Table(rows) => {
                let mut r: Vec<f64> = rows.iter().map(|x| x.0).collect();
                // The last row is at L within rounding (checked); make it exact.
                if let Some(last) = r.last_mut() {
                    *last = length;
                }
                Piecewise { r, v: rows.iter().map(|x| x.1).collect() }
            }
        }
    }

    fn at_piece(&self, k: usize, x: f64) -> f64 {
        let (r0, r1, v0, v1) = (self.r[k], self.r[k + 1], self.v[k], self.v[k + 1]);
        if x <= r0 {
            v0
        } else if x >= r1 {
            v1
        } else {
            v0 + (v1 - v0) * (x - r0) / (r1 - r0)
        }
    }

    /// Calls `f(lo, hi, v(lo), v(hi))` for every linear piece of `[a, b]`.
    fn pieces(&self, a: f64, b: f64, mut f: impl FnMut(f64, f64, f64, f64)) {
        for k in 0..self.r.len() - 1 {
            let lo = a.max(self.r[k]);
            let hi = b.min(self.r[k + 1]);
            if hi > lo {
                f(lo, hi, self.at_piece(k, lo), self.at_piece(k, hi));
            }
        }
    }

    /// `∫ v dx` over `[a, b]` (exact).
    pub(crate) fn integral(&self, a: f64, b: f64) -> f64 {
        let mut s = 0.0;
        self.pieces(a, b, |lo, hi, v0, v1| s += (hi - lo) * (v0 + v1) / 2.0);
        s
    }

    /// `∫ v (x - o) dx` over `[a, b]` (exact).
    pub(crate) fn moment(&self, a: f64, b: f64, o: f64) -> f64 {
        let mut s = 0.0;
        self.pieces(a, b, |lo, hi, v0, v1| {
            let (p, q) = (lo - o, hi - o);
            s += (hi - lo) / 6.0 * (v0 * (2.0 * p + q) + v1 * (p + 2.0 * q));
        });
        s
    }

    /// `∫ dx / v` over `[a, b]` (exact for linear `v > 0`).
    pub(crate) fn flexibility(&self, a: f64, b: f64) -> f64 {
        let mut s = 0.0;
        self.pieces(a, b, |lo, hi, v0, v1| s += (hi - lo) / log_mean(v0, v1));
        s
    }
}

/// The logarithmic mean `(b - a) / ln(b/a)` of two positive numbers (`a` if equal).
pub(crate) fn log_mean(a: f64, b: f64) -> f64 {
    let u = (b - a) / a;
    if u.abs() < 1e-12 { a * (1.0 + u / 2.0) } else { (b - a) / u.ln_1p() }
}

