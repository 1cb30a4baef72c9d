//! The discretiser behind `blade chain`: blade properties → a chain description.
//!
//! A *blade file* (TOML, SI units) gives the span-wise properties of a straight
//! blade; [`discretise`] turns them into a chain of rigid links joined by
//! hinges with torsional springs, and [`render`] writes that chain as a model
//! description with a `[chain]` table (`blade-models/models/*.toml`, schema in
//! `docs/model-description.md`), which `cargo xtask derive` then turns into
//! code.
//!
//! # Discretisation (Hencky's bar chain)
//!
//! The blade, of length `L` from the first hinge (which sits at the hub radius
//! `a`), is cut into `N` equal segments of length `D = L/N`; segment `i`
//! spans `[(i-1)D, iD]` (`r` measured from the first hinge). Each segment is a
//! rigid link hinged at its inboard end `x_i = (i-1)D`:
//!
//! * its mass `m_i = ∫ m(r) dr` over the segment, exact for the piecewise-linear
//!   table (trapezoid rule on every linear piece);
//! * the mass sits at the segment's centre of mass, `hinge_to_mass =
//!   ∫ m(r)(r - x_i) dr / m_i` (the mid-point `D/2` for a uniform blade), and
//!   `hinge_to_next = D`;
//! * the spring of an interior joint `j` (at `x_j`) is the flexibility of the
//!   beam between the two neighbouring segment mid-points `c_{j-1} = x_j - D/2`
//!   and `c_j = x_j + D/2`: `k_j = 1 / ∫ dr/EI(r)` over `[c_{j-1}, c_j]`, that is
//!   `D` divided by the harmonic mean of `EI` over the span (`EI/D` for a
//!   uniform blade);
//! * a clamped root is the same formula over the elastic length between the
//!   wall and the first mid-point, `[0, D/2]`: `k_1 = 2 EI(0)/D` for a uniform
//!   blade. A hinged (articulated) root has the given root spring instead
//!   (default 0).
//!
//! This is Hencky's bar chain: with the masses at the mid-points and springs
//! `EI/D` between them, the equations of the linearised chain are the central-
//! difference discretisation of the Euler–Bernoulli beam `(EI w'')'' + m ẅ = 0`,
//! the joint moment being `M = EI · (angle change)/D` — the moment-curvature
//! relation `M = EI w''` with `w''` replaced by the difference of the slopes
//! of two neighbouring links over their spacing `D`. The frequencies converge
//! at second order in `D`. The harmonic mean (rather than `EI` at the joint)
//! is used because, for the nearly constant bending moment over one spacing,
//! the angle change across it is `M ∫ dr/EI`: the span's pieces act as springs
//! in series, which is exact for a stepped or steeply tapered section, agrees
//! with `EI(x_j)` to second order for a smooth one, and is identical for a
//! uniform blade. The springs use the mid-points (spacing `D`), not the
//! centres of mass, so that they depend on the stiffness alone.
//!
//! Expected accuracy (linearised uniform cantilever, first three flap modes,
//! `omega sqrt(m L^4/EI)` against Wright et al. 1982, non-rotating `lambda = 0`
//! and rotating `lambda = Omega sqrt(m L^4/EI) = 12`):
//!
//! | N | lambda = 0 | lambda = 12 |
//! | --- | --- | --- |
//! | 4 | −1.66 / −0.63 / +14.8 % | −2.85 / +6.11 / +29.4 % |
//! | 8 | −0.41 / −0.34 / +1.30 % | −1.07 / +0.85 / +3.69 % |
//! | 16 | −0.10 / −0.09 / +0.25 % | −0.31 / +0.15 / +0.74 % |
//! | 32 | −0.025 / −0.024 / +0.060 % | −0.081 / +0.033 / +0.174 % |
//!
//! The errors fall by 4 per doubling of `N`.
//!
//! # Hinge patterns
//!
//! `flap` (one flap hinge per joint, coordinates `beta_1..beta_N`), `lag`
//! (`zeta_1..zeta_N`), `lag-flap` (at joint `j` a lag hinge `zeta_j` then a
//! coincident flap hinge `beta_j`; the lag link is massless and of zero
//! length) or `lag-flap-pitch` (then also a coincident pitch hinge `theta_j`,
//! which carries the segment). Angles are relative (each to the previous link).
//!
//! With pitch hinges each segment also has rotational inertia: a thin flat
//! section, its chordwise mass distribution lumped at the segment's centre,
//! `[I_x, I_y, I_z] = [0, I_p, I_p]` in the link frame with `I_p = ∫ i_p dr`
//! over the segment (`i_p` the pitch inertia per length, kg m), so that the
//! torsion of the chain is the central-difference discretisation of
//! `(GJ theta')' = i_p (theta'' + Omega^2 theta)` (the propeller moment), with
//! joint springs `GJ/D` as for bending. Lumping the spanwise distribution keeps
//! the bending equations those of the point-mass chain.
//!
//! # Uniform and tabulated blades
//!
//! For a uniform blade the description keeps the blade properties as
//! parameters (`L`, `a`, `m`, `EI_flap`, `EI_lag`, `Omega`, `g`, `c_joint`,
//! and `k_root` for a hinged root), so `--set` changes them; link values are
//! exact expressions such as `m*L/16` and `32*EI_flap/L`. For a tabulated
//! blade (`[[span]]` rows) every link value is a parameter of its own
//! (`m_<coordinate>`, `r_<coordinate>`, `k_<coordinate>`) whose default is
//! the computed value in the shortest round-trip representation (literals
//! would be multiplied out by the exact derivation into rationals beyond 128
//! bits), with `hinge_to_next = "L/N"`; `L`, `a`, `Omega`, `g`, `c_joint`
//! (`k_root`) are parameters too.
//!
//! # Blade files
//!
//! ```toml
//! name = "my_blade"            # optional: the model name (default: the output file's name)
//! summary = "..."              # optional
//! length = 7.0                 # m (default with a table: its last `r`)
//! hub_radius = 0.4             # m, default 0
//! mass_per_length = 10.0       # kg/m, or a column of the table
//! flap_stiffness = 2.0e5       # N m^2, or a column of the table (needed with flap hinges)
//! lag_stiffness = 4.0e6        # N m^2, or a column of the table (needed with lag hinges)
//! torsional_stiffness = 1.0e5  # N m^2, or a column of the table (needed with pitch hinges)
//! pitch_inertia = 0.05         # kg m (polar inertia per length), or a column (pitch hinges)
//! rotor_speed = "300 rpm"      # rad/s (numbers, or text with a unit)
//! gravity = 9.81               # m/s^2, default 0
//! joint_damping = 0.0          # N m s/rad, default 0
//! segments = 16                # >= 1
//! hinges = "flap"              # "flap" (default), "lag", "lag-flap" or "lag-flap-pitch"
//! root = "clamped"             # "clamped" (default) or "hinged"
//! root_spring = 0.0            # N m/rad, hinged root only, default 0
//!
//! [[span]]                     # optional table, r from the root (0 .. L), sorted,
//! r = 0.0                      # linear interpolation between rows
//! mass_per_length = 12.0
//! flap_stiffness = 3.0e5
//! ```

mod file;
mod hencky;
mod piecewise;
mod properties;
mod render;
#[cfg(test)]
mod tests;

pub use blade_schema::limits::MAX_SEGMENTS;
pub use blade_schema::Hinge;
pub use file::{parse_blade_file, unit_of, BladeFile, BladeFileError};
pub use hencky::{discretise, DiscreteLink, DiscreteParameter, Discretisation, ValueText};
pub use properties::{check_model_name, validate, BladeInputs, BladeProperties, Distribution, HingePattern, PropertyError, Root, Station};
pub use render::{description, render, Origin};
