//! Segment chains against rotating-beam theory.
//!
//! The shipped chains `uniform_flap_4`, `uniform_flap_8` and `uniform_flap_16` are Hencky bar chains of a
//! uniform cantilever (`N` rigid links of length `D = L/N`, the mass of each segment lumped at its mid-point,
//! joint springs `EI/D`, clamped root `2 EI/D`; see `docs/model-description.md`). Their flapwise natural
//! frequencies converge to those of the Euler–Bernoulli rotating beam at second order in `D`. This module
//! holds the published reference values ([`WRIGHT_1982`]), computes the chain's frequencies in the same
//! non-dimensional form with the modal analysis of [`crate::modal`] ([`chain_frequencies`]), and summarises
//! the convergence ([`convergence`], [`worst_error`]).
//!
//! # Non-dimensional form
//!
//! With mass per length `m`, flap stiffness `EI` and length `L` (the model parameters `m`, `EI_flap`, `L`)
//!
//! ```text
//! lambda = Omega sqrt(m L^4 / EI),      omega_bar = omega sqrt(m L^4 / EI)
//! ```
//!
//! where `Omega` is the rotor speed and `omega` a natural frequency in rad/s. For the unit blade
//! (`L = m = EI = 1`) `lambda` is `Omega` and `omega_bar` is `omega`. The reference assumes no hub radius,
//! no gravity (and the undamped frequencies ignore damping): the models' parameters `a` and `g` must be zero,
//! as they are by default in the shipped chains.

use blade_core::{Model, ModelError, Registry};

use crate::modal::{modal_analysis, ModalError, NewtonOptions, Stability};

/// First three flapwise natural frequencies `omega sqrt(m L^4/EI)` of a uniform rotating cantilever
/// without hub radius, against `lambda = Omega sqrt(m L^4/EI)`: rows `[lambda, mode 1, mode 2, mode 3]`.
///
/// Source: Wright, Smith, Thresher and Wang, "Vibration modes of centrifugally stiffened beams",
/// *Journal of Applied Mechanics* 49 (1982) 197–202 (Frobenius series); also tabulated by
/// J. R. Banerjee, "Free vibration of centrifugally stiffened uniform and tapered beams using the
/// dynamic stiffness method", *Journal of Sound and Vibration* 233(5) (2000) 857–875, and (end
/// points) by Hodges and Rutkowski, *AIAA Journal* 19 (1981). Independently reproduced to 0.015 % or
/// better by Richardson extrapolation of 128- and 256-segment chains.
pub const WRIGHT_1982: [[f64; 4]; 13] = [
    [0.0, 3.5160, 22.0345, 61.6972],
    [1.0, 3.6817, 22.1810, 61.8418],
    [2.0, 4.1373, 22.6149, 62.2732],
    [3.0, 4.7973, 23.3203, 62.9850],
    [4.0, 5.5850, 24.2733, 63.9668],
    [5.0, 6.4495, 25.4461, 65.2050],
    [6.0, 7.3604, 26.8091, 66.6840],
    [7.0, 8.2996, 28.3341, 68.3860],
    [8.0, 9.2568, 29.9954, 70.2930],
    [9.0, 10.2257, 31.7705, 72.3867],
    [10.0, 11.2023, 33.6404, 74.6493],
    [11.0, 12.1843, 35.5889, 77.0638],
    [12.0, 13.1702, 37.6031, 79.6145],
];

/// Number of modes in [`WRIGHT_1982`].
pub const REFERENCE_MODES: usize = 3;

/// The shipped uniform chains, coarsest first (each doubles the number of segments of the one before).
pub const UNIFORM_CHAINS: [&str; 3] = ["uniform_flap_4", "uniform_flap_8", "uniform_flap_16"];

/// The reference frequencies at a tabulated `lambda` (exact match), `None` between table rows.
pub fn reference(lambda: f64) -> Option<[f64; REFERENCE_MODES]> {
    WRIGHT_1982.iter().find(|row| row[0] == lambda).map(|row| [row[1], row[2], row[3]])
}

/// Why the chain frequencies could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BeamError {
    /// No model of that name.
    #[error("no model named `{0}`")]
    UnknownModel(String),
    /// The model lacks a parameter of the uniform blade (`L`, `m`, `EI_flap`, `Omega`) or a value is invalid.
    #[error(transparent)]
    Parameter(#[from] ModelError),
    /// The blade properties are not positive.
    #[error("model `{model}`: L, m and EI_flap must be positive (got L = {}, m = {}, EI_flap = {})", blade_core::Num(*.length), blade_core::Num(*.mass_per_length), blade_core::Num(*.stiffness))]
    BadProperties {
        /// Model name.
        model: String,
        /// `L`, m.
        length: f64,
        /// `m`, kg/m.
        mass_per_length: f64,
        /// `EI_flap`, N m^2.
        stiffness: f64,
    },
    /// The modal analysis failed.
    #[error("model `{model}` at lambda = {lambda}: {error}")]
    Modal {
        /// Model name.
        model: String,
        /// The rotation parameter.
        lambda: f64,
        /// The failure (in the message, so not also its `source`).
        error: ModalError,
    },
    /// No reference values at this `lambda`.
    #[error("lambda = {lambda} is not a row of the reference table (0, 1, ..., 12)")]
    NotTabulated {
        /// The rotation parameter asked for.
        lambda: f64,
    },
    /// Fewer modes than asked for.
    #[error("model `{model}` has {available} modes, {wanted} were asked for")]
    TooFewModes {
        /// Model name.
        model: String,
        /// Modes the model has.
        available: usize,
        /// Modes asked for.
        wanted: usize,
    },
    /// A mode among those asked for has a negative stiffness (static divergence).
    #[error("model `{model}` at lambda = {lambda}: mode {mode} is {stability:?} (negative stiffness), not an oscillation")]
    NotStable {
        /// Model name.
        model: String,
        /// The rotation parameter.
        lambda: f64,
        /// Mode number (1-based).
        mode: usize,
        /// Its stability.
        stability: Stability,
    },
}

/// Natural frequencies of a model's chain at one `lambda`, non-dimensional.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainFrequencies {
    /// Number of segments (= degrees of freedom of a flap-only chain).
    pub segments: usize,
    /// The rotation parameter `lambda`.
    pub lambda: f64,
    /// The first `k` undamped natural frequencies `omega sqrt(m L^4/EI)`, ascending.
    pub frequencies: Vec<f64>,
    /// The largest `|damping ratio|` of the damped eigenvalues of those modes: zero for an undamped chain
    /// (without joint dampers and, flap only, without gyroscopic coupling) up to round-off.
    pub largest_damping_ratio: f64,
}

/// The first `k` non-dimensional undamped natural frequencies `omega sqrt(m L^4/EI)` of the chain model
/// `model` at `lambda = Omega sqrt(m L^4/EI)`.
///
/// The model keeps its default parameters except the rotor speed `Omega`, which is set from `lambda` and the
/// model's `L`, `m`, `EI_flap`. The frequencies are the undamped ones of [`modal_analysis`] at the steady
/// equilibrium (`undamped_hz`, from `K phi = w^2 M0 phi`), sorted ascending.
///
/// # Errors
/// [`BeamError`] for an unknown model, missing parameters, a failed modal analysis, fewer than `k` modes, or
/// a divergent mode (negative stiffness).
pub fn chain_frequencies(registry: &Registry, model: &str, lambda: f64, k: usize) -> Result<ChainFrequencies, BeamError> {
    let mut md: Box<dyn Model> = registry.find(model).ok_or_else(|| BeamError::UnknownModel(model.to_string()))?;
    let (length, mass_per_length, stiffness) = (md.param("L")?, md.param("m")?, md.param("EI_flap")?);
    if !(length > 0.0 && mass_per_length > 0.0 && stiffness > 0.0) {
        return Err(BeamError::BadProperties { model: model.to_string(), length, mass_per_length, stiffness });
    }
    // omega_bar = omega * scale, lambda = Omega * scale.
    let scale = (mass_per_length * length.powi(4) / stiffness).sqrt();
    let Some(speed) = md.info().roles.rotor_speed else { return Err(BeamError::UnknownModel(format!("{model} (it names no rotor-speed parameter)"))) };
    md.set_param_by_index(speed, lambda / scale);
    let analysis = modal_analysis(md.as_ref(), &NewtonOptions::default())
        .map_err(|error| BeamError::Modal { model: model.to_string(), lambda, error })?;
    let segments = md.info().dof();
    if analysis.modes.len() < k {
        return Err(BeamError::TooFewModes { model: model.to_string(), available: analysis.modes.len(), wanted: k });
    }
    let mut modes: Vec<_> = analysis.modes.iter().collect();
    modes.sort_by(|a, b| a.undamped_hz.total_cmp(&b.undamped_hz));
    let mut frequencies = Vec::with_capacity(k);
    let mut largest_damping_ratio = 0.0f64;
    for (i, mode) in modes.iter().take(k).enumerate() {
        // Only a negative stiffness disqualifies a mode. The damped eigenvalues of an undamped chain have real
        // parts at round-off level, which the damped classification may call `Flutter` or `Stable`.
        if mode.stability == Stability::Divergent || mode.undamped_hz <= 0.0 {
            return Err(BeamError::NotStable { model: model.to_string(), lambda, mode: i + 1, stability: mode.stability });
        }
        frequencies.push(2.0 * std::f64::consts::PI * mode.undamped_hz * scale);
        largest_damping_ratio = largest_damping_ratio.max(mode.damping_ratio.abs());
    }
    Ok(ChainFrequencies { segments, lambda, frequencies, largest_damping_ratio })
}

/// Signed relative error `(value - reference) / reference`.
pub fn relative_error(value: f64, reference: f64) -> f64 {
    (value - reference) / reference
}

/// Convergence of one mode at one `lambda` over a sequence of chains.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// Mode number (1-based).
    pub mode: usize,
    /// The rotation parameter.
    pub lambda: f64,
    /// The reference frequency ([`WRIGHT_1982`]).
    pub reference: f64,
    /// Number of segments of each chain, in the order given.
    pub segments: Vec<usize>,
    /// The chains' frequencies `omega sqrt(m L^4/EI)`.
    pub frequencies: Vec<f64>,
    /// Signed relative errors against the reference (fractions, not per cent).
    pub errors: Vec<f64>,
    /// Observed orders between consecutive chains: `ln(|e_a| / |e_b|) / ln(N_b / N_a)`
    /// (`log2(e_N / e_2N)` when `N` doubles); one fewer than the chains.
    pub orders: Vec<f64>,
    /// Ratios `e_a / e_b` of consecutive signed errors (`4` for second order and a doubling).
    pub ratios: Vec<f64>,
    /// Richardson extrapolation of the last two chains for a second-order error:
    /// `f_b + (f_b - f_a) / ((N_b/N_a)^2 - 1)`, `(4 f_2N - f_N) / 3` for a doubling; `NaN` with one chain.
    pub richardson: f64,
    /// Its signed relative error against the reference.
    pub richardson_error: f64,
}

/// The convergence of the first `modes` (at most [`REFERENCE_MODES`]) modes at a tabulated `lambda` over the
/// chain models `models` (finest last), one entry per mode.
///
/// # Errors
/// [`BeamError::NotTabulated`] if `lambda` is not a row of [`WRIGHT_1982`]; [`BeamError`] from
/// [`chain_frequencies`].
pub fn convergence(registry: &Registry, models: &[&str], lambda: f64, modes: usize) -> Result<Vec<Convergence>, BeamError> {
    let reference = reference(lambda).ok_or(BeamError::NotTabulated { lambda })?;
    let modes = modes.min(REFERENCE_MODES);
    let chains: Vec<ChainFrequencies> =
        models.iter().map(|m| chain_frequencies(registry, m, lambda, modes)).collect::<Result<_, _>>()?;
    Ok((0..modes)
        .map(|k| {
            let segments: Vec<usize> = chains.iter().map(|c| c.segments).collect();
            let frequencies: Vec<f64> = chains.iter().map(|c| c.frequencies[k]).collect();
            let errors: Vec<f64> = frequencies.iter().map(|f| relative_error(*f, reference[k])).collect();
            let pairs = || (0..chains.len().saturating_sub(1)).map(|i| (i, i + 1));
            let orders = pairs()
                .map(|(a, b)| (errors[a].abs() / errors[b].abs()).ln() / (segments[b] as f64 / segments[a] as f64).ln())
                .collect();
            let ratios = pairs().map(|(a, b)| errors[a] / errors[b]).collect();
            let richardson = match chains.len() {
                0 | 1 => f64::NAN,
                n => {
                    let (fa, fb) = (frequencies[n - 2], frequencies[n - 1]);
                    let r = segments[n - 1] as f64 / segments[n - 2] as f64;
                    fb + (fb - fa) / (r * r - 1.0)
                }
            };
            Convergence {
                mode: k + 1,
                lambda,
                reference: reference[k],
                segments,
                frequencies,
                errors,
                orders,
                ratios,
                richardson,
                richardson_error: relative_error(richardson, reference[k]),
            }
        })
        .collect())
}

/// The largest relative error of a chain model over every row of [`WRIGHT_1982`] and its first `modes`
/// (at most [`REFERENCE_MODES`]) modes: `(|error|, lambda, mode)` with the mode 1-based.
///
/// # Errors
/// [`BeamError`] from [`chain_frequencies`].
pub fn worst_error(registry: &Registry, model: &str, modes: usize) -> Result<(f64, f64, usize), BeamError> {
    let modes = modes.min(REFERENCE_MODES);
    let mut worst = (0.0, 0.0, 0);
    for row in &WRIGHT_1982 {
        let chain = chain_frequencies(registry, model, row[0], modes)?;
        for (k, f) in chain.frequencies.iter().enumerate() {
            let e = relative_error(*f, row[k + 1]).abs();
            if e > worst.0 {
                worst = (e, row[0], k + 1);
            }
        }
    }
    Ok(worst)
}

/// The flap and lag families of a coupled lag-flap chain at one `lambda`.
#[derive(Debug, Clone, PartialEq)]
pub struct FamilyFrequencies {
    /// The rotation parameter `lambda`.
    pub lambda: f64,
    /// The first `k` flap frequencies `omega sqrt(m L^4/EI)` (coordinates `beta_*`), ascending.
    pub flap: Vec<f64>,
    /// The first `k` lag frequencies (coordinates `zeta_*`), ascending.
    pub lag: Vec<f64>,
    /// The first `k` torsion frequencies (coordinates `theta_*`, pitch hinges), ascending; empty for
    /// a chain without pitch hinges.
    pub torsion: Vec<f64>,
    /// The largest coupling entry of `M` and `K` between the families, relative to the largest entry:
    /// zero (to rounding) for the straight blade, where the families decouple.
    pub coupling: f64,
}

/// The lag-beam reference: `sqrt(omega_flap^2 - lambda^2)`, the lag frequency of the uniform
/// Euler-Bernoulli rotating beam with equal flap and lag stiffness (the centrifugal term of in-plane
/// motion softens it by `Omega^2`).
pub fn lag_reference(flap: f64, lambda: f64) -> f64 {
    (flap * flap - lambda * lambda).sqrt()
}

/// The torsion reference: the `k`-th (from 1) frequency of the uniform clamped-free rotating shaft
/// `(GJ theta')' = i_p (theta'' + Omega^2 theta)`, `omega^2 = (GJ/i_p) ((2k - 1) pi/(2 L))^2 + Omega^2`
/// (the propeller moment of a flat section adds `Omega^2`), in rad/s.
pub fn torsion_reference(k: usize, torsional_stiffness: f64, pitch_inertia: f64, length: f64, omega: f64) -> f64 {
    let wave = (2.0 * k as f64 - 1.0) * std::f64::consts::PI / (2.0 * length);
    (torsional_stiffness / pitch_inertia * wave * wave + omega * omega).sqrt()
}

/// The first `k` flap, lag and (with pitch hinges) torsion frequencies of a coupled chain
/// (`uniform_lag_flap_16`, `uniform_lfp_20`: coordinates `beta_*`, `zeta_*`, `theta_*`) at `lambda`,
/// each family from its own block of the linearisation at the straight blade (the blocks between the
/// families vanish there: [`FamilyFrequencies::coupling`]).
///
/// # Errors
/// As [`chain_frequencies`]; [`BeamError::TooFewModes`] when the flap or lag family, or a torsion
/// family that exists, has fewer than `k` coordinates.
pub fn family_frequencies(registry: &Registry, model: &str, lambda: f64, k: usize) -> Result<FamilyFrequencies, BeamError> {
    let mut md: Box<dyn Model> = registry.find(model).ok_or_else(|| BeamError::UnknownModel(model.to_string()))?;
    let (length, mass_per_length, stiffness) = (md.param("L")?, md.param("m")?, md.param("EI_flap")?);
    if !(length > 0.0 && mass_per_length > 0.0 && stiffness > 0.0) {
        return Err(BeamError::BadProperties { model: model.to_string(), length, mass_per_length, stiffness });
    }
    let scale = (mass_per_length * length.powi(4) / stiffness).sqrt();
    let Some(speed) = md.info().roles.rotor_speed else { return Err(BeamError::UnknownModel(format!("{model} (it names no rotor-speed parameter)"))) };
    md.set_param_by_index(speed, lambda / scale);
    let lin = crate::modal::linearise(md.as_ref(), &NewtonOptions::default()).map_err(|error| BeamError::Modal { model: model.to_string(), lambda, error })?;
    let names = md.info().coordinates;
    let pick = |prefix: &str| -> Vec<usize> { (0..names.len()).filter(|&i| names[i].name.starts_with(prefix)).collect() };
    let (flap, lag, torsion) = (pick("beta_"), pick("zeta_"), pick("theta_"));
    // A chain without pitch hinges has no torsion family; one that has it must have `k` modes.
    let families: &[&Vec<usize>] = if torsion.is_empty() { &[&flap, &lag] } else { &[&flap, &lag, &torsion] };
    for family in families {
        if family.len() < k {
            return Err(BeamError::TooFewModes { model: model.to_string(), available: family.len(), wanted: k });
        }
    }
    let block = |a: &nalgebra::DMatrix<f64>, r: &[usize], c: &[usize]| nalgebra::DMatrix::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])]);
    let mut coupling = 0.0f64;
    for (a, b) in [(&flap, &lag), (&flap, &torsion), (&lag, &torsion)] {
        coupling = coupling.max(block(&lin.mass, a, b).amax() / lin.mass.amax() + block(&lin.stiffness, a, b).amax() / lin.stiffness.amax());
    }
    let frequencies = |idx: &[usize]| -> Result<Vec<f64>, BeamError> {
        let (m, kk) = (block(&lin.mass, idx, idx), block(&lin.stiffness, idx, idx));
        let l = m.cholesky().ok_or_else(|| BeamError::Modal { model: model.to_string(), lambda, error: ModalError::MassNotPositiveDefinite { q: lin.equilibrium.q.clone() } })?.l();
        let li = l.try_inverse().ok_or_else(|| BeamError::Modal { model: model.to_string(), lambda, error: ModalError::Eigen })?;
        let sym = &li * kk * li.transpose();
        let sym = (&sym + sym.transpose()) * 0.5;
        let mut w: Vec<f64> = sym.symmetric_eigen().eigenvalues.iter().copied().collect();
        w.sort_by(f64::total_cmp);
        w.iter().take(k).enumerate().map(|(i, w2)| {
            if *w2 > 0.0 { Ok(w2.sqrt() * scale) } else { Err(BeamError::NotStable { model: model.to_string(), lambda, mode: i + 1, stability: Stability::Divergent }) }
        }).collect()
    };
    let torsion = if torsion.is_empty() { Vec::new() } else { frequencies(&torsion)? };
    Ok(FamilyFrequencies { lambda, flap: frequencies(&flap)?, lag: frequencies(&lag)?, torsion, coupling })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_table_is_sorted_and_increasing() {
        for w in WRIGHT_1982.windows(2) {
            assert!(w[1][0] > w[0][0]);
            assert!(w[1][1..=REFERENCE_MODES].iter().zip(&w[0][1..=REFERENCE_MODES]).all(|(a, b)| a > b), "frequencies rise with lambda");
        }
        assert_eq!(reference(12.0), Some([13.1702, 37.6031, 79.6145]));
        assert_eq!(reference(0.5), None);
    }

    #[test]
    fn unknown_model_is_an_error() {
        assert_eq!(chain_frequencies(&crate::test_models::REGISTRY, "no_such_model", 0.0, 3), Err(BeamError::UnknownModel("no_such_model".into())));
    }
}
