//! Trees of rigid bodies: one `Model::acceleration` (M, F and the Cholesky
//! solve) and its parts, for the recursive models of growing size, against the
//! 30 us targets for 60 and 90 coordinates (issues: rigid-body trees, real blades;
//! docs/performance.md).
//!
//! Run with `cargo bench --bench trees`.

// `criterion_group!` defines an undocumented `pub fn`.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};

fn bench_trees(c: &mut Criterion) {
    let mut g = c.benchmark_group("trees");
    for name in ["articulated_blade", "uniform_flap_16", "uniform_lag_flap_16", "uniform_lfp_20", "representative_lfp_30"] {
        let model = blade_models::find(name).expect("model exists");
        let n = model.info().dof();
        let q: Vec<f64> = (0..n).map(|i| 0.01 * ((i % 7) as f64 - 3.0)).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.1 * ((i % 5) as f64 - 2.0)).collect();
        let qext = vec![0.0; n];
        let mut qdd = vec![0.0; n];
        g.bench_function(format!("{name}/acceleration"), |b| {
            b.iter(|| {
                model.acceleration(black_box(1.0), black_box(&q), black_box(&qd), black_box(&qext), &mut qdd).unwrap();
                black_box(&qdd);
            })
        });
        let mut m = vec![0.0; n * n];
        g.bench_function(format!("{name}/mass_matrix"), |b| {
            b.iter(|| {
                model.mass_matrix(black_box(1.0), black_box(&q), &mut m);
                black_box(&m);
            })
        });
        let mut f = vec![0.0; n];
        g.bench_function(format!("{name}/forces"), |b| {
            b.iter(|| {
                model.forces(black_box(1.0), black_box(&q), black_box(&qd), &mut f);
                black_box(&f);
            })
        });
        let mut j = vec![0.0; n * n];
        g.bench_function(format!("{name}/forces_jacobian_q"), |b| {
            b.iter(|| {
                model.forces_jacobian_q(black_box(1.0), black_box(&q), black_box(&qd), &mut j);
                black_box(&j);
            })
        });
    }
    // The parts of one acceleration of the 60-coordinate blade: the generated step
    // (M and F with the constants kept) and the dense solve.
    {
        use blade_models::uniform_lfp_20 as lfp;
        use nalgebra::SVector;
        let constants = lfp::Constants::new(&lfp::Params::default());
        let q = SVector::<f64, 60>::from_fn(|i, _| 0.01 * ((i % 7) as f64 - 3.0));
        let qd = SVector::<f64, 60>::from_fn(|i, _| 0.1 * ((i % 5) as f64 - 2.0));
        g.bench_function("uniform_lfp_20/mass_matrix_and_forces_with", |b| b.iter(|| black_box(lfp::mass_matrix_and_forces_with(black_box(&constants), 1.0, black_box(&q), black_box(&qd)))));
        let (m, f) = lfp::mass_matrix_and_forces_with(&constants, 1.0, &q, &qd);
        g.bench_function("uniform_lfp_20/solve_spd", |b| b.iter(|| black_box(blade_core::solve_spd(black_box(m), black_box(f)))));
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench_trees
}
criterion_main!(benches);
