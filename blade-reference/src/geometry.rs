//! The blade's reference geometry and section properties along the arc length `s`.

use num_dual::{Dual64, DualNum};

use crate::{Blade, RefError, Station};

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

/// Gauss-Legendre nodes and weights on `[-1, 1]`.
pub fn gauss(n: usize) -> Vec<(f64, f64)> {
    // Newton on the Legendre polynomial from Chebyshev guesses.
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let p = if n == 0 { 1.0 } else if n == 1 { x } else { p1 };
                let pm = if n == 1 { 1.0 } else { p0 };
                dp = n as f64 * (x * p - pm) / (x * x - 1.0);
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

fn rot<S: DualNum<f64> + Copy>(axis: [f64; 3], p: S) -> [[S; 3]; 3] {
    let (s, c) = p.sin_cos();
    let k = [[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]];
    std::array::from_fn(|i| std::array::from_fn(|j| if i == j { c } else { S::from(0.0) } + s * k[i][j] + (S::from(1.0) - c) * axis[i] * axis[j]))
}

fn mul<S: DualNum<f64> + Copy>(a: &[[S; 3]; 3], b: &[[S; 3]; 3]) -> [[S; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

/// The section properties at one station.
#[derive(Debug, Clone, Copy)]
pub struct Section {
    pub mass: f64,
    /// `[EI_flap, GJ, EI_lag]`: about the section's `x`, `y`, `z`.
    pub bending: V3,
    /// `[GA, EA, GA]`.
    pub extension: V3,
    /// `diag(i_flap, i_flap + i_lag, i_lag)` about the centre of mass.
    pub inertia: V3,
    /// The centre of mass from the elastic axis, in section axes.
    pub offset: V3,
}

/// The blade's geometry: reference curve, frames, properties; breakpoints of the pitch axis's
/// integral.
#[derive(Debug, Clone)]
pub struct Geometry {
    blade: Blade,
    /// Breakpoints (stations and kinks) with the pitch axis's position there.
    breaks: Vec<(f64, V3)>,
    stiff: f64,
}

impl Geometry {
    /// Checks the blade and integrates its pitch axis.
    pub fn new(blade: &Blade) -> Result<Geometry, RefError> {
        let st = &blade.stations;
        if st.len() < 2 || st[0].s != 0.0 || (st[st.len() - 1].s - blade.length).abs() > 1e-9 * blade.length {
            return Err(RefError::Blade("the table must run from s = 0 to the blade length with at least two rows".into()));
        }
        if st.windows(2).any(|w| w[1].s <= w[0].s) {
            return Err(RefError::Blade("the stations must increase".into()));
        }
        for r in st {
            if !(r.mass > 0.0 && r.ei_flap > 0.0 && r.ei_lag > 0.0 && r.gj > 0.0 && r.i_flap >= 0.0 && r.i_lag >= 0.0) {
                return Err(RefError::Blade(format!("bad section properties at s = {}", r.s)));
            }
        }
        let ei = st.iter().map(|r| r.ei_flap.max(r.ei_lag).max(r.gj)).fold(0.0, f64::max);
        let stiff = blade.stiff * ei / (blade.length * blade.length);
        let mut g = Geometry { blade: blade.clone(), breaks: Vec::new(), stiff };
        let mut points: Vec<f64> = st.iter().map(|r| r.s).chain(blade.kinks.iter().map(|k| k.at)).filter(|&s| s > 0.0 && s < blade.length).collect();
        points.push(0.0);
        points.push(blade.length);
        points.sort_by(f64::total_cmp);
        points.dedup();
        let mut at = [0.0, -blade.hub_radius, 0.0];
        g.breaks.push((0.0, at));
        for w in points.windows(2) {
            at = add(at, g.integrate(w[0], w[1]));
            g.breaks.push((w[1], at));
        }
        Ok(g)
    }

    /// `int A(s)(0,-1,0) ds` over `[a, b]` inside one piece.
    fn integrate(&self, a: f64, b: f64) -> V3 {
        let mut sum = [0.0; 3];
        for (x, w) in gauss(12) {
            let s = a + (b - a) * (x + 1.0) / 2.0;
            let d = self.direction(s);
            for k in 0..3 {
                sum[k] += w * (b - a) / 2.0 * d[k];
            }
        }
        sum
    }

    /// The table row interpolated at `s` (its scalar fields), in `S` for derivatives.
    fn row<S: DualNum<f64> + Copy>(&self, s: S, f: impl Fn(&Station) -> f64) -> S {
        let st = &self.blade.stations;
        let x = s.re();
        let i = st.partition_point(|r| r.s <= x).clamp(1, st.len() - 1);
        let (a, b) = (&st[i - 1], &st[i]);
        let t = (s - a.s) / (b.s - a.s);
        t * (f(b) - f(a)) + f(a)
    }

    /// Sweep and droop at `s`, with the kinks before `s` (a kink at `s` counts from `s` on).
    fn angles<S: DualNum<f64> + Copy>(&self, s: S) -> (S, S) {
        let (mut sweep, mut droop) = (self.row(s, |r| r.sweep), self.row(s, |r| r.droop));
        for k in &self.blade.kinks {
            if k.at <= s.re() {
                sweep += k.sweep;
                droop += k.droop;
            }
        }
        (sweep, droop)
    }

    /// The untwisted axis frame `A(s)`.
    pub fn axis_frame<S: DualNum<f64> + Copy>(&self, s: S) -> [[S; 3]; 3] {
        let (sweep, droop) = self.angles(s);
        mul(&rot([0.0, 0.0, 1.0], -sweep), &rot([-1.0, 0.0, 0.0], -droop + self.blade.precone))
    }

    /// The section frame `S0(s) = A(s) Rot(-y, twist)`.
    pub fn section_frame<S: DualNum<f64> + Copy>(&self, s: S) -> [[S; 3]; 3] {
        mul(&self.axis_frame(s), &rot([0.0, -1.0, 0.0], self.row(s, |r| r.twist)))
    }

    /// Direction of the pitch axis.
    fn direction(&self, s: f64) -> V3 {
        let a = self.axis_frame(s);
        [-a[0][1], -a[1][1], -a[2][1]]
    }

    /// The pitch axis's point at `s`.
    pub fn pitch_axis(&self, s: f64) -> V3 {
        let k = self.breaks.partition_point(|b| b.0 <= s).max(1) - 1;
        let (s0, p0) = self.breaks[k];
        if s == s0 { p0 } else { add(p0, self.integrate(s0, s)) }
    }

    /// The elastic axis's point at `s` and its derivative `d/ds`.
    pub fn elastic_axis(&self, s: f64) -> (V3, V3) {
        let sd = Dual64::new(s, 1.0);
        let frame = self.section_frame(sd);
        let e = self.row(sd, |r| r.elastic_axis);
        let p = self.pitch_axis(s);
        let d = self.direction(s);
        let chord: [Dual64; 3] = [frame[0][0] * e, frame[1][0] * e, frame[2][0] * e];
        (std::array::from_fn(|k| p[k] + chord[k].re), std::array::from_fn(|k| d[k] + chord[k].eps))
    }

    /// The pitch axis's point where the hinge at `s` sits, and the hinge axes there
    /// (`lag`, `flap`, `pitch` of the untwisted axis frame).
    pub fn hinge_frame(&self, s: f64) -> (V3, M3) {
        (self.pitch_axis(s), self.axis_frame(s))
    }

    /// The section properties at `s`.
    pub fn section(&self, s: f64) -> Section {
        let row = |f: fn(&Station) -> f64| self.row(s, f);
        let (i_flap, i_lag) = (row(|r| r.i_flap), row(|r| r.i_lag));
        let mass = row(|r| r.mass);
        // A section without rotary inertia gets a tiny one about the chord (the mass matrix
        // must be invertible); its effect on the frequencies is below 1e-6.
        let tiny = mass * (1e-4 * self.blade.length).powi(2);
        let i_flap = i_flap.max(tiny);
        let i_lag = i_lag.max(tiny);
        let ea = if self.blade.stations.iter().all(|r| r.ea.is_some()) { row(|r| r.ea.unwrap_or(0.0)) } else { self.stiff };
        Section {
            mass,
            bending: [row(|r| r.ei_flap), row(|r| r.gj), row(|r| r.ei_lag)],
            extension: [self.stiff, ea, self.stiff],
            inertia: [i_flap, i_flap + i_lag, i_lag],
            offset: [row(|r| r.cg) - row(|r| r.elastic_axis), 0.0, 0.0],
        }
    }

    /// The blade.
    pub fn blade(&self) -> &Blade {
        &self.blade
    }
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_rules_integrate_polynomials() {
        for n in 1..10 {
            let g = gauss(n);
            let weight: f64 = g.iter().map(|p| p.1).sum();
            assert!((weight - 2.0).abs() < 1e-14, "{n}");
            let deg = 2 * n - 1;
            let int: f64 = g.iter().map(|&(x, w)| w * x.powi(deg as i32 - 1)).sum();
            let exact = if (deg - 1) % 2 == 0 { 2.0 / deg as f64 } else { 0.0 };
            assert!((int - exact).abs() < 1e-13, "{n}: {int} {exact}");
        }
    }

    #[test]
    fn a_kinked_axis_is_a_polyline() {
        let mut st = vec![Station::plain(0.0, 1.0, 1.0, 1.0, 1.0), Station::plain(1.0, 1.0, 1.0, 1.0, 1.0)];
        st[1].s = 1.0;
        let b = Blade { length: 1.0, hub_radius: 0.5, precone: 0.0, rotor_speed: 0.0, stations: st, kinks: vec![crate::Kink { at: 0.6, sweep: 0.5, droop: 0.0 }], hinges: vec![], stiff: 1e7 };
        let g = Geometry::new(&b).unwrap();
        let tip = g.pitch_axis(1.0);
        // 0.6 along -y, then 0.4 swept aft (towards -x) by 0.5 rad.
        assert!((tip[0] + 0.4 * 0.5f64.sin()).abs() < 1e-14);
        assert!((tip[1] + 0.5 + 0.6 + 0.4 * 0.5f64.cos()).abs() < 1e-14);
    }
}
