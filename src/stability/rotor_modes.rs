//! Fixed-frame modes of a rotor: eigenvalues, damping, and names from the
//! dominant multiblade or hub coordinate.
//!
//! # Conventions
//!
//! * A mode is one eigenvalue `lambda = sigma + i omega` with `omega >= 0`
//!   (its conjugate is the same mode); a real eigenvalue is a mode of its own.
//!   `frequency_hz = omega/(2 pi)` (the fixed-frame frequency), `damping_ratio =
//!   -sigma/|lambda|`, `real_part = sigma` (1/s; positive: the mode grows as
//!   `e^{sigma t}`).
//! * The shape is the coordinate part of the eigenvector in the coordinates the
//!   analysis used (multiblade coordinates for a rotor), unit norm.
//! * The dominant coordinate has the largest kinetic-energy share
//!   `M_ii |z_i|^2` (the diagonal of the transformed mass matrix makes metres of
//!   hub motion and radians of lag comparable); a cyclic pair `(q_lc, q_ls)`
//!   counts as one. A Pitt–Peters inflow state counts with its apparent mass (`S M_i/Omega^2`,
//!   independent of the states' filter rate), the cosine and sine states as one pair. Names: a hub
//!   coordinate by its name (`x_h`); an inflow state as `inflow 0`, `inflow c`, `inflow s` (the
//!   larger of a pair); `zeta
//!   collective`, `zeta differential`; a cyclic pair by its whirl: the rotor's
//!   centre-of-mass vector `q_lc + i q_ls` of the mode turns forward (with the
//!   rotor) or backward, at the signed frequency `omega_w`; in the rotating frame
//!   it is at `omega_w - l Omega`: **advancing** when that is positive,
//!   **regressing** when negative (`zeta regressing`, `zeta advancing`; `zeta
//!   cyclic 2 regressing` for `l = 2`).
//! * Where the model's bodies can be read ([`BladeNamer`]), the blade coordinate's name gives
//!   way to the blade mode's (`1L regressing`, `2F collective`; [`crate::modal::naming`]):
//!   blade 0's shape in the dominant group, read from its bodies' deflections.

use nalgebra::DMatrix;
use nalgebra::Complex;

use super::mbc::{MbcCoordinate, MbcKind};
use super::steady::Periodic;
use crate::modal::naming::{nodes, Kinematics};

/// An eigenvalue with the coordinate part of its eigenvector.
pub type Eigenpair = (Complex<f64>, Vec<Complex<f64>>);

/// One fixed-frame mode.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RotorMode {
    /// Eigenvalue real part `sigma` (1/s).
    pub real_part: f64,
    /// Imaginary part `omega >= 0` (rad/s).
    pub imag_part: f64,
    /// `omega/(2 pi)` (Hz).
    pub frequency_hz: f64,
    /// `-sigma/|lambda|`.
    pub damping_ratio: f64,
    /// Name from the dominant coordinate (`1L regressing`, `x_h`; `zeta regressing` where the bodies cannot be read).
    pub name: String,
    /// Index of the dominant coordinate.
    pub dominant: usize,
    /// Eigenvector, coordinate part, unit norm (not serialised).
    #[serde(skip)]
    pub shape: Vec<Complex<f64>>,
}

impl RotorMode {
    /// `lambda` as a complex number.
    pub fn lambda(&self) -> Complex<f64> {
        Complex::new(self.real_part, self.imag_part)
    }
}

/// Names of the coordinates of a non-rotor analysis (`inflow`: the Pitt–Peters inflow states).
pub fn plain_coordinates(names: &[&str], inflow: Option<[usize; 3]>) -> Vec<MbcCoordinate> {
    names.iter().enumerate().map(|(i, n)| MbcCoordinate { name: (*n).to_owned(), base: (*n).to_owned(), kind: super::mbc::fixed_kind(i, inflow) }).collect()
}

/// Whether an eigenpair is one of the inflow states' filter modes: the eigenvalue `-c`,
/// `c = INFLOW_GAUGE Omega`, with neither motion nor inflow (the states move as
/// `nu' = -c nu`, so `lambda = nu + nu'/c = 0`): the shape lies in the inflow states to
/// [`FILTER_PURITY`] of its energy and the eigenvalue is `-c` to [`FILTER_TOLERANCE`] of `c`.
/// Such modes are a property of how the states are carried, not of the rotor; the analyses leave
/// them out.
pub fn is_inflow_filter(lambda: Complex<f64>, shape: &[Complex<f64>], coordinates: &[MbcCoordinate], omega: f64) -> bool {
    let c = blade_schema::aero::INFLOW_GAUGE * omega;
    let carries_states = coordinates.iter().any(|x| matches!(x.kind, MbcKind::Inflow(_)));
    let at_filter_rate = (lambda.re + c).abs() <= FILTER_TOLERANCE * c && lambda.im.abs() <= FILTER_TOLERANCE * c;
    if !(carries_states && at_filter_rate) {
        return false;
    }
    let total: f64 = shape.iter().map(|z| z.norm_sqr()).sum();
    let outside: f64 = shape.iter().zip(coordinates).filter(|(_, x)| !matches!(x.kind, MbcKind::Inflow(_))).map(|(z, _)| z.norm_sqr()).sum();
    total > 0.0 && outside <= FILTER_PURITY * total
}

/// Relative tolerance on the eigenvalue of an inflow filter mode ([`is_inflow_filter`]).
pub const FILTER_TOLERANCE: f64 = 1e-6;

/// Largest share of a filter mode's shape outside the inflow states ([`is_inflow_filter`]).
pub const FILTER_PURITY: f64 = 1e-10;

/// Names the blade's part of rotor modes in the engineer's words ([`crate::modal::naming`]):
/// the shape of blade 0 (the multiblade group of the dominant coordinate, every template
/// coordinate of that group, turned to a real shape) read from the bodies of blade 0.
#[derive(Debug, Clone)]
pub struct BladeNamer {
    kin: Kinematics,
    q: Vec<f64>,
    /// Template coordinate `j` -> coordinate of blade 0 (the identity for a single blade).
    blade: Vec<usize>,
    rotor: bool,
}

impl BladeNamer {
    /// The namer of `p`'s model at its steady state at `t = 0`; `None` when its bodies cannot be
    /// read.
    pub fn of(p: &Periodic<'_>) -> Option<BladeNamer> {
        let info = p.model.info();
        let n = info.dof();
        let q: Vec<f64> = p.initial_state()[..n].to_vec();
        let (blade, rotor) = match info.rotor {
            Some(r) => (r.blade_coordinates.first()?.to_vec(), true),
            None => ((0..n).collect(), false),
        };
        let kin = Kinematics::of(p.model, Some(&blade))?;
        Some(BladeNamer { kin, q, blade, rotor })
    }

    /// The name (`1L`) of a complex template shape.
    fn name(&self, template: &[Complex<f64>]) -> Option<String> {
        let big = template.iter().copied().fold(Complex::new(0.0, 0.0), |b, x| if x.norm() > b.norm() { x } else { b });
        if big.norm() == 0.0 {
            return None;
        }
        let turn = big.conj() / big.norm();
        let mut phi = vec![0.0; self.q.len()];
        for (&c, x) in self.blade.iter().zip(template) {
            phi[c] = (x * turn).re;
        }
        let (shape, shares) = self.kin.deflection(0.0, &self.q, &phi);
        let family = shares.ranked()[0];
        Some(format!("{}{}", nodes(shape.family(family)) + 1, family.letter()))
    }
}

/// The modes of an eigenpair list: `lambdas` with their eigenvectors' coordinate parts; `blade`
/// names the blade's part in the engineer's words (`1L regressing`), else the dominant
/// coordinate's name does (`zeta regressing`).
pub fn name_modes(pairs: Vec<Eigenpair>, mass_diagonal: &[f64], coordinates: &[MbcCoordinate], omega: f64, blade: Option<&BladeNamer>) -> Vec<RotorMode> {
    let mut modes: Vec<RotorMode> = pairs
        .into_iter()
        .filter(|(lambda, shape)| !is_inflow_filter(*lambda, shape, coordinates, omega))
        .map(|(lambda, shape)| {
            let (name, dominant) = name_of(&shape, mass_diagonal, coordinates, lambda.im, omega, blade);
            RotorMode {
                real_part: lambda.re,
                imag_part: lambda.im,
                frequency_hz: lambda.im / (2.0 * std::f64::consts::PI),
                damping_ratio: if lambda.norm() > 0.0 { -lambda.re / lambda.norm() } else { 0.0 },
                name,
                dominant,
                shape,
            }
        })
        .collect();
    modes.sort_by(|a, b| a.imag_part.total_cmp(&b.imag_part).then(a.real_part.total_cmp(&b.real_part)));
    modes
}

/// One eigenvalue per mode (`Im >= 0`; real ones once per pair as they come) with the
/// coordinate part of its eigenvector, from a first-order matrix of `2n` states.
pub fn eigenpairs(a: &DMatrix<f64>, n: usize) -> Option<Vec<Eigenpair>> {
    let eig = eigen(a)?;
    let scale = a.amax().max(1.0);
    // The conjugate of each complex pair is the same mode; real eigenvalues all count.
    let kept: Vec<Complex<f64>> = eig
        .values
        .iter()
        .filter(|l| l.im >= -1e-12 * scale)
        .map(|l| if l.im.abs() <= 1e-12 * scale { Complex::new(l.re, 0.0) } else { *l })
        .collect();
    let vectors = eigenvectors(a, &eig, &kept, 1e-8 * scale);
    Some(
        kept.into_iter()
            .zip(vectors)
            .map(|(l, v)| {
                let mut shape: Vec<Complex<f64>> = v[..n].to_vec();
                let norm = shape.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
                if norm > 0.0 {
                    for x in &mut shape {
                        *x /= norm;
                    }
                }
                (l, shape)
            })
            .collect(),
    )
}

/// The eigenvalues and unit right eigenvectors of a real square matrix by faer's QR algorithm
/// ([`blade_linalg::eigen`]); `None` when they are not finite or the iteration fails. (nalgebra's
/// `complex_eigenvalues` iterates without a bound and does not return on some matrices with
/// repeated eigenvalues.)
pub fn eigen(a: &DMatrix<f64>) -> Option<Eigen> {
    let e = blade_linalg::eigen(a.nrows(), a.as_slice())?;
    let c = |(re, im): (f64, f64)| Complex::new(re, im);
    Some(Eigen { values: e.values.into_iter().map(c).collect(), vectors: e.vectors.into_iter().map(|v| v.into_iter().map(c).collect()).collect() })
}

/// The eigenvalues of a real square matrix ([`eigen`]).
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    eigen(a).map(|e| e.values)
}

/// A real matrix's eigenvalues and unit right eigenvectors (complex), in the solver's order.
#[derive(Debug, Clone)]
pub struct Eigen {
    /// Eigenvalues.
    pub values: Vec<Complex<f64>>,
    /// `vectors[k]` belongs to `values[k]`.
    pub vectors: Vec<Vec<Complex<f64>>>,
}

/// Eigenvectors of `a` (`dim x dim`, decomposed as `eig`) for the eigenvalues `lambdas` (each one
/// of `eig.values`, or its real part). An eigenvalue that appears once has the solver's vector. One
/// that appears `r` times (within `tolerance`; the collective and differential lag modes of an
/// isotropic rotor are one such pair) gets a basis of its eigenspace, combined into the basis that
/// is the unit vector at each of `r` pivot coordinates (chosen greedily among the first `dim/2`,
/// the coordinate part, by the largest remaining norm): decoupled degenerate modes come out pure
/// rather than as arbitrary mixtures. The eigenspace is the solver's `r` vectors, orthonormalised;
/// where they are not independent (a defective or nearly defective cluster: a vector within
/// `1e-6` of the span of the others) it is the right singular vectors of the `r` smallest singular
/// values of `a - lambda I` instead, an `O(dim^3)` decomposition per cluster.
pub fn eigenvectors(a: &DMatrix<f64>, eig: &Eigen, lambdas: &[Complex<f64>], tolerance: f64) -> Vec<Vec<Complex<f64>>> {
    let dim = a.nrows();
    let mut out: Vec<Option<Vec<Complex<f64>>>> = vec![None; lambdas.len()];
    let mut taken = vec![false; eig.values.len()];
    for i in 0..lambdas.len() {
        if out[i].is_some() {
            continue;
        }
        let same: Vec<usize> = (i..lambdas.len()).filter(|&j| out[j].is_none() && (lambdas[j] - lambdas[i]).norm() <= tolerance).collect();
        let r = same.len();
        // The solver's vector of each: its eigenvalue nearest `lambdas[j]` not yet taken.
        let mut basis: Vec<Vec<Complex<f64>>> = Vec::with_capacity(r);
        for &j in &same {
            let nearest = (0..eig.values.len()).filter(|&k| !taken[k]).min_by(|&x, &y| (eig.values[x] - lambdas[j]).norm().total_cmp(&(eig.values[y] - lambdas[j]).norm()));
            if let Some(k) = nearest.filter(|&k| (eig.values[k] - lambdas[j]).norm() <= tolerance.max(1e-12)) {
                taken[k] = true;
                basis.push(eig.vectors[k].clone());
            }
        }
        let basis = if basis.len() == r && (r == 1 || orthonormalise(&mut basis)) { basis } else { null_space(a, lambdas[i], r) };
        let basis = if r > 1 { pure_basis(basis, dim / 2) } else { basis };
        for (j, v) in same.into_iter().zip(basis) {
            out[j] = Some(v);
        }
    }
    out.into_iter().map(|v| v.unwrap_or_default()).collect()
}

/// Modified Gram-Schmidt on `b` in place; `false` when a vector is within `1e-6` (relative) of the
/// span of the ones before it.
fn orthonormalise(b: &mut [Vec<Complex<f64>>]) -> bool {
    for p in 0..b.len() {
        let before = b[p].iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        for q in 0..p {
            let d: Complex<f64> = b[q].iter().zip(&b[p]).map(|(u, v)| u.conj() * v).sum();
            let (head, tail) = b.split_at_mut(p);
            for (x, u) in tail[0].iter_mut().zip(&head[q]) {
                *x -= d * u;
            }
        }
        let after = b[p].iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        if after.is_nan() || after <= 1e-6 * before {
            return false;
        }
        for x in &mut b[p] {
            *x /= after;
        }
    }
    true
}

/// The right singular vectors of the `r` smallest singular values of `a - lambda I` (the null
/// space of a defective or nearly defective cluster).
fn null_space(a: &DMatrix<f64>, lambda: Complex<f64>, r: usize) -> Vec<Vec<Complex<f64>>> {
    let dim = a.nrows();
    let shifted = a.map(|x| Complex::new(x, 0.0)) - DMatrix::<Complex<f64>>::identity(dim, dim) * lambda;
    let svd = shifted.svd(false, true);
    let Some(v_t) = svd.v_t else {
        return vec![vec![Complex::new(0.0, 0.0); dim]; r];
    };
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|x, y| svd.singular_values[*x].total_cmp(&svd.singular_values[*y]));
    order[..r.min(order.len())].iter().map(|&k| (0..dim).map(|c| v_t[(k, c)].conj()).collect()).collect()
}

/// Recombines a basis of `r` vectors so that vector `p` is 1 at pivot coordinate `c_p` and 0 at
/// the other pivots (Gauss-Jordan with greedy pivots among the first `coords` entries).
fn pure_basis(mut b: Vec<Vec<Complex<f64>>>, coords: usize) -> Vec<Vec<Complex<f64>>> {
    let r = b.len();
    let mut pivots: Vec<usize> = Vec::with_capacity(r);
    for p in 0..r {
        // The pivot: the largest entry of rows p.. among the coordinates not yet used.
        let mut best = (0.0f64, p, 0usize);
        for (row, v) in b.iter().enumerate().skip(p) {
            for (c, x) in v.iter().enumerate().take(coords) {
                if !pivots.contains(&c) && x.norm() > best.0 {
                    best = (x.norm(), row, c);
                }
            }
        }
        if best.0 == 0.0 {
            return b;
        }
        b.swap(p, best.1);
        let c = best.2;
        pivots.push(c);
        let scale = b[p][c];
        for x in &mut b[p] {
            *x /= scale;
        }
        let pivot_row = b[p].clone();
        for (row, v) in b.iter_mut().enumerate() {
            if row != p {
                let f = v[c];
                for (x, y) in v.iter_mut().zip(&pivot_row) {
                    *x -= f * y;
                }
            }
        }
    }
    b
}

fn name_of(shape: &[Complex<f64>], mass_diagonal: &[f64], coordinates: &[MbcCoordinate], omega_mode: f64, omega: f64, blade: Option<&BladeNamer>) -> (String, usize) {
    // An inflow state's mass S M_i/(Omega c) depends on the filter rate c: it counts as the
    // apparent mass S M_i/Omega^2, INFLOW_GAUGE times it, so that names do not depend on c.
    let gauge = |i: usize| if matches!(coordinates[i].kind, MbcKind::Inflow(_)) { blade_schema::aero::INFLOW_GAUGE } else { 1.0 };
    let energy = |i: usize| gauge(i) * mass_diagonal.get(i).copied().unwrap_or(1.0).abs() * shape[i].norm_sqr();
    // Group the cyclic pairs: the sine partner of a cosine coordinate follows it.
    let mut best = (f64::NEG_INFINITY, 0usize);
    let mut i = 0;
    while i < coordinates.len() {
        // The inflow's cosine and sine states count together too (a whirling pair in hover), the
        // pair named by the larger.
        let inflow_pair = coordinates[i].kind == MbcKind::Inflow('c') && coordinates.get(i + 1).is_some_and(|x| x.kind == MbcKind::Inflow('s'));
        let e = match coordinates[i].kind {
            MbcKind::Cosine(_) if i + 1 < coordinates.len() => energy(i) + energy(i + 1),
            _ if inflow_pair => energy(i) + energy(i + 1),
            _ => energy(i),
        };
        if e > best.0 {
            best = (e, if inflow_pair && energy(i + 1) > 1.01 * energy(i) { i + 1 } else { i });
        }
        i += if matches!(coordinates[i].kind, MbcKind::Cosine(_)) || inflow_pair { 2 } else { 1 };
    }
    let d = best.1;
    let c = &coordinates[d];
    // The blade's shape in the dominant coordinate's group: every template coordinate's entry of
    // that kind (a cyclic pair as `a +- i b` in the sense of its whirl).
    let i = Complex::new(0.0, 1.0);
    let forward = match c.kind {
        MbcKind::Cosine(_) | MbcKind::Sine(_) => {
            let (a, b) = (shape[d], shape.get(d + 1).copied().unwrap_or_default());
            (a + i * b).norm() >= (a - i * b).norm()
        }
        _ => true,
    };
    let group = |kind: MbcKind| -> Vec<Complex<f64>> {
        let bases: Vec<&str> = coordinates.iter().filter(|x| x.kind == MbcKind::Collective).map(|x| x.base.as_str()).collect();
        bases
            .iter()
            .map(|b| {
                let at = |k: MbcKind| coordinates.iter().position(|x| x.base == *b && x.kind == k).map_or(Complex::new(0.0, 0.0), |j| shape[j]);
                match kind {
                    MbcKind::Cosine(l) | MbcKind::Sine(l) => {
                        let (a, s) = (at(MbcKind::Cosine(l)), at(MbcKind::Sine(l)));
                        if forward { a + i * s } else { a - i * s }
                    }
                    k => at(k),
                }
            })
            .collect()
    };
    let base = match (blade, c.kind) {
        (Some(namer), MbcKind::Fixed) if !namer.rotor => namer.name(shape),
        (Some(namer), kind) if namer.rotor && kind != MbcKind::Fixed => namer.name(&group(kind)),
        _ => None,
    }
    .unwrap_or_else(|| c.base.clone());
    let name = match c.kind {
        MbcKind::Fixed => base,
        MbcKind::Inflow(k) => format!("inflow {k}"),
        MbcKind::Collective => format!("{base} collective"),
        MbcKind::Differential => format!("{base} differential"),
        MbcKind::Cosine(l) | MbcKind::Sine(l) => {
            let whirl = if forward { omega_mode } else { -omega_mode };
            let rotating = whirl - l as f64 * omega;
            let sense = if rotating > 0.0 { "advancing" } else { "regressing" };
            if l == 1 { format!("{base} {sense}") } else { format!("{base} cyclic {l} {sense}") }
        }
    };
    (name, d)
}

/// The modal assurance criterion of two complex shapes, `|u^H v|^2/(|u|^2 |v|^2)`.
pub fn mac(u: &[Complex<f64>], v: &[Complex<f64>]) -> f64 {
    let dot: Complex<f64> = u.iter().zip(v).map(|(a, b)| a.conj() * b).sum();
    let (nu, nv) = (u.iter().map(|x| x.norm_sqr()).sum::<f64>(), v.iter().map(|x| x.norm_sqr()).sum::<f64>());
    if nu > 0.0 && nv > 0.0 { dot.norm_sqr() / (nu * nv) } else { 0.0 }
}
