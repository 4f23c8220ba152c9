//! What a run will cost, known before it starts: its steps, its particle-steps, the bytes it
//! writes and a time estimate. A step of 1e-300 s (or a stiffness of 1e300 N/m, whose collision
//! time sets such a step) would otherwise run for ever and fill the disk with time series, so a
//! case above [`MAX_PARTICLE_STEPS`] or [`MAX_OUTPUT_BYTES`] is refused unless it sets
//! `simulation.allow_long_run = true`, and a step count that no counter holds is refused always.

use super::check::Ctx;
use super::schema::CaseFile;
use crate::error::Result;

/// The most particle-steps (steps × particles) a case may ask for without
/// `simulation.allow_long_run`: about 2.3 hours on one thread at [`PARTICLE_STEPS_PER_S`].
pub const MAX_PARTICLE_STEPS: f64 = 1e11;

/// The most bytes of output (time series, snapshots, VTK) a case may ask for without
/// `simulation.allow_long_run`.
pub const MAX_OUTPUT_BYTES: f64 = 1e10;

/// The native engine's speed on one thread, particle-steps per second, from `demx bench` on the
/// dense bed (benches/dense-bed/bed.toml): the time estimate's scale. Smaller cases, meshes and a
/// gas phase run slower, so the estimate is a lower bound.
pub const PARTICLE_STEPS_PER_S: f64 = 1.2e7;

/// Bytes of one row of a time series (measured: 55 to 111 in impact_plane_linear's three).
const SERIES_ROW_BYTES: f64 = 100.0;
/// Bytes of one particle in one snapshot: its HDF5 record and its VTK point.
const SNAPSHOT_PARTICLE_BYTES: f64 = 400.0;

/// The estimate, printed by `demx check` and logged at the start of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Cost {
    /// Steps of the run.
    pub steps: u64,
    /// Particles at the start.
    pub particles: usize,
    /// Steps × particles.
    pub particle_steps: f64,
    /// Bytes the run writes, roughly.
    pub output_bytes: f64,
}

impl Cost {
    /// Seconds on one thread at [`PARTICLE_STEPS_PER_S`].
    pub fn seconds(&self) -> f64 {
        self.particle_steps / PARTICLE_STEPS_PER_S
    }

    /// One line for `demx check` and the run log.
    pub fn describe(&self) -> String {
        format!(
            "{} steps × {} particles = {:.3e} particle-steps ({} on one thread), about {} of \
             output",
            self.steps,
            self.particles,
            self.particle_steps,
            duration(self.seconds()),
            bytes(self.output_bytes)
        )
    }
}

fn duration(s: f64) -> String {
    match s {
        s if s < 0.1 => "under 0.1 s".to_string(),
        s if s < 120.0 => format!("at least {s:.1} s"),
        s if s < 7200.0 => format!("at least {:.0} min", s / 60.0),
        s if s < 172_800.0 => format!("at least {:.1} h", s / 3600.0),
        s if s < 8.64e10 => format!("at least {:.0} days", s / 86_400.0),
        s => format!("at least {:.3e} days", s / 86_400.0),
    }
}

fn bytes(b: f64) -> String {
    match b {
        b if b < 1e6 => format!("{:.0} kB", b / 1e3),
        b if b < 1e9 => format!("{:.0} MB", b / 1e6),
        b if b < 1e12 => format!("{:.1} GB", b / 1e9),
        b => format!("{:.3e} GB", b / 1e9),
    }
}

/// The cost of `f` at step `dt` with `particles` particles and `walls` walls; refused above the
/// limits unless the case allows a long run.
pub fn estimate(ctx: &Ctx, f: &CaseFile, dt: f64, particles: usize, walls: usize) -> Result<Cost> {
    let ratio = (f.simulation.duration / dt).round().max(1.0);
    // 2^63: a count this large is no run, whatever the case allows (and u64 would saturate).
    if ratio >= 9.223_372_036_854_776e18 {
        return Err(ctx.err(
            "simulation.duration",
            format!(
                "{:e} s at dt = {dt:e} s is {ratio:.3e} steps, more than any run can count",
                f.simulation.duration
            ),
        ));
    }
    let steps = ratio as u64;
    let every = |interval: f64| ((interval / dt).round()).max(1.0);
    let series_rows = ratio / every(f.output.series_interval) + 1.0;
    let series_files = 1.0 + f.output.probes.len() as f64 + walls as f64;
    let snapshots = if f.output.snapshot_interval > 0.0 {
        ratio / every(f.output.snapshot_interval) + 1.0
    } else {
        2.0
    };
    let n = particles.max(1) as f64;
    let cost = Cost {
        steps,
        particles,
        particle_steps: ratio * n,
        output_bytes: series_rows * series_files * SERIES_ROW_BYTES
            + snapshots * n * SNAPSHOT_PARTICLE_BYTES,
    };
    if f.simulation.allow_long_run {
        return Ok(cost);
    }
    let over = if cost.particle_steps > MAX_PARTICLE_STEPS {
        Some(format!("more than {MAX_PARTICLE_STEPS:.0e} particle-steps"))
    } else if cost.output_bytes > MAX_OUTPUT_BYTES {
        Some(format!(
            "more than {} of output (raise output.series_interval or \
             output.snapshot_interval)",
            bytes(MAX_OUTPUT_BYTES)
        ))
    } else {
        None
    };
    match over {
        Some(what) => Err(ctx.err(
            "simulation.duration",
            format!(
                "{}: {what}; set simulation.allow_long_run = true to run it anyway",
                cost.describe()
            ),
        )),
        None => Ok(cost),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_times_read_well() {
        assert_eq!(duration(1e-4), "under 0.1 s");
        assert_eq!(duration(3.0), "at least 3.0 s");
        assert_eq!(duration(600.0), "at least 10 min");
        assert_eq!(duration(36_000.0), "at least 10.0 h");
        assert_eq!(bytes(5e8), "500 MB");
        assert_eq!(bytes(2.5e10), "25.0 GB");
    }
}
