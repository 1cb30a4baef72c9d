//! A model with some of its coordinates held at zero (`--hold x_h,y_h`): a support that does not
//! move, and the reactions that hold it.
//!
//! [`Held`] is the model `M_ff q_f'' = F_f(t, q_f, q_f') + Q_f` of the free coordinates `f`, the held
//! ones `h` at `q_h = q_h' = q_h'' = 0`; every analysis takes it as it takes a generated model. The
//! generalised force the support must apply to keep a held coordinate still is
//!
//! ```text
//! Q_h = (M q'')_h - F_h = M_hf q_f'' - F_h(t, q, q')
//! ```
//!
//! and [`Held::reactions`] reports `-Q_h`: the load the model puts on its support along the held
//! coordinate (for a prismatic joint a force in N along its axis, for a revolute one a moment in
//! N m about it). It is exact (the model's own `M` and `F`, no differentiation) and is the joint
//! reaction of Newton-Euler projected on the held joint's axis; a hub on six held joints (three
//! translations and three rotations at the hub centre) gives the rotor's six hub loads
//! ([`crate::stability::loads`]). Bodies carried only by held joints do not move, so their own
//! mass and inertia do not enter the reactions (only their weight would, under gravity).

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

use blade_core::{AeroState, Coordinate, Energies, Model, ModelError, ModelInfo, RotorInfo};
use nalgebra::{DMatrix, DVector};

/// Why coordinates cannot be held.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HoldError {
    /// No coordinate of that name.
    #[error("model `{model}` has no coordinate `{name}`{}", blade_schema::did_you_mean(*.suggestion))]
    Unknown {
        /// Model name.
        model: &'static str,
        /// The name given.
        name: String,
        /// The closest coordinate.
        suggestion: Option<&'static str>,
    },
    /// A coordinate named twice.
    #[error("coordinate `{0}` is held twice")]
    Twice(String),
    /// Every coordinate held.
    #[error("model `{0}` would have no coordinate left free")]
    NothingFree(&'static str),
    /// An inflow state held.
    #[error("`{0}` is a Pitt–Peters inflow state, not a support: it cannot be held (the induced inflow is the rotor's own; for a given inflow use a model with uniform inflow)")]
    InflowState(String),
}

/// A model with coordinates held at zero; see the module documentation.
#[derive(Debug, Clone)]
pub struct Held {
    full: Box<dyn Model>,
    free: &'static [usize],
    held: &'static [usize],
    info: &'static ModelInfo,
}

/// The reduced descriptions by model and held set: the description and the free coordinates.
type Infos = HashMap<(String, Vec<usize>), (&'static ModelInfo, &'static [usize])>;

/// The reduced descriptions, one per model and held set (leaked once: `Model::info` is `'static`).
fn infos() -> &'static Mutex<Infos> {
    static INFOS: OnceLock<Mutex<Infos>> = OnceLock::new();
    INFOS.get_or_init(|| Mutex::new(HashMap::new()))
}

fn leak<T>(v: Vec<T>) -> &'static [T] {
    Box::leak(v.into_boxed_slice())
}

/// The description of the model without the held coordinates: the same parameters and roles, the
/// free coordinates, the rotor's layout renumbered (none if a blade coordinate is held), and no
/// kinematic description (the interpreter's kinematics read every coordinate).
fn reduced_info(full: &'static ModelInfo, held: &[usize]) -> (&'static ModelInfo, &'static [usize]) {
    let key = (format!("{}\u{0}{}", full.name, full.fingerprint), held.to_vec());
    let mut map = infos().lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(v) = map.get(&key) {
        return *v;
    }
    let free: Vec<usize> = (0..full.dof()).filter(|i| !held.contains(i)).collect();
    let new_index = |i: usize| free.iter().position(|&f| f == i);
    let coordinates: Vec<Coordinate> = free.iter().map(|&i| full.coordinates[i]).collect();
    let rotor = full.rotor.and_then(|r| {
        let blades: Option<Vec<&'static [usize]>> = r.blade_coordinates.iter().map(|b| b.iter().map(|&i| new_index(i)).collect::<Option<Vec<usize>>>().map(leak)).collect();
        let fixed: Vec<usize> = r.fixed.iter().filter_map(|&i| new_index(i)).collect();
        blades.map(|b| RotorInfo { fixed: leak(fixed), blade_coordinates: leak(b), ..r })
    });
    let names: Vec<&str> = held.iter().map(|&i| full.coordinates[i].name).collect();
    let summary: &'static str = Box::leak(format!("{} ({} held at zero)", full.summary, names.join(", ")).into_boxed_str());
    let roles = blade_core::Roles { inflow_states: full.roles.inflow_states.and_then(|s| s.iter().map(|&i| new_index(i)).collect::<Option<Vec<usize>>>().map(|v| [v[0], v[1], v[2]])), ..full.roles };
    let info: &'static ModelInfo = Box::leak(Box::new(ModelInfo { coordinates: leak(coordinates), summary, rotor, roles, description: "", ..*full }));
    let free = leak(free);
    map.insert(key, (info, free));
    (info, free)
}

impl Held {
    /// `model` with the coordinates `names` held at zero.
    ///
    /// # Errors
    /// [`HoldError`]: an unknown or repeated name, or nothing left free.
    pub fn new(model: Box<dyn Model>, names: &[String]) -> Result<Held, HoldError> {
        let full = model.info();
        let mut held = Vec::new();
        for name in names {
            let i = full.coordinate_index(name.trim()).ok_or_else(|| HoldError::Unknown { model: full.name, name: name.clone(), suggestion: blade_core::closest(name, full.coordinates.iter().map(|c| c.name)) })?;
            if held.contains(&i) {
                return Err(HoldError::Twice(name.clone()));
            }
            if full.roles.is_inflow_state(i) {
                return Err(HoldError::InflowState(name.clone()));
            }
            held.push(i);
        }
        held.sort_unstable();
        if held.len() == full.dof() {
            return Err(HoldError::NothingFree(full.name));
        }
        let (info, free) = reduced_info(full, &held);
        Ok(Held { full: model, free, held: leak(held), info })
    }

    /// The model with every coordinate free.
    pub fn full(&self) -> &dyn Model {
        self.full.as_ref()
    }

    /// Indices (in the full model) of the held coordinates, ascending.
    pub fn held(&self) -> &[usize] {
        self.held
    }

    /// Indices (in the full model) of the free coordinates, ascending.
    pub fn free(&self) -> &[usize] {
        self.free
    }

    /// The full model's coordinates from the free ones (the held ones zero).
    pub fn expand(&self, free: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; self.full.info().dof()];
        for (k, &i) in self.free.iter().enumerate() {
            q[i] = free[k];
        }
        q
    }

    fn sub(&self, full: &[f64]) -> Vec<f64> {
        self.free.iter().map(|&i| full[i]).collect()
    }

    /// The free rows of the full model's Jacobian columns of the free coordinates
    /// ([`Model::forces_jacobian_columns`]: a recursive model computes only those columns).
    fn free_columns(&self, t: f64, q: &[f64], qd: &[f64], wrt: blade_core::dual::Wrt, out: &mut [f64]) {
        let (n, nf) = (self.full.info().dof(), self.free.len());
        let mut columns = vec![0.0; n * nf];
        self.full.forces_jacobian_columns(t, &self.expand(q), &self.expand(qd), wrt, self.free, &mut columns);
        for c in 0..nf {
            for (r, &i) in self.free.iter().enumerate() {
                out[r + nf * c] = columns[i + n * c];
            }
        }
    }

    fn block(&self, full: &[f64], out: &mut [f64]) {
        let (n, nf) = (self.full.info().dof(), self.free.len());
        for (c, &j) in self.free.iter().enumerate() {
            for (r, &i) in self.free.iter().enumerate() {
                out[r + nf * c] = full[i + n * j];
            }
        }
    }

    /// The loads on the support along the held coordinates at `(t, q_f, q_f')`: `-Q_h` of the
    /// module documentation, in the order of [`Held::held`] (N for a prismatic joint, N m for a
    /// revolute one). `qext` is the external force on the free coordinates.
    ///
    /// # Errors
    /// [`ModelError`] when the free accelerations cannot be solved.
    pub fn reactions(&self, t: f64, q: &[f64], qd: &[f64], qext: &[f64]) -> Result<Vec<f64>, ModelError> {
        let nf = self.free.len();
        let mut a = vec![0.0; nf];
        self.acceleration(t, q, qd, qext, &mut a)?;
        let n = self.full.info().dof();
        let (qf, qdf, qddf) = (self.expand(q), self.expand(qd), self.expand(&a));
        let mut m = vec![0.0; n * n];
        self.full.mass_matrix(t, &qf, &mut m);
        let mut f = vec![0.0; n];
        self.full.forces(t, &qf, &qdf, &mut f);
        Ok(self.held.iter().map(|&h| f[h] - (0..n).map(|j| m[h + n * j] * qddf[j]).sum::<f64>()).collect())
    }
}

impl Model for Held {
    fn info(&self) -> &'static ModelInfo {
        self.info
    }

    fn params(&self) -> Vec<f64> {
        self.full.params()
    }

    fn set_param_by_index(&mut self, index: usize, value: f64) {
        self.full.set_param_by_index(index, value);
    }

    fn boxed_clone(&self) -> Box<dyn Model> {
        Box::new(Held { full: self.full.boxed_clone(), free: self.free, held: self.held, info: self.info })
    }

    fn mass_matrix(&self, t: f64, q: &[f64], m: &mut [f64]) {
        let n = self.full.info().dof();
        let mut full = vec![0.0; n * n];
        self.full.mass_matrix(t, &self.expand(q), &mut full);
        self.block(&full, m);
    }

    fn forces(&self, t: f64, q: &[f64], qd: &[f64], f: &mut [f64]) {
        let mut full = vec![0.0; self.full.info().dof()];
        self.full.forces(t, &self.expand(q), &self.expand(qd), &mut full);
        f.copy_from_slice(&self.sub(&full));
    }

    fn forces_jacobian_q(&self, t: f64, q: &[f64], qd: &[f64], j: &mut [f64]) {
        self.free_columns(t, q, qd, blade_core::dual::Wrt::Q, j);
    }

    fn forces_jacobian_qdot(&self, t: f64, q: &[f64], qd: &[f64], j: &mut [f64]) {
        self.free_columns(t, q, qd, blade_core::dual::Wrt::Qd, j);
    }

    fn energies(&self, t: f64, q: &[f64], qd: &[f64]) -> Energies {
        self.full.energies(t, &self.expand(q), &self.expand(qd))
    }

    fn unheld(&self) -> Option<(&dyn Model, &[usize])> {
        Some((self.full.as_ref(), self.free))
    }

    fn aerodynamics(&self, t: f64, q: &[f64], qd: &[f64]) -> Option<AeroState> {
        self.full.aerodynamics(t, &self.expand(q), &self.expand(qd))
    }

    fn switching_count(&self) -> usize {
        self.full.switching_count()
    }

    fn switching(&self, t: f64, q: &[f64], qd: &[f64], g: &mut [f64]) {
        self.full.switching(t, &self.expand(q), &self.expand(qd), g);
    }

    fn acceleration(&self, t: f64, q: &[f64], qd: &[f64], qext: &[f64], qdd: &mut [f64]) -> Result<(), ModelError> {
        let nf = self.free.len();
        let mut m = vec![0.0; nf * nf];
        self.mass_matrix(t, q, &mut m);
        let mut f = vec![0.0; nf];
        self.forces(t, q, qd, &mut f);
        if !(f.iter().all(|x| x.is_finite()) && m.iter().all(|x| x.is_finite())) {
            return Err(ModelError::NonFinite { t, q: q.to_vec(), qd: qd.to_vec() });
        }
        let rhs = DVector::from_iterator(nf, f.iter().zip(qext).map(|(f, e)| f + e));
        let chol = DMatrix::from_column_slice(nf, nf, &m).cholesky().ok_or_else(|| ModelError::MassNotPositiveDefinite { t, q: q.to_vec() })?;
        qdd.copy_from_slice(chol.solve(&rhs).as_slice());
        Ok(())
    }
}
