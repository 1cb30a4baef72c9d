//! The discretiser behind `blade chain`: a blade's property table → a model description.
//!
//! A *blade file* (TOML, SI units or values with units; `docs/model-description.md`, "Blade
//! files") gives the span-wise properties of a real blade — mass, principal bending
//! stiffnesses, torsional and axial stiffness, section inertias, pretwist, the chordwise
//! offsets of the centre of mass, the elastic axis and the aerodynamic centre, chord and
//! aerofoil data — its geometry (sweep and droop as distributions or kinks, precone), its root
//! (clamped, or hinges with stations, springs and dampers), concentrated masses, and optionally
//! a rotor of such blades on a moving hub. [`discretise`] turns it into rigid segments joined by
//! hinge groups, and [`render`] writes them as a tree of `[[bodies]]`, `[[joints]]` and
//! `[[potentials]]` (or a `[rotor]` with that blade as its template), which `cargo xtask derive`
//! turns into code and `blade-interp` evaluates without deriving.
//!
//! # The discretisation
//!
//! **Geometry** (`geometry.rs`): the pitch axis from the root at `(0, -a, 0)` along
//! `A(s)(0, -1, 0)`, `A(s) = Rot(z, -sweep(s)) Rot(-x, precone - droop(s))`; section frames
//! `S(s) = A(s) Rot(-y, twist(s))` (chord `x` to the leading edge, `y` inboard, `z` normal); the
//! elastic axis, the centre of mass and the aerodynamic centre along the chord from it.
//!
//! **Mesh** (`segments.rs`): joints at stations `x_0 < x_1 < ... < x_N = L` from the first hinge
//! (or the root) to the tip, the blade cut into pieces at every hinge and kink, each piece with
//! a share of the `N` segments by its length (at least one), equal within the piece; with
//! `refine = k` every segment is split in `k` (the finer model of a Richardson pair is the
//! exact refinement of the coarser one).
//!
//! **Segments** are rigid bodies: segment `j` is the blade between `x_j` and `x_{j+1}`, with the
//! exact mass, centre of mass and inertia tensor of that piece (distributed mass at the centre
//! of mass line, section inertias `diag(i_flap, i_flap + i_lag, i_lag)` turned by the twist,
//! the spanwise distribution's own inertia, concentrated masses), by Gauss quadrature between
//! the table's rows, in its frame: the section frame at `x_j` on the elastic axis (the untwisted
//! axis frame on the pitch axis where a hinge of the blade file sits).
//!
//! **Hinge groups** at every `x_j`: a lag, a flap and a pitch hinge (as the `hinges` pattern
//! says, plus any hinge of the blade file there) about the named axes of the group's frame,
//! and an axial slide with `lag-flap-pitch-axial`. The group carries the compliance of the blade
//! around it, `C = int Q diag(1/EI_flap, 1/GJ, 1/EI_lag) Q^T ds` over `[c_{j-1}, c_j]` (the
//! neighbouring segments' mid-points; from `x_0` at the first joint; a span stops at a hinge or
//! a kink, whose inboard part goes to the joint inboard), `Q = S(x_j)^T S(s)` the section's
//! orientation in the group frame, so that the twist couples flap and lag and a kink couples
//! bending and torsion. Its stiffness is `K = C^-1` condensed onto the group's rotations (a
//! rotation the pattern does not have is rigid: `K = (C_SS - C_SN C_NN^+ C_NS)^-1`), a hinge's
//! spring in series (`C += 1/k`), a free hinge without stiffness. Three elastic rotations store
//! the energy of the **rotation vector**, `V = 1/2 phi^T K phi` with `phi = q + 1/2
//! sum_{i<j} q_i q_j a_i x a_j` (the discrete geometrically exact rod): with hinge angles in
//! place of `phi` the prestress of a swept or offset blade would add an error of first order.
//! A diagonal stiffness is written as joint springs, a coupled one as a `[[potentials]]` entry.
//!
//! **Convergence.** The chain is the rigid-segment discretisation of an inextensible
//! Euler-Bernoulli (Rayleigh, with the section inertias) rod: its frequencies converge at
//! second order in the segment length, the error nearly pure `D^2` (the segments' exact inertia
//! keeps the fourth-order term small), so that the Richardson extrapolation of `N` and `2N`
//! segments, `(4 f_2N - f_N)/3`, is accurate to `1e-4` relative for the first six modes of the
//! uniform blade at 16 and 32 segments (`docs/validation.md`).
//!
//! **Values.** For a plain uniform blade (straight, untwisted, no offsets, clamped) the values are
//! expressions of the blade's parameters (`L`, `m`, `EI_flap`, ...) so that `--set` changes
//! them; otherwise every number is a parameter of its own with the computed default (decimal
//! literals multiplied out by the exact derivation would exceed 128-bit rationals). The rotor
//! speed `Omega`, gravity `g`, the joint damper `c_joint`, the collective `theta_0` and any sweep
//! written as a parameter stay parameters.

mod csv;
mod file;
mod geometry;
mod properties;
mod render;
mod segments;
#[cfg(test)]
mod tests;

pub use blade_schema::limits::MAX_SEGMENTS;
pub use blade_schema::Hinge;
pub use file::{parse_blade_file, unit_of, BladeFile, BladeFileError};
pub use geometry::Geometry;
pub use properties::{check_model_name, validate, BladeInputs, BladeProperties, Distribution, Field, HingePattern, Kink, PointMass, PropertyError, Root, RootHinge, RotorInputs, Sections, Station, FIELDS};
pub use render::{description, render, Origin};
pub use segments::{discretise, stations, Discretisation, Dof, Group, GroupDof, Holding, Segment};
