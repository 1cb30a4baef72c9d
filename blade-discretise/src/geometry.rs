//! The blade's undeformed geometry (`docs/model-description.md`, "Blade files"): the pitch
//! axis, the section frames and the offset axes along the arc length `s`.
//!
//! In the frame turning with the hub (`z` up the rotor axis, the blade along `-y`, leading
//! edge towards `+x`): the pitch axis leaves the root at `(0, -a, 0)` in the direction
//! `A(s) (0, -1, 0)` with `A(s) = Rot(z, -sweep(s)) Rot(-x, precone - droop(s))`, the sweep and
//! droop being the local axis's azimuth (aft positive) and elevation (down positive), the
//! table's values plus the kinks' jumps inboard of `s`. The section frame is
//! `S(s) = A(s) Rot(-y, twist(s))`: its `x` the chord (to the leading edge), `y` inboard along
//! the axis, `z` the section normal. The elastic axis, the centre of mass and the aerodynamic
//! centre are `e_ea`, `e_cg`, `e_ac` ahead of the pitch axis along the chord.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use crate::properties::{BladeProperties, Field};

/// Gauss-Legendre nodes and weights on `[-1, 1]` (Golub-Welsch is overkill: Newton on the
/// Legendre polynomial).
pub(crate) fn gauss(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            let (mut p_prev, mut p) = (1.0, x);
            for k in 2..=n {
                let next = ((2 * k - 1) as f64 * x * p - (k - 1) as f64 * p_prev) / k as f64;
                p_prev = p;
                p = next;
            }
            derivative = n as f64 * (x * p - p_prev) / (x * x - 1.0);
            let step = p / derivative;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * derivative * derivative)));
    }
    out
}

/// `f` integrated over `[a, b]` with `n` Gauss points (`zero` the sum's start).
pub(crate) fn integrate<T: std::ops::AddAssign + std::ops::Mul<f64, Output = T>>(a: f64, b: f64, n: usize, zero: T, f: impl Fn(f64) -> T) -> T {
    let mut sum = zero;
    for (x, w) in gauss(n) {
        sum += f(a + (b - a) * (x + 1.0) / 2.0) * (w * (b - a) / 2.0);
    }
    sum
}

fn rot(axis: [f64; 3], angle: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle).matrix()
}

/// The geometry of a blade.
#[derive(Debug, Clone)]
pub struct Geometry<'a> {
    p: &'a BladeProperties,
    /// `(s, pitch-axis point)` at the breakpoints.
    marks: Vec<(f64, Vector3<f64>)>,
}

impl<'a> Geometry<'a> {
    /// The geometry of `p`.
    pub fn new(p: &'a BladeProperties) -> Geometry<'a> {
        let mut g = Geometry { p, marks: Vec::new() };
        let mut s: Vec<f64> = g.breakpoints();
        s.insert(0, 0.0);
        s.push(p.length);
        s.sort_by(f64::total_cmp);
        s.dedup();
        let mut at = Vector3::new(0.0, -p.hub_radius, 0.0);
        g.marks.push((0.0, at));
        for w in s.windows(2) {
            at += g.chord_of(w[0], w[1]);
            g.marks.push((w[1], at));
        }
        g
    }

    /// Where the properties or the axis change slope or jump: table rows and kinks inside the
    /// blade.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut s = self.p.sections.breakpoints();
        s.extend(self.p.kinks.iter().map(|k| k.at));
        s.retain(|&x| x > 0.0 && x < self.p.length);
        s.sort_by(f64::total_cmp);
        s.dedup();
        s
    }

    fn chord_of(&self, a: f64, b: f64) -> Vector3<f64> {
        integrate(a, b, 12, Vector3::zeros(), |s| self.direction(s))
    }

    /// Sweep and droop at `s` (kinks count from their station outward).
    pub fn angles(&self, s: f64) -> (f64, f64) {
        let mut sweep = self.p.at(Field::Sweep, s);
        let mut droop = self.p.at(Field::Droop, s);
        for k in &self.p.kinks {
            if k.at <= s {
                sweep += k.sweep;
                droop += k.droop;
            }
        }
        (sweep, droop)
    }

    /// The untwisted axis frame `A(s)`.
    pub fn axis_frame(&self, s: f64) -> Matrix3<f64> {
        let (sweep, droop) = self.angles(s);
        rot([0.0, 0.0, 1.0], -sweep) * rot([-1.0, 0.0, 0.0], self.p.precone - droop)
    }

    /// The section frame `S(s)`.
    pub fn section_frame(&self, s: f64) -> Matrix3<f64> {
        self.axis_frame(s) * rot([0.0, -1.0, 0.0], self.p.at(Field::Twist, s))
    }

    /// The pitch axis's direction at `s`.
    pub fn direction(&self, s: f64) -> Vector3<f64> {
        -self.axis_frame(s).column(1).into_owned()
    }

    /// The pitch axis's point at `s`.
    pub fn pitch_axis(&self, s: f64) -> Vector3<f64> {
        let k = self.marks.partition_point(|m| m.0 <= s).max(1) - 1;
        let (s0, p0) = self.marks[k];
        if s == s0 { p0 } else { p0 + self.chord_of(s0, s) }
    }

    /// The point `offset` ahead of the pitch axis along the chord at `s`.
    pub fn along_chord(&self, s: f64, offset: f64) -> Vector3<f64> {
        self.pitch_axis(s) + self.section_frame(s).column(0) * offset
    }

    /// The elastic axis's point at `s`.
    pub fn elastic_axis(&self, s: f64) -> Vector3<f64> {
        self.along_chord(s, self.p.at(Field::ElasticAxis, s))
    }

    /// The section's centre of mass at `s`.
    pub fn centre_of_mass(&self, s: f64) -> Vector3<f64> {
        self.along_chord(s, self.p.at(Field::CgOffset, s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_rules() {
        for n in 1..12 {
            let exact = 1.0 / (2 * n) as f64;
            let v = integrate(0.0, 1.0, n, 0.0, |x| x.powi(2 * n as i32 - 1));
            assert!((v - exact).abs() < 1e-14, "{n}");
        }
    }
}
