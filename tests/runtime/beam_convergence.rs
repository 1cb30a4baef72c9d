//! The shipped chains `uniform_flap_4/8/16` (rigid segments from `blade chain`) against rotating-beam theory
//! (Wright et al. 1982): accuracy of the 16-segment chain over lambda = 0..12, second-order convergence from
//! below and Richardson extrapolation of the first three flapwise modes. See `docs/validation.md`, "Segment
//! chains against rotating-beam theory" (the six flap and lag modes of 16- and 32-segment chains against the
//! independent rod are in `validation/tests/validation.rs`).
//!
//! Measured (signed relative errors, per cent; `blade::beam::convergence`):
//!
//! ```text
//! mode lambda   N=4      N=8      N=16    e8/e16  (4 f16 - f8)/3
//!  1     0    -2.786   -0.711   -0.178    3.99    -0.001 %
//!  2     0    -8.823   -2.419   -0.618    3.91    -0.018 %
//!  3     0   -13.770   -3.920   -1.012    3.87    -0.043 %
//!  1    12    -2.949   -1.108   -0.319    3.47    -0.056 %
//!  2    12    -2.299   -1.131   -0.347    3.26    -0.086 %
//!  3    12    -4.115   -1.755   -0.549    3.20    -0.147 %
//! ```
//!
//! Every error is negative (a rigid segment with its exact inertia is stiff nowhere and heavy in the
//! right places: the chain's frequencies approach the beam's from below), and the ratios approach 4 from
//! below; at lambda = 12 the tension makes 8 segments pre-asymptotic (ratios 3.2 to 3.5), which the
//! 16/32 pair is not (`docs/validation.md`).

use blade::beam::{chain_frequencies, convergence, relative_error, Convergence, UNIFORM_CHAINS, WRIGHT_1982};

fn summary(lambda: f64) -> Vec<Convergence> {
    let rows = convergence(&blade_models::REGISTRY, &UNIFORM_CHAINS, lambda, 3).unwrap();
    assert_eq!(rows.len(), 3);
    for c in &rows {
        assert_eq!(c.segments, vec![4, 8, 16]);
        eprintln!(
            "lambda {:>2} mode {}: reference {:>7.4}, errors {:?} %, e_N/e_2N {:?}, orders {:?}, richardson {:.4} ({:+.3} %)",
            c.lambda,
            c.mode,
            c.reference,
            c.errors.iter().map(|e| format!("{:+.3}", 100.0 * e)).collect::<Vec<_>>(),
            c.ratios.iter().map(|r| format!("{r:.2}")).collect::<Vec<_>>(),
            c.orders.iter().map(|r| format!("{r:.2}")).collect::<Vec<_>>(),
            c.richardson,
            100.0 * c.richardson_error
        );
    }
    rows
}

#[test]
fn sixteen_segments_are_within_1_1_percent_below_the_beam_at_every_tabulated_lambda() {
    let mut worst = 0.0f64;
    for row in &WRIGHT_1982 {
        let chain = chain_frequencies(&blade_models::REGISTRY, "uniform_flap_16", row[0], 3).unwrap();
        assert_eq!(chain.segments, 16);
        assert!(chain.largest_damping_ratio < 1e-6, "undamped chain: {}", chain.largest_damping_ratio);
        for k in 0..3 {
            let e = relative_error(chain.frequencies[k], row[k + 1]);
            assert!(
                e < 0.0 && e.abs() < 0.011,
                "lambda = {}, mode {}: {} vs {} ({:+.3} %)",
                row[0],
                k + 1,
                chain.frequencies[k],
                row[k + 1],
                100.0 * e
            );
            worst = worst.max(e.abs());
        }
    }
    // The same through the library's summary (lambda = 0 only, to keep the test fast): the worst case is
    // mode 3 of the non-rotating blade (the tension makes the rotating chain's error smaller).
    let (w0, _, mode) = worst_error_at(0.0);
    assert_eq!(mode, 3);
    assert!((w0 - worst).abs() < 1e-15, "the worst case is mode 3 at lambda = 0: {w0} vs {worst}");
}

fn worst_error_at(lambda: f64) -> (f64, f64, usize) {
    let c = convergence(&blade_models::REGISTRY, &["uniform_flap_16"], lambda, 3).unwrap();
    c.iter().map(|c| (c.errors[0].abs(), c.lambda, c.mode)).fold((0.0, 0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

#[test]
fn errors_fall_by_about_four_per_doubling() {
    for lambda in [0.0, 12.0] {
        for c in summary(lambda) {
            let (r4_8, r8_16) = (c.ratios[0], c.ratios[1]);
            // Second order, approached from below: 4 at lambda = 0, 3.2 to 3.5 at 12 (pre-asymptotic at N = 8).
            assert!((3.0..=4.2).contains(&r8_16), "lambda = {lambda}, mode {}: e_8/e_16 = {r8_16}", c.mode);
            assert!((2.0..=4.2).contains(&r4_8), "lambda = {lambda}, mode {}: e_4/e_8 = {r4_8}", c.mode);
            assert!(r4_8 <= r8_16 + 1e-9, "lambda = {lambda}, mode {}: the ratio grows towards 4", c.mode);
        }
    }
}

#[test]
fn richardson_extrapolation_matches_the_reference() {
    for lambda in [0.0, 12.0] {
        for c in summary(lambda) {
            let tolerance = 2e-3;
            assert!(
                c.richardson_error.abs() < tolerance,
                "lambda = {lambda}, mode {}: (4 f_16 - f_8)/3 = {} vs {} ({:+.4} %)",
                c.mode,
                c.richardson,
                c.reference,
                100.0 * c.richardson_error
            );
            // The extrapolation always improves on the 16-segment chain.
            assert!(c.richardson_error.abs() < c.errors[2].abs(), "lambda = {lambda}, mode {}", c.mode);
        }
    }
}

#[test]
fn values_outside_the_table_are_refused() {
    assert!(convergence(&blade_models::REGISTRY, &UNIFORM_CHAINS, 0.5, 3).is_err());
    // Between table rows the chain still works (the sweep of `examples/beam_validation.rs`).
    let f = chain_frequencies(&blade_models::REGISTRY, "uniform_flap_16", 0.5, 3).unwrap().frequencies;
    assert!(f[0] > 3.5 && f[0] < 3.7 && f[1] < f[2]);
}
