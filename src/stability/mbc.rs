//! Multiblade coordinates (Coleman's transformation), applied numerically to the
//! periodic linearisation.
//!
//! # Convention
//!
//! Blade `k = 0 .. Nb-1` is at azimuth `psi_k = Omega t + phi_k`
//! ([`blade_core::RotorInfo::phases`]). For every template coordinate `q` of the
//! blade (`zeta`), its `Nb` copies `q_k` become
//!
//! ```text
//! q_k = q_0 + sum_{l=1..L} (q_lc cos(l psi_k) + q_ls sin(l psi_k)) [+ q_d (-1)^k]
//! ```
//!
//! the collective `q_0`, the cyclic pairs `q_lc`, `q_ls` (`L = (Nb-1)/2`, or
//! `(Nb-2)/2` for even `Nb`) and, for even `Nb`, the differential `q_d`: `q = T1 z`
//! with `z` = [fixed coordinates, then per template coordinate its `Nb`
//! multiblade coordinates in the order `0, 1c, 1s, 2c, 2s, ..., d`]. With
//! `T2 = dT1/dpsi`, `T3 = d2T1/dpsi2` (constant `Omega`):
//!
//! ```text
//! q' = T1 z' + Omega T2 z,   q'' = T1 z'' + 2 Omega T2 z' + Omega^2 T3 z
//! M_z = T1^T M T1,   C_z = T1^T (C T1 + 2 Omega M T2),
//! K_z = T1^T (K T1 + Omega C T2 + Omega^2 M T3)
//! ```
//!
//! (the terms the transform's time derivatives add are the `T2`, `T3` terms;
//! premultiplying by `T1^T` keeps `M_z` symmetric and the eigenvalues unchanged).
//! For an isotropic rotor with `Nb >= 3` the transformed coefficients are constant
//! even on an anisotropic hub; [`Mbc::residual`] is their largest variation over a
//! period relative to their size, sampled at [`MBC_SAMPLES`] instants, and the
//! analysis uses their average.

use blade_core::RotorInfo;
use nalgebra::DMatrix;

use super::steady::{state_matrix, Coefficients, Periodic, PeriodicError};

/// Instants of one period at which the transformed system is formed.
pub const MBC_SAMPLES: usize = 16;

/// What a multiblade coordinate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MbcKind {
    /// A fixed-frame (hub) coordinate.
    Fixed,
    /// A Pitt–Peters inflow state (fixed frame): `0`, `c` or `s`.
    Inflow(char),
    /// The collective of a blade coordinate.
    Collective,
    /// The cosine cyclic of harmonic `l`.
    Cosine(usize),
    /// The sine cyclic of harmonic `l`.
    Sine(usize),
    /// The differential (even `Nb`).
    Differential,
}

/// One multiblade coordinate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MbcCoordinate {
    /// `x_h`, `zeta_0`, `zeta_1c`, `zeta_1s`, `zeta_d`.
    pub name: String,
    /// The template (or fixed) coordinate it belongs to.
    pub base: String,
    /// Kind.
    pub kind: MbcKind,
}

/// The multiblade coordinates of a rotor and the transformation matrices.
#[derive(Debug, Clone)]
pub struct Transform {
    /// The rotor layout.
    pub rotor: RotorInfo,
    /// `z` coordinate `i`.
    pub coordinates: Vec<MbcCoordinate>,
    /// `columns[i]`: for blade coordinate `(k, j)`, the `z` index of its group's first entry.
    group_start: Vec<usize>,
    /// Number of coordinates.
    n: usize,
}

impl Transform {
    /// The multiblade coordinates of `rotor` for a model whose coordinates are `names` and whose
    /// Pitt–Peters inflow states (if any) are `inflow`.
    pub fn new(rotor: RotorInfo, names: &[&str], inflow: Option<[usize; 3]>) -> Self {
        let nb = rotor.blades;
        let mut coordinates = Vec::new();
        for &f in rotor.fixed {
            coordinates.push(MbcCoordinate { name: names[f].to_owned(), base: names[f].to_owned(), kind: fixed_kind(f, inflow) });
        }
        let mut group_start = Vec::new();
        for base in rotor.blade_coordinate_names {
            group_start.push(coordinates.len());
            coordinates.push(MbcCoordinate { name: format!("{base}_0"), base: (*base).to_owned(), kind: MbcKind::Collective });
            for l in 1..=harmonics(nb) {
                coordinates.push(MbcCoordinate { name: format!("{base}_{l}c"), base: (*base).to_owned(), kind: MbcKind::Cosine(l) });
                coordinates.push(MbcCoordinate { name: format!("{base}_{l}s"), base: (*base).to_owned(), kind: MbcKind::Sine(l) });
            }
            if nb.is_multiple_of(2) && nb >= 2 {
                coordinates.push(MbcCoordinate { name: format!("{base}_d"), base: (*base).to_owned(), kind: MbcKind::Differential });
            }
        }
        Transform { rotor, coordinates, group_start, n: names.len() }
    }

    /// `T1`, `T2`, `T3` at the azimuth `omega t` of the hub.
    pub fn matrices(&self, omega_t: f64) -> [DMatrix<f64>; 3] {
        let n = self.n;
        let mut t = [DMatrix::zeros(n, n), DMatrix::zeros(n, n), DMatrix::zeros(n, n)];
        for (a, &f) in self.rotor.fixed.iter().enumerate() {
            t[0][(f, a)] = 1.0;
        }
        for (j, &start) in self.group_start.iter().enumerate() {
            for k in 0..self.rotor.blades {
                let row = self.rotor.blade_coordinates[k][j];
                let psi = omega_t + self.rotor.phases[k];
                for (m, c) in self.coordinates[start..start + self.rotor.blades].iter().enumerate() {
                    let col = start + m;
                    let (v, d1, d2) = match c.kind {
                        MbcKind::Collective => (1.0, 0.0, 0.0),
                        MbcKind::Cosine(l) => {
                            let (s, co, lf) = ((l as f64 * psi).sin(), (l as f64 * psi).cos(), l as f64);
                            (co, -lf * s, -lf * lf * co)
                        }
                        MbcKind::Sine(l) => {
                            let (s, co, lf) = ((l as f64 * psi).sin(), (l as f64 * psi).cos(), l as f64);
                            (s, lf * co, -lf * lf * s)
                        }
                        MbcKind::Differential => (if k % 2 == 0 { 1.0 } else { -1.0 }, 0.0, 0.0),
                        MbcKind::Fixed | MbcKind::Inflow(_) => unreachable!("fixed coordinates are not in blade groups"),
                    };
                    t[0][(row, col)] = v;
                    t[1][(row, col)] = d1;
                    t[2][(row, col)] = d2;
                }
            }
        }
        t
    }
}

/// The kind of fixed-frame coordinate `i`: an inflow state of `inflow` (`0`, `c`, `s`) or a hub
/// coordinate.
pub fn fixed_kind(i: usize, inflow: Option<[usize; 3]>) -> MbcKind {
    match inflow.and_then(|s| s.iter().position(|&c| c == i)) {
        Some(k) => MbcKind::Inflow(['0', 'c', 's'][k]),
        None => MbcKind::Fixed,
    }
}

/// Cyclic harmonics of `nb` blades: `(nb - 1)/2`, `(nb - 2)/2` for even `nb`.
pub fn harmonics(nb: usize) -> usize {
    if nb.is_multiple_of(2) { nb.saturating_sub(2) / 2 } else { (nb - 1) / 2 }
}

/// `M_z`, `C_z`, `K_z` and the first-order matrix at one instant.
type Sample = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

/// The periodic system in multiblade coordinates.
#[derive(Debug, Clone)]
pub struct Mbc {
    /// The coordinates.
    pub transform: Transform,
    /// Average over the period of `M_z`.
    pub mass: DMatrix<f64>,
    /// Average of `C_z`.
    pub damping: DMatrix<f64>,
    /// Average of `K_z`.
    pub stiffness: DMatrix<f64>,
    /// The first-order matrix of the averages.
    pub state: DMatrix<f64>,
    /// `max_t |A_z(t) - A_avg|_max / |A_avg|_max`: zero (to rounding) when the
    /// transformed system is time-invariant.
    pub residual: f64,
}

/// Why the transformation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MbcError {
    /// The model is not a rotor.
    #[error("model `{0}` is not described as a rotor ([rotor]): multiblade coordinates need its blades")]
    NotARotor(String),
    /// The linearisation failed.
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
    /// The steady state is a periodic orbit, not a constant equilibrium.
    #[error("the steady state of `{0}` varies with azimuth (a periodic orbit: forward flight or cyclic pitch); multiblade coordinates need a constant equilibrium: use the method `floquet` or `auto`")]
    NotSteady(String),
}

impl Mbc {
    /// Transforms the periodic linearisation `p` of a rotor.
    ///
    /// # Errors
    /// [`MbcError`].
    pub fn new(p: &Periodic<'_>) -> Result<Self, MbcError> {
        let info = p.model.info();
        let rotor = info.rotor.ok_or_else(|| MbcError::NotARotor(info.name.to_owned()))?;
        if let super::steady::Steady::Orbit(_) = p.steady {
            return Err(MbcError::NotSteady(info.name.to_owned()));
        }
        let names: Vec<&str> = info.coordinates.iter().map(|c| c.name).collect();
        let transform = Transform::new(rotor, &names, info.roles.inflow_states);
        let n = names.len();
        let period = p.period();
        // Identical, equally spaced blades: the coefficients one pitch `T/Nb` on are those at `t`
        // with the blades permuted, so only the samples of the first pitch are evaluated (checked
        // at `T/Nb` against the permuted `t = 0`; [`pitch_symmetry`]).
        let (per_pitch, powers, mut c0) = match pitch_symmetry(p, MBC_SAMPLES) {
            Some((nb, c0, powers)) => (MBC_SAMPLES / nb, powers, Some(c0)),
            None => (MBC_SAMPLES, Vec::new(), None),
        };
        let first: Vec<Coefficients> = (0..per_pitch).map(|s| c0.take().unwrap_or_else(|| p.at(period * s as f64 / MBC_SAMPLES as f64))).collect();
        let mut samples = Vec::with_capacity(MBC_SAMPLES);
        for s in 0..MBC_SAMPLES {
            let t = period * s as f64 / MBC_SAMPLES as f64;
            let [t1, t2, t3] = transform.matrices(p.omega * t);
            let moved;
            let c = if s < per_pitch {
                &first[s]
            } else {
                moved = permuted(&first[s % per_pitch], &powers[s / per_pitch]);
                &moved
            };
            let w = p.omega;
            let mz = t1.transpose() * &c.mass * &t1;
            let cz = t1.transpose() * (&c.damping * &t1 + &c.mass * &t2 * (2.0 * w));
            let kz = t1.transpose() * (&c.stiffness * &t1 + &c.damping * &t2 * w + &c.mass * &t3 * (w * w));
            let a = state_matrix(&mz, &cz, &kz).ok_or(PeriodicError::SingularMass { t })?;
            samples.push((mz, cz, kz, a));
        }
        let avg = |f: &dyn Fn(&Sample) -> &DMatrix<f64>| {
            samples.iter().fold(DMatrix::zeros(f(&samples[0]).nrows(), f(&samples[0]).ncols()), |acc, s| acc + f(s)) / samples.len() as f64
        };
        let (mass, damping, stiffness) = (avg(&|s| &s.0), avg(&|s| &s.1), avg(&|s| &s.2));
        let state = state_matrix(&mass, &damping, &stiffness).ok_or(PeriodicError::SingularMass { t: 0.0 })?;
        let mean_a = avg(&|s| &s.3);
        let scale = mean_a.amax().max(f64::MIN_POSITIVE);
        let residual = samples.iter().map(|s| (&s.3 - &mean_a).amax() / scale).fold(0.0, f64::max);
        debug_assert_eq!(state.nrows(), 2 * n);
        Ok(Mbc { transform, mass, damping, stiffness, state, residual })
    }
}

/// `c` with the blades moved on `k` pitches: entry `(i, j)` is `c`'s `(sigma_k(i), sigma_k(j))`.
fn permuted(c: &Coefficients, sigma_k: &[usize]) -> Coefficients {
    let n = sigma_k.len();
    let p = |x: &DMatrix<f64>| DMatrix::from_fn(n, n, |i, j| x[(sigma_k[i], sigma_k[j])]);
    Coefficients { mass: p(&c.mass), damping: p(&c.damping), stiffness: p(&c.stiffness) }
}

/// The blade symmetry of an equilibrium `p` sampled at `samples` instants over the period: `Nb`,
/// the coefficients at `t = 0` and the coordinate maps `sigma^k` (`k = 0 .. Nb-1`) of `k`
/// pitches, when the blades are identical and equally spaced (the permutation of
/// [`super::floquet::blade_permutation`]), `Nb` divides `samples`, the equilibrium is the same
/// on every blade and the coefficients at `T/Nb` are those at `0` permuted, to `1e-8` of their
/// largest entry (D. A. Peters, *Fast Floquet theory and trim for multi-bladed rotorcraft*,
/// JAHS 39(4), 1994: `A(t + T/Nb) = P A(t) P^T`); `None` otherwise (every sample evaluated).
fn pitch_symmetry(p: &Periodic<'_>, samples: usize) -> Option<(usize, Coefficients, Vec<Vec<usize>>)> {
    let (nb, sigma) = super::floquet::blade_permutation(p)?;
    if nb < 2 || !samples.is_multiple_of(nb) {
        return None;
    }
    let n = p.dof();
    let sigma: Vec<usize> = sigma[..n].to_vec();
    let x = p.initial_state();
    let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if (0..n).any(|i| (x[i] - x[sigma[i]]).abs() > 1e-8 * scale || (x[n + i] - x[n + sigma[i]]).abs() > 1e-8 * scale) {
        return None;
    }
    let c0 = p.at(0.0);
    let ctau = p.at(p.period() / nb as f64);
    let moved = permuted(&c0, &sigma);
    let close = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).amax() <= 1e-8 * a.amax().max(b.amax());
    if !(close(&ctau.mass, &moved.mass) && close(&ctau.damping, &moved.damping) && close(&ctau.stiffness, &moved.stiffness)) {
        return None;
    }
    let mut powers: Vec<Vec<usize>> = vec![(0..n).collect()];
    for k in 1..nb {
        let last = &powers[k - 1];
        powers.push((0..n).map(|i| last[sigma[i]]).collect());
    }
    Some((nb, c0, powers))
}
