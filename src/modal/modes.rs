//! Linearisation at the equilibrium and the modal solution of
//! `M0 x'' + C x' + K x = 0`.
//!
//! # Assumptions
//!
//! * `M0` is symmetric positive definite (it is for every generated model; a
//!   failed Cholesky factorisation is reported as [`ModalError::MassNotPositiveDefinite`]).
//! * `K` is used as derived. Its symmetric part drives the *undamped* problem
//!   `K phi = w^2 M0 phi` (for a `K` with a circulatory, antisymmetric part, such as
//!   aerodynamic stiffness, the undamped frequencies are those of the symmetric part and
//!   say nothing of stability, which the damped eigenvalues alone decide); the *damped* problem uses the full `M0`, `C`, `K` through
//!   the first-order matrix `A = [[0, I], [-M0^-1 K, -M0^-1 C]]` and its complex
//!   eigenvalues `lambda = sigma +- i w_d`.
//!
//! # Results
//!
//! * Modes are **sorted** by undamped natural frequency `w_n = |lambda|`, ascending.
//!   An oscillatory mode appears once (the eigenvalue with positive imaginary part).
//! * A statically unstable configuration (an eigenvalue `w^2 < 0` of the undamped
//!   problem, e.g. a negative spring stiffness) is not an error: the mode is
//!   reported with [`Stability::Divergent`], its growth rate in `growth_rate` and
//!   frequencies of zero. Overdamped modes (real negative eigenvalues) are
//!   [`Stability::Overdamped`].
//! * Modes are named as engineers name them (`1F`, `2F`, `1L`, `1T`, `2F/1T 62/35 %`) from
//!   the bodies' deflections along the span ([`super::naming`]).
//! * Mode shapes are the coordinate part of the eigenvectors, scaled so that the
//!   largest component is `1` (real for undamped modes; rotated to a real largest
//!   component for damped ones, magnitudes reported), and labelled by their dominant coordinate.

use blade_core::Model;
use nalgebra::{Complex, DMatrix};

use super::equilibrium::{equilibrium, Equilibrium, EquilibriumError, NewtonOptions};
use super::naming::{name_all, Kinematics, ModeName, Named, SpanShape};

/// The linear system at an equilibrium.
#[derive(Debug, Clone)]
pub struct Linearisation {
    /// The equilibrium.
    pub equilibrium: Equilibrium,
    /// `M0 = M(q*)` (kg m^2).
    pub mass: DMatrix<f64>,
    /// `C = -dF/dq'` at `(q*, 0)` (N m s/rad): dampers and gyroscopic terms.
    pub damping: DMatrix<f64>,
    /// `K = -dF/dq` at `(q*, 0)` (N m/rad).
    pub stiffness: DMatrix<f64>,
}

/// Stability of one mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// Oscillates and decays (or is undamped).
    Stable,
    /// Decays without oscillating (real negative eigenvalue pair).
    Overdamped,
    /// Oscillates with growing amplitude (flutter-like, `sigma > 0`).
    Flutter,
    /// Grows without oscillating: a negative stiffness (static divergence).
    Divergent,
}

/// One natural mode.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Mode {
    /// Undamped natural frequency from `K phi = w^2 M0 phi` (Hz); `0` if divergent.
    pub undamped_hz: f64,
    /// Natural frequency `|lambda| / 2 pi` of the damped system (Hz).
    pub natural_hz: f64,
    /// Damped frequency `Im(lambda) / 2 pi` (Hz); `0` for non-oscillatory modes.
    pub damped_hz: f64,
    /// Damping ratio `-Re(lambda) / |lambda|` (negative when growing).
    pub damping_ratio: f64,
    /// Growth rate `Re(lambda)` (1/s) when positive, else `0`.
    pub growth_rate: f64,
    /// Stability class.
    pub stability: Stability,
    /// Magnitudes of the mode-shape components, largest = 1, in coordinate order.
    pub shape: Vec<f64>,
    /// Undamped mode shape (real), largest component = 1.
    pub undamped_shape: Vec<f64>,
    /// Index of the dominant coordinate.
    pub dominant: usize,
    /// Name of the dominant coordinate.
    pub dominant_name: &'static str,
    /// The mode in the engineer's words (`2F`, `1L`; [`super::naming`]), where the model's
    /// bodies can be read.
    #[serde(flatten)]
    pub naming: Option<ModeName>,
    /// The deflection along the span (scaled as [`super::naming::name_all`] says); not stored.
    #[serde(skip)]
    pub span: Option<SpanShape>,
    /// The blade (from 1) of a rotor on a fixed hub whose mode this is: the blades decouple there,
    /// and each blade's modes are found and named from its own block ([`modal_analysis`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blade: Option<usize>,
}

/// A number of JSON, where `null` stands for NaN (JSON has no NaN; serde_json writes it as `null`).
pub(crate) fn nan_or_number<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(<Option<f64> as serde::Deserialize>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Numbers of JSON, `null` for NaN.
pub(crate) fn nan_or_numbers<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(<Vec<Option<f64>> as serde::Deserialize>::deserialize(d)?.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// Reads back a mode serialised as JSON (what `modes.json` and a shard hold) for a model of
/// `info` (which names the dominant coordinate).
///
/// # Errors
/// A message when `v` is not such a mode.
pub fn restore_mode(v: &serde_json::Value, info: &'static blade_core::ModelInfo) -> Result<Mode, String> {
    #[derive(serde::Deserialize)]
    struct Stored {
        #[serde(deserialize_with = "nan_or_number")]
        undamped_hz: f64,
        #[serde(deserialize_with = "nan_or_number")]
        natural_hz: f64,
        #[serde(deserialize_with = "nan_or_number")]
        damped_hz: f64,
        #[serde(deserialize_with = "nan_or_number")]
        damping_ratio: f64,
        #[serde(deserialize_with = "nan_or_number")]
        growth_rate: f64,
        stability: Stability,
        #[serde(deserialize_with = "nan_or_numbers")]
        shape: Vec<f64>,
        #[serde(deserialize_with = "nan_or_numbers")]
        undamped_shape: Vec<f64>,
        dominant: usize,
        #[serde(flatten)]
        naming: Option<ModeName>,
        #[serde(default)]
        blade: Option<usize>,
    }
    let m: Stored = serde_json::from_value(v.clone()).map_err(|e| format!("not a stored mode: {e}"))?;
    let dominant_name = info.coordinates.get(m.dominant).ok_or_else(|| format!("a stored mode's dominant coordinate {} is not one of `{}`'s", m.dominant, info.name))?.name;
    Ok(Mode {
        undamped_hz: m.undamped_hz,
        natural_hz: m.natural_hz,
        damped_hz: m.damped_hz,
        damping_ratio: m.damping_ratio,
        growth_rate: m.growth_rate,
        stability: m.stability,
        shape: m.shape,
        undamped_shape: m.undamped_shape,
        dominant: m.dominant,
        dominant_name,
        naming: m.naming,
        span: None,
        blade: m.blade,
    })
}

impl Named for Mode {
    fn real_shape(&self) -> &[f64] {
        if self.undamped_shape.is_empty() { &self.shape } else { &self.undamped_shape }
    }

    fn set_name(&mut self, name: ModeName, shape: SpanShape) {
        self.naming = Some(name);
        self.span = Some(shape);
    }
}

impl Mode {
    /// The mode's name: `2F` ([`super::naming`]), or the dominant coordinate's name where the
    /// model's bodies cannot be read.
    pub fn name(&self) -> &str {
        self.naming.as_ref().map_or(self.dominant_name, |n| n.name.as_str())
    }

    /// The name with the shares of a coupled mode (`2F/1T 62/35 %`).
    pub fn label(&self) -> &str {
        self.naming.as_ref().map_or(self.dominant_name, |n| n.label.as_str())
    }

    /// Frequency per rotor revolution (`natural_hz / (Omega / 2 pi)`), if `omega` > 0.
    pub fn per_rev(&self, omega: f64) -> Option<f64> {
        (omega > 0.0).then(|| self.natural_hz / (omega / (2.0 * std::f64::consts::PI)))
    }
}

/// Modal analysis of one configuration.
#[derive(Debug, Clone)]
pub struct ModalAnalysis {
    /// The linearisation the modes come from.
    pub linear: Linearisation,
    /// Modes sorted by `natural_hz`.
    pub modes: Vec<Mode>,
}

/// Why the modal analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// No equilibrium (the cause is part of the message, not a separate `source`).
    #[error("no equilibrium: {0}")]
    Equilibrium(EquilibriumError),
    /// `M0` is not positive definite.
    #[error("the mass matrix is not positive definite at the equilibrium q = {q:?} rad")]
    MassNotPositiveDefinite {
        /// Equilibrium (rad).
        q: Vec<f64>,
    },
    /// The eigenvalue computation failed (non-finite matrices).
    #[error("the eigenvalue problem could not be solved (non-finite entries?)")]
    Eigen,
    /// An analysis that failed in a shard (`blade campbell --shard`), read back by `blade merge`:
    /// its message.
    #[error("{0}")]
    Stored(String),
    /// The model is a rotor in the inertial frame with fixed-frame coordinates free (a moving hub,
    /// inflow states): its linearisation has periodic coefficients.
    #[error("model `{model}` is a rotor whose equations are periodic in time ({}); modes at a frozen instant mean nothing: analyse its stability against rotor speed instead (`blade stability --model {model}`, or `blade.stability` in Python){}", periodic_why(.inflow_only), periodic_hint(.inflow_only))]
    Periodic {
        /// The model.
        model: String,
        /// Whether the only free fixed-frame coordinates are inflow states (the hub is held or
        /// there is none): holding the hub would not help.
        inflow_only: bool,
    },
    /// The equilibrium found at `t = 0` does not hold over a revolution (forward flight, cyclic
    /// pitch): the steady state is a periodic orbit.
    #[error("model `{model}` has no steady equilibrium at these parameters: the one found at t = 0 leaves |F| = {residual:.3e} at t = {t:.6} s (forward flight or cyclic pitch make the loads vary with azimuth); modes at a frozen instant mean nothing: find the periodic response and its Floquet stability instead (`blade periodic --model {model}`, or `blade.periodic` in Python)")]
    NotSteady {
        /// The model.
        model: String,
        /// Largest residual over the revolution.
        residual: f64,
        /// Where.
        t: f64,
    },
}

/// Why a rotor's equations are periodic ([`ModalError::Periodic`]).
fn periodic_why(inflow_only: &bool) -> &'static str {
    if *inflow_only { "its Pitt–Peters inflow states couple the turning blades even on a fixed hub" } else { "blades turning on a moving hub" }
}

/// What to do about it besides `blade stability`.
fn periodic_hint(inflow_only: &bool) -> &'static str {
    if *inflow_only { "" } else { ", or hold the hub for the blades' modes on a fixed hub (`--hold hub`)" }
}

impl From<EquilibriumError> for ModalError {
    fn from(e: EquilibriumError) -> Self {
        ModalError::Equilibrium(e)
    }
}

fn matrix(n: usize, fill: impl FnOnce(&mut [f64])) -> DMatrix<f64> {
    let mut v = vec![0.0; n * n];
    fill(&mut v);
    DMatrix::from_column_slice(n, n, &v)
}

/// Finds the equilibrium and linearises there.
pub fn linearise(model: &dyn Model, options: &NewtonOptions) -> Result<Linearisation, ModalError> {
    if is_periodic_rotor(model.info()) {
        return Err(ModalError::periodic(model.info()));
    }
    let eq = equilibrium(model, options)?;
    let info = model.info();
    if let Some(speed) = info.roles.rotor_speed {
        let omega = model.params()[speed];
        if omega > 0.0 && omega.is_finite()
            && let Some((residual, t)) = super::steady_residual(model, &eq.q, eq.stiffness_scale, 2.0 * std::f64::consts::PI / omega, super::equilibrium::EQUILIBRIUM_SAMPLES)
        {
            return Err(ModalError::NotSteady { model: info.name.to_owned(), residual, t });
        }
    }
    let n = model.info().dof();
    let t = options.t;
    let zero = vec![0.0; n];
    let mass = matrix(n, |m| model.mass_matrix(t, &eq.q, m));
    let stiffness = -matrix(n, |j| model.forces_jacobian_q(t, &eq.q, &zero, j));
    let damping = -matrix(n, |j| model.forces_jacobian_qdot(t, &eq.q, &zero, j));
    Ok(Linearisation { equilibrium: eq, mass, damping, stiffness })
}

/// Whether `info` is a rotor whose equations are periodic in time: one with a fixed-frame
/// coordinate (a hub that moves, a Pitt–Peters inflow state) beside its turning blades. On a fixed
/// hub (every fixed-frame coordinate held, [`crate::hold::Held`], or none at all) each blade's
/// equations are those of the blade alone in its own turning frame: constant in hover, and the
/// steady check of [`linearise`] refuses what forward flight or cyclic pitch make periodic.
pub fn is_periodic_rotor(info: &blade_core::ModelInfo) -> bool {
    info.rotor.is_some_and(|r| !r.fixed.is_empty())
}

impl ModalError {
    /// The refusal of a rotor whose equations are periodic ([`is_periodic_rotor`]).
    pub fn periodic(info: &blade_core::ModelInfo) -> ModalError {
        let inflow_only = info.rotor.is_some_and(|r| r.fixed.iter().all(|&i| info.roles.is_inflow_state(i)));
        ModalError::Periodic { model: info.name.to_owned(), inflow_only }
    }
}

/// Equilibrium, linearisation and modes of a model at its current parameters.
///
/// A rotor on a fixed hub is analysed blade by blade: its blades do not couple (checked: every
/// entry of `M`, `C` and `K` between two blades vanishes to `1e-12` of the matrix's largest), so
/// its modes are `Nb` copies of each blade's, any multiblade combination of a set (collective,
/// cyclic, differential) a mode at the same frequency. Each blade's block is solved and named by
/// itself (`1F blade 2`, [`Mode::blade`]); from the whole matrix the eigensolver would return
/// arbitrary mixtures of the degenerate copies, which no name describes.
pub fn modal_analysis(model: &dyn Model, options: &NewtonOptions) -> Result<ModalAnalysis, ModalError> {
    let linear = linearise(model, options)?;
    let names: Vec<&'static str> = model.info().coordinates.iter().map(|c| c.name).collect();
    if let Some(blocks) = blade_blocks(model.info(), &linear) {
        let modes = blade_modes(model, options.t, &linear, &names, &blocks)?;
        return Ok(ModalAnalysis { linear, modes });
    }
    let mut modes = modes_of(&linear, names)?;
    if let Some(kin) = Kinematics::of(model, None) {
        name_all(&kin, options.t, &linear.equilibrium.q, &mut modes);
    }
    Ok(ModalAnalysis { linear, modes })
}

/// The coordinates of each blade of a rotor on a fixed hub whose blades do not couple in
/// `linear`; `None` for any other model (then analysed whole).
fn blade_blocks(info: &blade_core::ModelInfo, linear: &Linearisation) -> Option<Vec<Vec<usize>>> {
    let rotor = info.rotor?;
    let n = info.dof();
    if rotor.blades < 2 || !rotor.fixed.is_empty() {
        return None;
    }
    let blocks: Vec<Vec<usize>> = rotor.blade_coordinates.iter().map(|b| b.to_vec()).collect();
    let mut owner = vec![usize::MAX; n];
    for (k, b) in blocks.iter().enumerate() {
        for &i in b {
            if i >= n || owner[i] != usize::MAX {
                return None;
            }
            owner[i] = k;
        }
    }
    if owner.contains(&usize::MAX) {
        return None;
    }
    let decoupled = |x: &DMatrix<f64>| {
        let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        (0..n).all(|j| (0..n).all(|i| owner[i] == owner[j] || x[(i, j)].abs() <= 1e-12 * scale))
    };
    (decoupled(&linear.mass) && decoupled(&linear.damping) && decoupled(&linear.stiffness)).then_some(blocks)
}

/// The modes of each blade's block of `linear`, shapes in the whole model's coordinates, named
/// from the blade's own bodies; sorted by frequency (to nine digits), then blade.
fn blade_modes(model: &dyn Model, t: f64, linear: &Linearisation, names: &[&'static str], blocks: &[Vec<usize>]) -> Result<Vec<Mode>, ModalError> {
    let n = names.len();
    let mut all = Vec::with_capacity(n);
    for (k, block) in blocks.iter().enumerate() {
        let pick = |x: &DMatrix<f64>| DMatrix::from_fn(block.len(), block.len(), |i, j| x[(block[i], block[j])]);
        let equilibrium = Equilibrium { q: block.iter().map(|&i| linear.equilibrium.q[i]).collect(), ..linear.equilibrium.clone() };
        let sub = Linearisation { equilibrium, mass: pick(&linear.mass), damping: pick(&linear.damping), stiffness: pick(&linear.stiffness) };
        let mut modes = modes_of(&sub, block.iter().map(|&i| names[i]).collect()).map_err(|e| match e {
            ModalError::MassNotPositiveDefinite { .. } => ModalError::MassNotPositiveDefinite { q: linear.equilibrium.q.clone() },
            e => e,
        })?;
        let widen = |v: &[f64]| {
            let mut out = vec![0.0; n];
            if v.len() == block.len() {
                for (&i, x) in block.iter().zip(v) {
                    out[i] = *x;
                }
            }
            out
        };
        for m in &mut modes {
            m.shape = widen(&m.shape);
            m.undamped_shape = if m.undamped_shape.is_empty() { Vec::new() } else { widen(&m.undamped_shape) };
            m.dominant = block[m.dominant];
            m.dominant_name = names[m.dominant];
            m.blade = Some(k + 1);
        }
        if let Some(kin) = Kinematics::of(model, Some(block)) {
            name_all(&kin, t, &linear.equilibrium.q, &mut modes);
        }
        for m in &mut modes {
            if let Some(naming) = &mut m.naming {
                naming.name = format!("{} blade {}", naming.name, k + 1);
                naming.label = format!("{} blade {}", naming.label, k + 1);
            }
        }
        all.extend(modes);
    }
    let key = |m: &Mode| format!("{:.8e}", m.natural_hz).parse::<f64>().unwrap_or(m.natural_hz);
    all.sort_by(|x, y| key(x).total_cmp(&key(y)).then(x.blade.cmp(&y.blade)));
    Ok(all)
}

fn normalise_real(v: &[f64]) -> (Vec<f64>, usize) {
    let (idx, big) = v.iter().enumerate().fold((0, 0.0f64), |(bi, bv), (i, x)| if x.abs() > bv { (i, x.abs()) } else { (bi, bv) });
    if big == 0.0 {
        return (v.to_vec(), 0);
    }
    let s = v[idx];
    (v.iter().map(|x| x / s).collect(), idx)
}

/// The modes of a linearisation; `names` are the coordinate names.
pub fn modes_of(lin: &Linearisation, names: Vec<&'static str>) -> Result<Vec<Mode>, ModalError> {
    let n = lin.mass.nrows();
    let q = lin.equilibrium.q.clone();
    let chol = lin.mass.clone().cholesky().ok_or(ModalError::MassNotPositiveDefinite { q: q.clone() })?;
    if !lin.stiffness.iter().chain(lin.damping.iter()).all(|x| x.is_finite()) {
        return Err(ModalError::Eigen);
    }
    // Undamped: L^-1 K_s L^-T y = w^2 y, phi = L^-T y.
    let ks = (&lin.stiffness + lin.stiffness.transpose()) * 0.5;
    let l = chol.l();
    // L^-1 K_s L^-T by two triangular solves.
    let x = l.solve_lower_triangular(&ks).ok_or(ModalError::MassNotPositiveDefinite { q: q.clone() })?;
    let sym = l.solve_lower_triangular(&x.transpose()).ok_or(ModalError::MassNotPositiveDefinite { q: q.clone() })?;
    let sym = (&sym + sym.transpose()) * 0.5;
    let (values, vectors) = blade_linalg::symmetric_eigen(n, sym.as_slice()).ok_or(ModalError::Eigen)?;
    let lt = l.transpose();
    let mut undamped: Vec<(f64, Vec<f64>)> = values
        .into_iter()
        .zip(vectors)
        .map(|(w2, y)| {
            let phi = lt.solve_upper_triangular(&nalgebra::DVector::from_vec(y)).unwrap_or_else(|| nalgebra::DVector::zeros(n));
            (w2, phi.iter().copied().collect())
        })
        .collect();
    undamped.sort_by(|a, b| a.0.total_cmp(&b.0));

    // Damped: first-order matrix A.
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&(-chol.solve(&lin.stiffness)));
    a.view_mut((n, n), (n, n)).copy_from(&(-chol.solve(&lin.damping)));
    let eig = blade_linalg::eigen(2 * n, a.as_slice()).ok_or(ModalError::Eigen)?;
    let pairs: Vec<(Complex<f64>, Vec<Complex<f64>>)> = eig
        .values
        .iter()
        .zip(eig.vectors)
        .map(|(&(re, im), v)| (Complex::new(re, im), v[..n].iter().map(|&(r, i)| Complex::new(r, i)).collect()))
        .collect();
    // One eigenvalue per mode: positive imaginary part, or the real ones.
    let oscillates = |l: &Complex<f64>| l.im > 1e-9 * l.norm().max(1.0);
    let mut picked: Vec<(Complex<f64>, Vec<Complex<f64>>)> = pairs.iter().filter(|(l, _)| oscillates(l)).cloned().collect();
    let mut reals: Vec<(Complex<f64>, Vec<Complex<f64>>)> = pairs.iter().filter(|(l, _)| l.im.abs() <= 1e-9 * l.norm().max(1.0)).cloned().collect();
    reals.sort_by(|x, y| y.0.re.total_cmp(&x.0.re));
    // Real eigenvalues come in pairs per mode (overdamped or divergent); keep the
    // more unstable (larger real part) of each pair.
    picked.extend(reals.iter().step_by(2).cloned());
    picked.truncate(n);
    // The eigensolver's round-off on a real part is about eps * |A|: for a stiff
    // chain |A| ~ omega_max^2 dwarfs the low modes' |lambda|, so a mode only counts
    // as growing when its real part clears that noise floor.
    let noise = 1e3 * f64::EPSILON * a.norm();
    let mut vectors: Vec<Vec<Complex<f64>>> = Vec::with_capacity(picked.len());
    let mut modes: Vec<Mode> = picked
        .into_iter()
        .map(|(lambda, vector)| {
            let shape = magnitudes(&vector);
            vectors.push(vector);
            let oscillatory = lambda.im > 1e-9 * lambda.norm().max(1.0);
            let stability = match (oscillatory, lambda.re > noise.max(1e-12 * lambda.norm().max(1.0))) {
                (true, false) => Stability::Stable,
                (true, true) => Stability::Flutter,
                (false, true) => Stability::Divergent,
                (false, false) => Stability::Overdamped,
            };
            let dominant = shape.iter().enumerate().fold(0, |b, (i, x)| if *x > shape[b] { i } else { b });
            Mode {
                undamped_hz: 0.0,
                natural_hz: lambda.norm() / (2.0 * std::f64::consts::PI),
                damped_hz: if oscillatory { lambda.im / (2.0 * std::f64::consts::PI) } else { 0.0 },
                damping_ratio: if lambda.norm() > 0.0 { -lambda.re / lambda.norm() } else { 0.0 },
                growth_rate: lambda.re.max(0.0),
                stability,
                shape,
                undamped_shape: vec![],
                dominant,
                dominant_name: names.get(dominant).copied().unwrap_or(""),
                naming: None,
                span: None,
                blade: None,
            }
        })
        .collect();
    // Pair each damped mode with the undamped mode of the largest modal assurance criterion between the
    // complex eigenvector and the real undamped shape (phases included, so shapes of equal magnitudes but
    // different signs, such as the first and a high torsion mode, are told apart), best pairs first.
    // The dot products u_k . v_i of every pair as two real matrix products (the real and
    // imaginary parts), the norms once each: `O(n^3)` in a product, not `n^2` separate loops.
    let m_count = vectors.len();
    let u_mat = DMatrix::<f64>::from_fn(n, n, |r, k| undamped[k].1[r]);
    let v_re = DMatrix::<f64>::from_fn(n, m_count, |r, i| vectors[i][r].re);
    let v_im = DMatrix::<f64>::from_fn(n, m_count, |r, i| vectors[i][r].im);
    let (dot_re, dot_im) = (u_mat.tr_mul(&v_re), u_mat.tr_mul(&v_im));
    let nu: Vec<f64> = (0..n).map(|k| u_mat.column(k).norm_squared()).collect();
    let nv: Vec<f64> = (0..m_count).map(|i| v_re.column(i).norm_squared() + v_im.column(i).norm_squared()).collect();
    let mut scores: Vec<(f64, usize, usize)> = Vec::with_capacity(m_count * n);
    for i in 0..m_count {
        for k in 0..n {
            let score = if nu[k] > 0.0 && nv[i] > 0.0 { (dot_re[(k, i)].powi(2) + dot_im[(k, i)].powi(2)) / (nu[k] * nv[i]) } else { 0.0 };
            scores.push((score, i, k));
        }
    }
    scores.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut pair: Vec<Option<usize>> = vec![None; modes.len()];
    let mut used = vec![false; n];
    for (_, i, k) in scores {
        if pair[i].is_none() && !used[k] {
            pair[i] = Some(k);
            used[k] = true;
        }
    }
    // With a symmetric K (springs, gravity, centrifugal stiffness) a negative undamped eigenvalue is a
    // static divergence whatever the damping does to the eigenvalue; a K with a circulatory part
    // (aerodynamic stiffness) has no such reading, and the damped eigenvalues decide alone.
    let k_scale = lin.stiffness.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let circulatory = (&lin.stiffness - lin.stiffness.transpose()).iter().fold(0.0f64, |m, x| m.max(x.abs())) > 1e-9 * k_scale;
    for (m, k) in modes.iter_mut().zip(pair) {
        if let Some(k) = k {
            let w2 = undamped[k].0;
            m.undamped_hz = if w2 > 0.0 { w2.sqrt() / (2.0 * std::f64::consts::PI) } else { 0.0 };
            m.undamped_shape = normalise_real(&undamped[k].1).0;
            if w2 < 0.0 && !circulatory && m.stability != Stability::Divergent {
                m.stability = Stability::Divergent;
                m.growth_rate = m.growth_rate.max((-w2).sqrt());
            }
        }
    }
    modes.sort_by(|x, y| x.natural_hz.total_cmp(&y.natural_hz));
    Ok(modes)
}

/// Magnitudes of a complex shape, largest component = 1.
pub(crate) fn magnitudes(v: &[Complex<f64>]) -> Vec<f64> {
    let m: Vec<f64> = v.iter().map(|x| x.norm()).collect();
    let big = m.iter().copied().fold(0.0, f64::max);
    if big > 0.0 { m.iter().map(|x| x / big).collect() } else { m }
}
