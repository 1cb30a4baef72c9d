//! The Floquet analysis at one rotor speed with the rotor's `Nb`-fold symmetry (one pitch `T/Nb`
//! and the blade permutation) against the whole period (issue: a whole rotor of elastic blades;
//! docs/performance.md, "Floquet with the blade symmetry"): Hammond's four-bladed rotor about its
//! equilibrium, the three-bladed air-resonance rotor with Pitt–Peters inflow, and the four-bladed
//! articulated rotor about its forward-flight orbit at `mu = 0.3` (reverse flow inboard).
//!
//! Run with `cargo bench -p blade --bench floquet`.

// `criterion_group!` defines an undocumented `pub fn`.
#![allow(missing_docs)]

use std::hint::black_box;

use blade::hold::Held;
use blade::stability::floquet::Symmetry;
use blade::stability::{floquet, FloquetOptions, Periodic};
use blade_core::Model;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench_floquet(c: &mut Criterion) {
    let mut g = c.benchmark_group("floquet");
    g.sample_size(10);
    let hammond = blade_models::find("ground_resonance_hammond").expect("shipped");
    let air = blade_models::find("air_resonance_hingeless").expect("shipped");
    let mut inflow = blade_models::find("articulated_rotor_inflow").expect("shipped");
    for (p, v) in [("mu", 0.3), ("theta_0", 0.12), ("theta_1s", -0.05)] {
        inflow.set_param(p, v).expect("parameter");
    }
    let inflow = Held::new(inflow, &["x_h", "y_h", "z_h", "phi_h", "theta_h", "psi_h"].map(String::from)).expect("hub");
    let cases: [(&str, &dyn Model); 3] = [("ground_resonance_hammond", hammond.as_ref()), ("air_resonance_hingeless", air.as_ref()), ("articulated_rotor_inflow_mu_0.3", &inflow)];
    for (name, m) in cases {
        let omega = m.param(m.info().rotor_speed().expect("a rotor").name).expect("speed");
        let p = Periodic::new(m, omega, &Default::default()).expect("steady state");
        for (label, symmetry) in [("symmetric", Symmetry::Auto), ("whole_period", Symmetry::Off)] {
            let options = FloquetOptions { symmetry, ..FloquetOptions::default() };
            g.bench_function(format!("{name}/{label}"), |b| b.iter(|| black_box(floquet(&p, &options).expect("floquet"))));
        }
    }
    g.finish();
}

criterion_group!(benches, bench_floquet);
criterion_main!(benches);
