//! An independent reference for the natural frequencies of rotating blades.
//!
//! The blade is a **geometrically exact rod** (Simo–Reissner) in the frame turning with the
//! hub, discretised by Lagrange finite elements, brought to its steady deformed equilibrium
//! under the centrifugal load by Newton's method, and linearised about it; the linearisation
//! (`M q'' + G q' + K q = 0`) is formed by automatic differentiation of the rod's energies, so
//! every second-order term of the centrifugal field (offset masses, section inertia, swept and
//! drooped geometry) and the prestress (shear, moments) is in `K` without being written by
//! hand. It shares no code with the discretiser (`blade-discretise`) or the multibody
//! derivations (`codegen`, `blade-interp`): the chains are checked against it.
//!
//! # The rod
//!
//! Reference geometry (`geometry.rs`), in the rotating frame (hub axis `+z`, blade along `-y`
//! at rest, leading edge towards `+x`): the pitch axis leaves the root at `(0, -a, 0)` in the
//! direction `A(s) (0, -1, 0)`, `A(s) = Rot(z, -sweep(s)) Rot(-x, precone - droop(s))`, where the
//! sweep (aft positive) and droop (down positive) are the local axis's azimuth and elevation
//! angles, piecewise linear in the arc length `s` with jumps at kinks. The section frame is
//! `S0(s) = A(s) Rot(-y, twist(s))` (nose up positive): section axes `x` chordwise to the
//! leading edge, `y` inboard along the axis, `z` normal. The rod's line is the elastic axis,
//! `e_ea(s)` ahead of the pitch axis along the chord; the centre of mass is `e_cg(s)` ahead of it.
//!
//! Deformation: nodal displacements `u` of the elastic axis and rotation vectors `theta`,
//! interpolated with the shape functions, the sections turned by `R = exp([theta]x) S0`. Strains
//! (material): `Gamma = R^T (r0' + u') - S0^T r0'` and `kappa = S0^T T(theta)^T theta'`
//! (`T` the tangent of the exponential map; `rotation.rs`). Strain energy per length
//! `1/2 Gamma^T diag(GA, EA, GA) Gamma + 1/2 kappa^T diag(EI_flap, GJ, EI_lag) kappa`.
//!
//! Kinetic energy per length, in the inertial frame: `1/2 m |x' + Omega z x x|^2 +
//! 1/2 w^T (R J R^T) w` with `x` the centre of mass, `w = Omega z + w_rel`, and `J =
//! diag(i_flap, i_flap + i_lag, i_lag)` the section's mass moments about its centre of mass
//! (about the chord, the axis, the normal). Its parts quadratic, linear and free of the rates
//! give `M`, the gyroscopic `G`, and the centrifugal potential `-T0`; `K` is the Hessian of
//! the strain energy minus `T0` at the equilibrium.
//!
//! **Modelling choices.** Shear and extension are resisted by `GA = EA = stiff` times the
//! bending stiffness over the length squared unless the blade gives `EA`: the chains are
//! inextensible Euler–Bernoulli beams, and the ratio `stiff = 1e7` changes the first six
//! frequencies by less than `3e-5` (the shear correction `(kL)^2/(2 stiff)` of the sixth
//! flap mode; a larger ratio loses as much to rounding; tested). Bending rotary inertia is the section's `i_flap`
//! and `i_lag` (the Rayleigh correction; the chains have the same section inertias); where a
//! blade gives none, a tiny `i_flap` keeps the mass matrix invertible (its effect is below
//! `1e-6`). The trapeze effect and the propeller moment come out of the section inertia in the
//! centrifugal field. The section's polar inertia is about its centre of mass, which is
//! offset from the elastic axis (the parallel-axis term comes from the offset).
//!
//! **Discretisation.** `order`-th order Lagrange elements (equally spaced nodes); the strain
//! energy with `order` Gauss points (uniform reduced integration, free of shear locking), the
//! inertia with `order + 2`; element boundaries at every kink. Frequencies converge at order
//! `2 order` (measured in the tests).
//!
//! **Root.** Clamped, or a sequence of hinges (`lag`, `flap`, `pitch` about the local axes of
//! the unswept, untwisted axis frame at their stations, with springs), each carrying everything
//! outboard; the part of the blade inboard of the last hinge is a rigid cuff and the elastic rod
//! is clamped to it there.

mod eigen;
mod fem;
mod geometry;
mod rotation;

pub use fem::{Analysis, Mode};
pub use geometry::Geometry;

/// One row of a blade's property table (SI units, angles in rad); linear between rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Arc length along the pitch axis from the blade root (m).
    pub s: f64,
    /// Mass per length (kg/m).
    pub mass: f64,
    /// Bending stiffness about the chordwise principal axis (flapwise, N m^2).
    pub ei_flap: f64,
    /// Bending stiffness about the normal principal axis (lagwise, N m^2).
    pub ei_lag: f64,
    /// Torsional stiffness (N m^2).
    pub gj: f64,
    /// Axial stiffness (N), `None`: nearly inextensible.
    pub ea: Option<f64>,
    /// Section mass moment about the chordwise axis through the centre of mass (kg m).
    pub i_flap: f64,
    /// Section mass moment about the normal axis through the centre of mass (kg m).
    pub i_lag: f64,
    /// Section orientation about the axis, nose up positive (rad).
    pub twist: f64,
    /// Centre of mass ahead of the pitch axis along the chord (m).
    pub cg: f64,
    /// Elastic axis ahead of the pitch axis along the chord (m).
    pub elastic_axis: f64,
    /// Local sweep angle of the axis, aft positive (rad).
    pub sweep: f64,
    /// Local droop angle of the axis, down positive (rad).
    pub droop: f64,
}

impl Station {
    /// A uniform-looking row: the given mass and stiffnesses, nothing else.
    pub fn plain(s: f64, mass: f64, ei_flap: f64, ei_lag: f64, gj: f64) -> Station {
        Station { s, mass, ei_flap, ei_lag, gj, ea: None, i_flap: 0.0, i_lag: 0.0, twist: 0.0, cg: 0.0, elastic_axis: 0.0, sweep: 0.0, droop: 0.0 }
    }
}

/// A kink of the axis: the sweep and droop angles jump by these amounts at `at`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kink {
    /// Station (m).
    pub at: f64,
    /// Jump of the sweep angle (rad, aft positive).
    pub sweep: f64,
    /// Jump of the droop angle (rad, down positive).
    pub droop: f64,
}

/// The axis of a root hinge, in the unswept, untwisted axis frame at its station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HingeAxis {
    /// About the normal `+z` (lead positive).
    Lag,
    /// About `-x` (flap up positive).
    Flap,
    /// About the axis `-y` (nose up positive).
    Pitch,
}

/// A root hinge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hinge {
    /// Axis.
    pub axis: HingeAxis,
    /// Station on the pitch axis (m).
    pub at: f64,
    /// Torsional spring (N m/rad).
    pub spring: f64,
}

/// A blade for the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Blade {
    /// Length of the pitch axis from the root to the tip (m).
    pub length: f64,
    /// Rotor axis to the blade root (m).
    pub hub_radius: f64,
    /// Precone (rad, up positive).
    pub precone: f64,
    /// Rotor speed (rad/s).
    pub rotor_speed: f64,
    /// Property table, sorted, from `s = 0` to `s = length` (at least two rows).
    pub stations: Vec<Station>,
    /// Kinks of the axis.
    pub kinks: Vec<Kink>,
    /// Root hinges, root to tip; none: clamped.
    pub hinges: Vec<Hinge>,
    /// Shear and extension stiffness (where `ea` is not given) as a multiple of `EI/L^2`.
    pub stiff: f64,
}

/// A dead load at the tip (static checks): force and a moment (the moment's work is
/// `M . theta`, exact for rotations about a fixed axis).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TipLoad {
    /// Force (N), rotating frame.
    pub force: [f64; 3],
    /// Moment (N m), rotating frame.
    pub moment: [f64; 3],
}

/// The finite-element mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mesh {
    /// Number of elements of the elastic part (at least one per piece between kinks).
    pub elements: usize,
    /// Lagrange order, 1 to 3.
    pub order: usize,
}

/// Why the reference failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RefError {
    /// The blade's data are unusable.
    #[error("blade: {0}")]
    Blade(String),
    /// Newton's method found no equilibrium.
    #[error("no equilibrium: {0}")]
    Equilibrium(String),
    /// The eigenproblem failed.
    #[error("eigenproblem: {0}")]
    Eigen(String),
}

/// Equilibrium, linearisation and modes of a blade.
pub fn analyse(blade: &Blade, mesh: Mesh) -> Result<Analysis, RefError> {
    fem::analyse(blade, mesh, TipLoad::default())
}

/// The static equilibrium under a tip load (and the rotation, if any): the tip's displacement
/// and rotation vector, and the tangent compliance of the tip at that state.
pub fn static_tip(blade: &Blade, mesh: Mesh, load: TipLoad) -> Result<fem::TipState, RefError> {
    fem::static_tip(blade, mesh, load)
}
