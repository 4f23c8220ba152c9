//! The common particle snapshot type.
//!
//! Every engine's output (demx's own, LIGGGHTS dumps, YADE exports) is read
//! into a [`Frame`] so that comparisons and writers need to know one layout
//! only. Arrays are stored as a structure of arrays because that is what the
//! HDF5 and VTK writers emit column by column.

use crate::particles::Particles;

/// One snapshot of every particle, sorted by id (the common form all engines'
/// outputs are read into).
///
/// Entry `i` of every array describes the same particle; use
/// [`Frame::check_consistent`] before trusting a frame built elsewhere.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Time-step index the snapshot was taken at.
    pub step: u64,
    /// Simulated time of the snapshot, s.
    pub time: f64,
    /// Particle ids, strictly increasing.
    pub id: Vec<u64>,
    /// Material index of each particle.
    pub material: Vec<u32>,
    /// Sphere radius, m.
    pub radius: Vec<f64>,
    /// Centre position, m.
    pub position: Vec<[f64; 3]>,
    /// Translational velocity, m/s.
    pub velocity: Vec<[f64; 3]>,
    /// Angular velocity, rad/s.
    pub spin: Vec<[f64; 3]>,
}

/// What a snapshot holds of particles kept in some other order (the particle store's, or a
/// copy of it): a slice per quantity, entry `i` of each describing the same particle.
pub struct State<'a> {
    /// Particle ids.
    pub id: &'a [u64],
    /// Material indices.
    pub material: &'a [u32],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Centres, m.
    pub position: &'a [[f64; 3]],
    /// Velocities, m/s.
    pub velocity: &'a [[f64; 3]],
    /// Angular velocities, rad/s.
    pub spin: &'a [[f64; 3]],
}

impl Frame {
    /// A snapshot of the particle store, sorted by id (independent of its internal order).
    pub fn of_particles(p: &Particles, step: u64, time: f64) -> Frame {
        Frame::of_state(
            &State {
                id: &p.id,
                material: &p.material,
                radius: &p.radius,
                position: &p.pos,
                velocity: &p.vel,
                spin: &p.omega,
            },
            step,
            time,
        )
    }

    /// A snapshot of particles in any order, sorted by id.
    pub fn of_state(s: &State<'_>, step: u64, time: f64) -> Frame {
        let mut idx: Vec<usize> = (0..s.id.len()).collect();
        idx.sort_unstable_by_key(|&k| s.id[k]);
        Frame {
            step,
            time,
            id: idx.iter().map(|&k| s.id[k]).collect(),
            material: idx.iter().map(|&k| s.material[k]).collect(),
            radius: idx.iter().map(|&k| s.radius[k]).collect(),
            position: idx.iter().map(|&k| s.position[k]).collect(),
            velocity: idx.iter().map(|&k| s.velocity[k]).collect(),
            spin: idx.iter().map(|&k| s.spin[k]).collect(),
        }
    }

    /// Number of particles (the length of `id`).
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Whether the frame holds no particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Checks that all arrays have the same length and that ids are strictly
    /// increasing (sorted, no duplicates), so that frames from different
    /// engines can be compared entry by entry.
    ///
    /// The error names the first problem found.
    pub fn check_consistent(&self) -> Result<(), String> {
        let n = self.id.len();
        let lengths = [
            ("material", self.material.len()),
            ("radius", self.radius.len()),
            ("position", self.position.len()),
            ("velocity", self.velocity.len()),
            ("spin", self.spin.len()),
        ];
        for (name, len) in lengths {
            if len != n {
                return Err(format!(
                    "frame at step {}: `{name}` has {len} entries but `id` has {n}",
                    self.step
                ));
            }
        }
        if let Some(i) = self.id.windows(2).position(|w| w[0] >= w[1]) {
            return Err(format!(
                "frame at step {}: ids are not strictly increasing: id[{i}] = {} is followed by id[{}] = {}",
                self.step,
                self.id[i],
                i + 1,
                self.id[i + 1]
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two() -> Frame {
        Frame {
            step: 3,
            time: 0.5,
            id: vec![1, 7],
            material: vec![0, 1],
            radius: vec![1e-3, 2e-3],
            position: vec![[0.0; 3], [1.0, 2.0, 3.0]],
            velocity: vec![[0.0; 3]; 2],
            spin: vec![[0.0; 3]; 2],
        }
    }

    #[test]
    fn len_and_empty() {
        assert_eq!(two().len(), 2);
        assert!(!two().is_empty());
        assert!(Frame::default().is_empty());
        assert!(Frame::default().check_consistent().is_ok());
    }

    #[test]
    fn consistent_frame_passes() {
        assert_eq!(two().check_consistent(), Ok(()));
    }

    #[test]
    fn length_mismatch_is_reported() {
        let mut f = two();
        f.spin.pop();
        let e = f.check_consistent().unwrap_err();
        assert!(e.contains("`spin` has 1 entries"), "{e}");
    }

    #[test]
    fn unsorted_or_duplicate_ids_are_reported() {
        let mut f = two();
        f.id = vec![7, 1];
        assert!(f.check_consistent().unwrap_err().contains("strictly"));
        f.id = vec![4, 4];
        assert!(f.check_consistent().is_err());
    }
}
