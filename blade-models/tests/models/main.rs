//! Independent checks of every generated model, as one test binary: the
//! accelerations against the plain functions, the chains against explicit
//! models and the chain convention, the positions written by hand with
//! Lagrange's equations by automatic differentiation, the trees of rigid
//! bodies with rotation matrices written by hand, and physical properties.

mod acceleration;
mod chain_check;
mod interpreted;
mod paper_blade;
mod independent_check;
mod proptest_physics;
mod tree_check;
