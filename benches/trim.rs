//! Trim and hub loads of the four-bladed rigid rotor `articulated_rotor_aero` on its held hub
//! (issue: aeromechanics of a whole rotor; docs/performance.md, "Trim and hub loads"): the
//! wind-tunnel trim in forward flight (collective and both cyclics for a thrust coefficient and a
//! tip-path plane perpendicular to the shaft, momentum inflow, and with the Pitt–Peters inflow states of
//! `articulated_rotor_inflow`) against the 0.5 s target, and the
//! hub loads of the trimmed orbit against the 50 ms target. The forward-flight trims run at
//! `mu = 0.2` and above the onset of reverse flow on the inboard sections.
//!
//! Run with `cargo bench --bench trim`.

// `criterion_group!` defines an undocumented `pub fn`.
#![allow(missing_docs)]

use std::hint::black_box;

use blade::hold::Held;
use blade::stability::inflow::Inflow;
use blade::stability::loads::{hub_loads, LoadOptions};
use blade::stability::orbit::{periodic_orbit_from, ShootingOptions};
use blade::stability::trim::{trim, Target, TrimOptions};
use blade::stability::Steady;
use blade_core::Model;
use criterion::{criterion_group, criterion_main, Criterion};

const HUB: [&str; 6] = ["x_h", "y_h", "z_h", "phi_h", "theta_h", "psi_h"];

fn rotor(mu: f64) -> Held {
    rotor_of("articulated_rotor_aero", mu)
}

fn rotor_of(name: &str, mu: f64) -> Held {
    let mut m = blade_models::find(name).expect("shipped");
    m.set_param("mu", mu).expect("parameter");
    Held::new(m, &HUB.map(String::from)).expect("hub coordinates")
}

fn bench_trim(c: &mut Criterion) {
    let mut g = c.benchmark_group("trim");
    g.sample_size(10);
    let controls: Vec<usize> = ["theta_0", "theta_1c", "theta_1s"].iter().map(|n| rotor(0.0).info().parameter_index(n).expect("control")).collect();
    let wind_tunnel = [Target::ThrustCoefficient(0.006), Target::Flapping { coordinate: "beta".into(), cos: 0.0, sin: 0.0 }];
    for mu in [0.2, 0.3] {
        g.bench_function(format!("articulated_rotor_aero/wind_tunnel_mu_{mu}_momentum"), |b| {
            b.iter(|| {
                let mut m = rotor(mu);
                black_box(trim(&mut m, &controls, &wind_tunnel, Inflow::Momentum, &TrimOptions::default()).expect("trims"))
            })
        });
    }
    // The target's own case: the same trim with the Pitt–Peters inflow states.
    let pp_controls: Vec<usize> = ["theta_0", "theta_1c", "theta_1s"].iter().map(|n| rotor_of("articulated_rotor_inflow", 0.0).info().parameter_index(n).expect("control")).collect();
    // Above mu = 0.2 the inboard sections meet reverse flow: the integrations end their steps at
    // the sections' switching functions.
    for mu in [0.2, 0.3, 0.4] {
        g.bench_function(format!("articulated_rotor_inflow/wind_tunnel_mu_{mu}_pitt_peters"), |b| {
            b.iter(|| {
                let mut m = rotor_of("articulated_rotor_inflow", mu);
                black_box(trim(&mut m, &pp_controls, &wind_tunnel, Inflow::AsSet, &TrimOptions::default()).expect("trims"))
            })
        });
    }
    g.bench_function("articulated_rotor_aero/hover_momentum", |b| {
        b.iter(|| {
            let mut m = rotor(0.0);
            black_box(trim(&mut m, &controls[..1], &[Target::ThrustCoefficient(0.006)], Inflow::Momentum, &TrimOptions::default()).expect("trims"))
        })
    });
    // The loads of the trimmed orbit: the orbit found once, then sampled and its reactions taken.
    let mut m = rotor(0.2);
    let t = trim(&mut m, &controls, &wind_tunnel, Inflow::Momentum, &TrimOptions::default()).expect("trims");
    let shooting = ShootingOptions::default();
    let orbit = periodic_orbit_from(&m, t.omega, t.initial_state.clone(), &shooting).expect("the trimmed orbit");
    let steady = Steady::Orbit(orbit);
    g.bench_function("articulated_rotor_aero/hub_loads_of_trimmed_orbit", |b| b.iter(|| black_box(hub_loads(&m, &steady, t.omega, &LoadOptions::default(), &shooting).expect("loads"))));
    g.finish();
}

criterion_group!(benches, bench_trim);
criterion_main!(benches);
