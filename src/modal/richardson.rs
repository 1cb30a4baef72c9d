//! Frequencies with a known discretisation error: the Richardson extrapolation of a chain and its
//! refinement.
//!
//! A chain of `N` rigid segments converges to the continuous blade at order `p = 2` in the segment
//! length (`blade-discretise`, "Convergence"): `f_N = f + c N^-p + O(N^-2p)`. With the chain at
//! `N` and at `2N` segments (the second the exact refinement of the first), the extrapolation
//!
//! ```text
//! f_R = f_2N + (f_2N - f_N) / (2^p - 1)
//! ```
//!
//! removes the leading error, and `|f_R - f_2N|` estimates the error of the finer chain (and
//! bounds that of `f_R` where the error is as asymptotic as the measured order says). Modes are
//! paired by name (`2F` with `2F`, [`super::naming`]), else by frequency order. The measured
//! accuracy on the uniform blade (Wright et al.) and on twisted, offset, swept and drooped blades
//! is in `docs/validation.md`.

use serde::Serialize;

use super::report::ModesRow;

/// One mode of a Richardson pair.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExtrapolatedMode {
    /// The mode's name (`2F`; the coarse chain's mode number where the modes have none).
    pub name: String,
    /// The name with the shares of a coupled mode.
    pub label: String,
    /// Natural frequency of the chain at `N` segments (Hz).
    pub coarse_hz: f64,
    /// ... at `2N` segments (Hz).
    pub fine_hz: f64,
    /// Extrapolated (Hz).
    pub extrapolated_hz: f64,
    /// Error estimate `|f_R - f_2N|` (Hz).
    pub error_hz: f64,
    /// `error_hz / extrapolated_hz`.
    pub relative_error: f64,
}

/// The extrapolated modes of one configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Extrapolated {
    /// The swept value (SI), if any.
    pub value: Option<f64>,
    /// The convergence order used.
    pub order: u32,
    /// The modes of the coarse chain, in its frequency order, each with its partner.
    pub modes: Vec<ExtrapolatedMode>,
}

/// `f_2N + (f_2N - f_N)/(2^p - 1)`.
pub fn richardson(coarse: f64, fine: f64, order: u32) -> f64 {
    fine + (fine - coarse) / (f64::from(2u32.pow(order.clamp(1, 16))) - 1.0)
}

/// Pairs the modes of `coarse` (N segments) with those of `fine` (2N) and extrapolates each.
pub fn extrapolate(coarse: &ModesRow, fine: &ModesRow, order: u32) -> Extrapolated {
    let named = |r: &ModesRow| r.modes.iter().all(|m| m.naming.is_some());
    let by_name = named(coarse) && named(fine);
    let mut used = vec![false; fine.modes.len()];
    let modes = coarse
        .modes
        .iter()
        .enumerate()
        .filter_map(|(k, c)| {
            let j = if by_name { fine.modes.iter().enumerate().position(|(j, f)| !used[j] && f.name() == c.name())? } else { (k < fine.modes.len()).then_some(k)? };
            used[j] = true;
            let f = &fine.modes[j];
            let r = richardson(c.natural_hz, f.natural_hz, order);
            let error = (r - f.natural_hz).abs();
            let name = if by_name { c.name().to_owned() } else { format!("mode {}", k + 1) };
            let label = if by_name { c.label().to_owned() } else { name.clone() };
            Some(ExtrapolatedMode { name, label, coarse_hz: c.natural_hz, fine_hz: f.natural_hz, extrapolated_hz: r, error_hz: error, relative_error: if r != 0.0 { error / r.abs() } else { 0.0 } })
        })
        .collect();
    Extrapolated { value: coarse.value, order, modes }
}

#[cfg(test)]
mod tests {
    use super::richardson;

    /// A quantity with a pure second-order error is recovered exactly.
    #[test]
    fn removes_a_pure_second_order_error() {
        let f = |n: f64| 3.0 + 7.0 / (n * n);
        assert!((richardson(f(16.0), f(32.0), 2) - 3.0).abs() < 1e-14);
        let g = |n: f64| 1.0 + 2.0 / n;
        assert!((richardson(g(8.0), g(16.0), 1) - 1.0).abs() < 1e-14);
    }
}
