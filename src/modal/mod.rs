//! Natural modes from the equations themselves: steady equilibrium, linearisation,
//! eigenanalysis and Campbell diagrams.
//!
//! A rotor dynamicist does not read natural frequencies off FFT peaks: with the
//! rotating frame steady, the blade has an equilibrium `q*` (coning, lag offset)
//! where `F(q*, 0) = 0` without external force. Linearising `M(q) q'' = F(q, q')`
//! there gives
//!
//! ```text
//! M0 x'' + C x' + K x = 0,   M0 = M(q*),  K = -dF/dq (q*, 0),  C = -dF/dq' (q*, 0)
//! ```
//!
//! `C` holds the dampers and the gyroscopic (Coriolis) coupling; `K` the springs,
//! gravity and the centrifugal stiffness. The modules:
//!
//! * [`equilibrium`]: damped Newton iteration on `F(q, 0) = 0` with the generated `dF/dq`.
//! * [`modes`]: the eigenproblems (undamped and damped), documented in the manner of
//!   nalgebra's decompositions.
//! * [`naming`]: modes in the engineer's words (`1F`, `2F/1T 62/35 %`) and their deflection
//!   along the span.
//! * [`richardson`]: a discretised blade's frequencies extrapolated from `N` and `2N` segments,
//!   with their error estimates.
//! * [`campbell`]: frequencies against rotor speed, with the per-rev excitation lines
//!   and their crossings.
//! * [`state_space`]: `A`, `B`, `C`, `D` at the equilibrium (`blade linearise`).
//! * [`report`]: the tables, plots and text of `blade modes` and `blade campbell`, and the files of `blade linearise`.

pub mod campbell;
pub mod equilibrium;
pub mod modes;
pub mod naming;
pub mod report;
pub mod richardson;
pub mod state_space;

pub use campbell::{campbell, Campbell, CampbellError, Crossing};
pub use equilibrium::{equilibrium, steady_residual, Equilibrium, EquilibriumError, NewtonOptions};
pub use modes::{linearise, modal_analysis, Linearisation, Mode, ModalAnalysis, ModalError, Stability};
pub use report::{modes_table, ModesRow, ModesTable};
pub use state_space::{state_space, Signal, StateSpace};
