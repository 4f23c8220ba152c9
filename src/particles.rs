//! The particle store: one array per quantity (structure of arrays), in an order that the
//! neighbour search changes to keep particles that are close in space close in memory. The
//! native engine steps it, the gas coupling reads it, and a checkpoint keeps it as it is.

use crate::physics::conversions::{sphere_inertia, sphere_mass};

/// One sphere of the initial state.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialSphere {
    /// Identifier, unique and positive.
    pub id: u64,
    /// Index into the case's materials.
    pub material: u32,
    /// Radius, m.
    pub radius: f64,
    /// Centre, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s.
    pub spin: [f64; 3],
}

/// All particles, in the engine's internal order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    /// Identifier.
    pub id: Vec<u64>,
    /// Material index.
    pub material: Vec<u32>,
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// 1/m.
    pub inv_mass: Vec<f64>,
    /// 1/I, I = 2/5 m r².
    pub inv_inertia: Vec<f64>,
    /// Centre, m.
    pub pos: Vec<[f64; 3]>,
    /// Velocity, m/s.
    pub vel: Vec<[f64; 3]>,
    /// Angular velocity, rad/s.
    pub omega: Vec<[f64; 3]>,
    /// Contact force of the current step, N.
    pub force: Vec<[f64; 3]>,
    /// Contact torque of the current step, N·m.
    pub torque: Vec<[f64; 3]>,
}

impl Particles {
    /// The store for an initial state, with the density of each material (by index).
    pub fn new(spheres: &[InitialSphere], density: &[f64]) -> Particles {
        let mut p = Particles::default();
        for s in spheres {
            let m = sphere_mass(density[s.material as usize], s.radius);
            p.id.push(s.id);
            p.material.push(s.material);
            p.radius.push(s.radius);
            p.mass.push(m);
            p.inv_mass.push(1.0 / m);
            p.inv_inertia.push(1.0 / sphere_inertia(m, s.radius));
            p.pos.push(s.position);
            p.vel.push(s.velocity);
            p.omega.push(s.spin);
        }
        p.force = vec![[0.0; 3]; p.id.len()];
        p.torque = vec![[0.0; 3]; p.id.len()];
        p
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Reorders every array: new index k holds what was at `order[k]`.
    pub fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let old = std::mem::take(v);
            *v = order.iter().map(|&k| old[k as usize]).collect();
        }
        apply(&mut self.id, order);
        apply(&mut self.material, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inv_mass, order);
        apply(&mut self.inv_inertia, order);
        apply(&mut self.pos, order);
        apply(&mut self.vel, order);
        apply(&mut self.omega, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
    }

    /// The current state as initial spheres (for packings), sorted by id.
    pub fn spheres(&self) -> Vec<InitialSphere> {
        self.by_id()
            .into_iter()
            .map(|k| InitialSphere {
                id: self.id[k],
                material: self.material[k],
                radius: self.radius[k],
                position: self.pos[k],
                velocity: self.vel[k],
                spin: self.omega[k],
            })
            .collect()
    }

    /// The internal indices in the order of increasing id.
    pub fn by_id(&self) -> Vec<usize> {
        let mut idx: Vec<usize> = (0..self.len()).collect();
        idx.sort_unstable_by_key(|&k| self.id[k]);
        idx
    }
}
