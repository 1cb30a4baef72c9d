//! The unit blade at 16 and 32 segments, extrapolated, against the reference rod.
use blade_validation::*;
fn main() {
    let base = "length = 1.0\nmass_per_length = 1.0\nflap_stiffness = 1.0\nlag_stiffness = 1.0\ntorsional_stiffness = 0.25\npitch_inertia = 0.001\nsegments = 16\nhinges = \"lag-flap-pitch\"\n";
    for lambda in [0.0, 12.0] {
        let p = blade(&format!("{base}rotor_speed = {lambda}\n"), "probe");
        let t = std::time::Instant::now();
        let f16 = chain_frequencies(&with_mesh(&p, 16, 1));
        let t16 = t.elapsed();
        let f32 = chain_frequencies(&with_mesh(&p, 16, 2));
        let r = richardson(&f16, &f32);
        let t = std::time::Instant::now();
        let fr = reference_frequencies(&p, 24);
        let tr = t.elapsed();
        println!("lambda {lambda}: chain16 {t16:?} ref {tr:?}");
        for k in 0..8 {
            println!("  {k}: 16 {:.6} 32 {:.6} R {:.6} ref {:.6}  err16 {:+.4}% err32 {:+.4}% errR {:+.5}%", f16[k], f32[k], r[k], fr[k], 100.0 * rel(f16[k], fr[k]), 100.0 * rel(f32[k], fr[k]), 100.0 * rel(r[k], fr[k]));
        }
    }
}
