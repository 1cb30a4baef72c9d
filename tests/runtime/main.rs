//! Integration tests of the runtime library, as one test binary (one link on
//! 2 cores instead of one per file): integrators against closed forms, spectra
//! of synthetic signals, modal analysis, output files, case-file properties and
//! the beam convergence of the uniform chains, and the rigid-body tree models.

mod air_resonance;
mod beam_convergence;
mod code_map;
mod fixed_hub;
mod floquet_symmetry;
mod forward_flight;
mod inflow;
mod loads;
mod modal;
mod naming;
mod ode_closed_forms;
mod output_files;
mod proptest_cases;
mod spectrum_synthetic;
mod stability;
mod state_space;
mod trees;
mod trim;
