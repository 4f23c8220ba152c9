//! The common form of what a run produced, whatever the engine: probe particles' states over
//! time, global time series, wall loads, and the last snapshot. Metrics read only this, so a
//! difference between engines is a difference in physics, not in bookkeeping.

use serde::Serialize;

use crate::io::frame::Frame;

/// One sample of a probe particle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ProbeSample {
    /// Time, s.
    pub time: f64,
    /// Centre, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s.
    pub spin: [f64; 3],
    /// Contact force on the particle, N.
    pub force: [f64; 3],
}

/// The history of one probe particle.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Probe {
    /// The particle's id.
    pub id: u64,
    /// Its radius, m.
    pub radius: f64,
    /// Its mass, kg.
    pub mass: f64,
    /// Samples in time order.
    pub samples: Vec<ProbeSample>,
}

/// One row of the global time series.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SeriesRow {
    /// Time, s.
    pub time: f64,
    /// Translational kinetic energy, J.
    pub kinetic: f64,
    /// Rotational kinetic energy, J.
    pub rotational: f64,
    /// Gravitational potential energy −Σ m g·x, J.
    pub potential: f64,
    /// Particle–particle contacts.
    pub particle_contacts: u64,
    /// Particle–wall contacts.
    pub wall_contacts: u64,
    /// Rate at which contacts dissipate energy (dashpots and Coulomb sliding), W; `None` where
    /// the engine does not report it.
    pub dissipation: Option<f64>,
}

/// Force and torque on one wall at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct WallSample {
    /// Time, s.
    pub time: f64,
    /// Force on the wall, N.
    pub force: [f64; 3],
    /// Torque on the wall about its rotation origin (or the world origin), N·m.
    pub torque: [f64; 3],
}

/// What a run produced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Which engine produced it.
    pub engine: String,
    /// The time step, s.
    pub dt: f64,
    /// The probe particles.
    pub probes: Vec<Probe>,
    /// Global series.
    pub series: Vec<SeriesRow>,
    /// Wall loads by wall (in case order), each a time series.
    pub walls: Vec<(String, Vec<WallSample>)>,
    /// Snapshots of every particle in time order (`output.snapshot_interval`; the first and
    /// the last included).
    pub frames: Vec<Frame>,
}

impl Trajectory {
    /// The last snapshot.
    pub fn last(&self) -> Option<&Frame> {
        self.frames.last()
    }
}

/// The snapshot period in steps for `snapshot_interval` (0: none but the first and the last),
/// as the native recorder takes its snapshots.
pub fn snapshot_every(snapshot_interval: f64, dt: f64) -> Option<u64> {
    (snapshot_interval > 0.0).then(|| ((snapshot_interval / dt).round() as u64).max(1))
}

/// The period, in steps, at which an external engine dumps every particle so that its frames
/// fall on the native snapshot steps: the snapshot period, or the whole run where the case takes
/// no snapshots but the first and the last (the last step is added where it is not a multiple).
pub fn particle_dump_every(case: &crate::case::Case) -> u64 {
    snapshot_every(case.file.output.snapshot_interval, case.dt)
        .unwrap_or(case.steps)
        .clamp(1, case.steps.max(1))
}

/// The particles every engine records as probes, in the order all of them write them: the
/// case's `output.probes`, then the impact analysis' particle and partners not already listed.
/// One list, so that the native recorder, the LIGGGHTS deck and the YADE script agree row for row.
pub fn probe_ids(case: &crate::case::Case) -> Vec<u64> {
    let mut ids = case.file.output.probes.clone();
    if let Some(crate::case::Analysis::Impact {
        particle, other, ..
    }) = &case.file.analysis
    {
        for id in std::iter::once(particle).chain(other.iter()) {
            if !ids.contains(id) {
                ids.push(*id);
            }
        }
    }
    ids
}

impl Trajectory {
    /// The probe of a particle id.
    pub fn probe(&self, id: u64) -> Option<&Probe> {
        self.probes.iter().find(|p| p.id == id)
    }
}
