//! The gas's outputs in a run folder, beside the particles': `series/gas.csv` (inlet velocity,
//! bed pressure drop, Ergun's pressure drop at the simulated voidage, mean voidage, the pressure
//! solver's iterations and residual), `series/gas_voidage.csv` (the mean voidage of each cell
//! row), the gas fields at every particle snapshot as VTK image data (`vtk/gas_STEP.vti`, cell
//! data: voidage, pressure, velocity, superficial velocity, and with k–ε turbulence k, ε_d and μ_t
//! as `turbulent_kinetic_energy`, `turbulent_dissipation`, `turbulent_viscosity`; `vtk/gas.pvd`),
//! PNG charts of the pressure drop against time and against the inlet velocity with the Ergun
//! line and the bed's weight per area (`plots/`), and the [`GasMetrics`] for `metrics.json`.

use std::io::Write;
use std::path::PathBuf;

use serde::Serialize;

use super::bed::{self, BedSample, RampAnalysis};
use super::coupling::{GasPhase, GasStats};
use super::picture::bed_picture;
use super::spout::{self, SpoutMetrics, SpoutRegions, SpoutSample};
use crate::case::Case;
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;
use crate::io::series::SeriesWriter;
use crate::io::vtk::write_pvd;
use crate::particles::Particles;
use crate::plot::{line_chart, Series};
use crate::run_folder::RunFolder;

/// The columns of `series/gas.csv`.
pub const COLUMNS: [&str; 10] = [
    "time",
    "inlet_velocity",
    "pressure_drop",
    "ergun_pressure_drop",
    "particle_force_per_area",
    "momentum_flux_difference",
    "mean_voidage",
    "cg_iterations",
    "cg_residual",
    "gas_steps",
];

/// Writes the gas's outputs as a run goes.
pub struct GasRecorder<'a> {
    folder: &'a RunFolder,
    series_every: u64,
    snapshot_every: Option<u64>,
    vtk: bool,
    series: SeriesWriter,
    voidage: SeriesWriter,
    pvd: Vec<(f64, String)>,
    /// Every row of the series.
    rows: Vec<BedSample>,
    /// The mean voidage of each cell row, at every row of the series.
    row_voidage: Vec<Vec<f64>>,
    last_snapshot: Option<u64>,
    /// The ramp's end, s, when the inlet ramps.
    ramp_end: Option<f64>,
    bed: BedProperties,
    /// Under a jet: where the spout and the annulus are, `series/spout.csv` and its samples.
    spout: Option<(SpoutRegions, SeriesWriter, Vec<SpoutSample>)>,
}

/// What the references need to know of the particles.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct BedProperties {
    /// The Sauter mean diameter Σd³/Σd² (Ergun's d), m.
    pub diameter: f64,
    /// The particles' buoyant weight per area of the grid's footprint, Σ V (ρ_p − ρ_g) g / A, Pa.
    pub weight_per_area: f64,
    /// The volume-weighted mean particle density, kg/m³.
    pub particle_density: f64,
    /// |g|, m/s².
    pub gravity: f64,
}

impl BedProperties {
    /// The properties of the case's particles under its gas.
    pub fn of(case: &Case) -> BedProperties {
        let gas = case.file.gas.as_ref().expect("a gas case");
        let (mut s2, mut s3, mut mass) = (0.0, 0.0, 0.0);
        for s in &case.spheres {
            let d = 2.0 * s.radius;
            s2 += d * d;
            s3 += d * d * d;
            mass += case.materials[s.material as usize].density * d * d * d;
        }
        let g = case.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
        let volume = std::f64::consts::PI / 6.0 * s3;
        let rho_p = if s3 > 0.0 { mass / s3 } else { 0.0 };
        let area = gas.cells[0] as f64 * gas.cell_size[0] * gas.cells[1] as f64 * gas.cell_size[1];
        BedProperties {
            diameter: if s2 > 0.0 { s3 / s2 } else { 0.0 },
            weight_per_area: volume * (rho_p - gas.density) * g / area,
            particle_density: rho_p,
            gravity: g,
        }
    }
}

/// The gas metrics of a run (`metrics.json`: `gas`).
#[derive(Clone, Debug, Serialize)]
pub struct GasMetrics {
    /// The particles as the references see them.
    pub bed: BedProperties,
    /// The mean pressure drop over the run, Pa.
    pub mean_pressure_drop: f64,
    /// The record: time (s), mean inlet velocity (m/s), pressure drop (Pa), Ergun's pressure drop
    /// at the simulated voidage (Pa).
    pub series: GasSeries,
    /// Under a ramp held at its end: the packed and fluidised branches ([`bed::analyse_ramp`]).
    pub packed_bed: Option<RampAnalysis>,
    /// Under a jet: the spout, fountain and annulus over the second half of the run.
    pub spout: Option<SpoutMetrics>,
}

/// The pressure-drop record in `metrics.json`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct GasSeries {
    /// Run time, s.
    pub time: Vec<f64>,
    /// Mean superficial inlet velocity, m/s.
    pub inlet_velocity: Vec<f64>,
    /// Pressure drop across the column, Pa.
    pub pressure_drop: Vec<f64>,
    /// Ergun's pressure drop at the row voidages, Pa.
    pub ergun_pressure_drop: Vec<f64>,
}

fn io(path: PathBuf) -> impl Fn(std::io::Error) -> Error {
    move |e| Error::io(&path, e)
}

impl<'a> GasRecorder<'a> {
    /// Opens `series/gas.csv`, on the particle recorder's schedule (same series and snapshot
    /// steps).
    pub fn new(case: &Case, folder: &'a RunFolder) -> Result<GasRecorder<'a>> {
        let every = |interval: f64| ((interval / case.dt).round() as u64).max(1);
        let p = folder.path("series/gas.csv")?;
        let series = SeriesWriter::create(&p, &COLUMNS).map_err(io(p))?;
        let gas = case.file.gas.as_ref().expect("a gas case");
        let names: Vec<String> = std::iter::once("time".to_string())
            .chain((0..gas.cells[2]).map(|k| format!("row_{k}")))
            .collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let p = folder.path("series/gas_voidage.csv")?;
        let voidage = SeriesWriter::create(&p, &names).map_err(io(p))?;
        Ok(GasRecorder {
            folder,
            series_every: every(case.file.output.series_interval),
            snapshot_every: (case.file.output.snapshot_interval > 0.0)
                .then(|| every(case.file.output.snapshot_interval)),
            vtk: case.file.output.vtk,
            series,
            voidage,
            pvd: Vec::new(),
            rows: Vec::new(),
            row_voidage: Vec::new(),
            last_snapshot: None,
            ramp_end: gas.inlet.ramp.map(|r| r.end),
            bed: BedProperties::of(case),
            spout: None,
        })
    }

    /// Records the gas (and the particles' spout, under a jet) at particle step `step` (time
    /// `time`) if due, or if `last`.
    pub fn record(
        &mut self,
        gas: &GasPhase,
        particles: &Particles,
        step: u64,
        time: f64,
        last: bool,
    ) -> Result<()> {
        self.open_spout(gas)?;
        if step.is_multiple_of(self.series_every) || last {
            self.record_row(gas, particles, time)?;
        }
        let snap_due = match self.snapshot_every {
            Some(k) => step.is_multiple_of(k),
            None => step == 0,
        };
        if self.vtk && (snap_due || last) && self.last_snapshot != Some(step) {
            self.snapshot(gas, particles, step, time)?;
        }
        Ok(())
    }

    /// Under a jet, and once: places the spout and annulus regions on the grid and opens
    /// `series/spout.csv`.
    fn open_spout(&mut self, gas: &GasPhase) -> Result<()> {
        let s = &gas.solver;
        if self.spout.is_none() {
            if let Some((width, jet)) = gas.jet() {
                let path = self.folder.path("series/spout.csv")?;
                let w = SeriesWriter::create(&path, &spout::COLUMNS).map_err(io(path))?;
                self.spout = Some((SpoutRegions::new(&s.grid, width, jet), w, Vec::new()));
            }
        }
        Ok(())
    }

    /// One row of the series: `series/gas.csv`, the row voidages in `series/gas_voidage.csv`,
    /// the bed sample kept for the metrics, and under a jet the spout's row and sample.
    fn record_row(&mut self, gas: &GasPhase, particles: &Particles, time: f64) -> Result<()> {
        let s = &gas.solver;
        let dp = s.pressure_drop();
        let eps = s.eps.iter().sum::<f64>() / s.eps.len() as f64;
        let u = gas.inlet_velocity();
        let rows: Vec<f64> = (0..s.grid.n[2]).map(|k| s.row_voidage(k)).collect();
        let ergun = bed::column_pressure_drop(
            &rows,
            s.grid.h[2],
            u,
            gas.inlet_rate(time),
            self.bed.diameter,
            s.rho,
            s.mu,
        );
        self.series
            .row(&[
                time,
                u,
                dp,
                ergun,
                gas.particle_force[2]
                    / (s.grid.h[0] * s.grid.h[1] * (s.grid.n[0] * s.grid.n[1]) as f64),
                s.momentum_flux_difference(),
                eps,
                s.last.iterations as f64,
                s.last.residual,
                gas.stats.steps as f64,
            ])
            .map_err(|e| Error::Run(format!("writing series/gas.csv: {e}")))?;
        let line: Vec<f64> = std::iter::once(time).chain(rows.iter().copied()).collect();
        self.voidage
            .row(&line)
            .map_err(|e| Error::Run(format!("writing series/gas_voidage.csv: {e}")))?;
        self.rows.push(BedSample {
            time,
            velocity: u,
            pressure_drop: dp,
            ergun,
        });
        self.row_voidage.push(rows);
        if let Some((regions, w, samples)) = &mut self.spout {
            let sample = regions.sample(time, s, particles);
            w.row(&sample.row())
                .map_err(|e| Error::Run(format!("writing series/spout.csv: {e}")))?;
            samples.push(sample);
        }
        Ok(())
    }

    /// One snapshot: the gas fields as `vtk/gas_STEP.vti` (listed for the collection), and under
    /// a jet the bed's picture `plots/spout_STEP.png`.
    fn snapshot(
        &mut self,
        gas: &GasPhase,
        particles: &Particles,
        step: u64,
        time: f64,
    ) -> Result<()> {
        let s = &gas.solver;
        let rel = format!("gas_{step:09}.vti");
        let p = self.folder.path(&format!("vtk/{rel}"))?;
        write_atomic(&p, |w| write_vti(w, gas)).map_err(io(p))?;
        self.pvd.push((time, rel));
        self.last_snapshot = Some(step);
        if self.spout.is_some() {
            let path = self.folder.path(&format!("plots/spout_{step:09}.png"))?;
            let title = format!("t = {time:.2} s (red rising, blue falling)");
            bed_picture(&path, &title, s, particles, 1.0).map_err(io(path))?;
        }
        Ok(())
    }

    /// Closes the series, writes the collection and the charts, and returns the gas metrics.
    pub fn finish(self, gas: &GasPhase) -> Result<GasMetrics> {
        let GasRecorder {
            folder,
            vtk,
            series,
            voidage,
            pvd,
            rows,
            row_voidage,
            ramp_end,
            bed: b,
            spout,
            ..
        } = self;
        series
            .finish()
            .map_err(|e| Error::Run(format!("series/gas.csv: {e}")))?;
        voidage
            .finish()
            .map_err(|e| Error::Run(format!("series/gas_voidage.csv: {e}")))?;
        let spout = close_spout(spout, &rows, b.weight_per_area)?;
        if let Some(m) = &spout {
            log_spout(folder, m);
        }
        if vtk && !pvd.is_empty() {
            let p = folder.path("vtk/gas.pvd")?;
            write_pvd(&p, &pvd).map_err(io(p))?;
        }
        let packed_bed =
            ramp_end.and_then(|end| analyse_packed_bed(&rows, &row_voidage, end, &b, gas));
        pressure_drop_chart(folder, &rows, b.weight_per_area)?;
        if let Some(end) = ramp_end {
            ramp_chart(folder, &rows, end, b.weight_per_area, packed_bed.as_ref())?;
        }
        if let Some(a) = &packed_bed {
            log_packed_bed(folder, a);
        }
        log_gas_stats(folder, gas.stats);
        let n = rows.len().max(1) as f64;
        Ok(GasMetrics {
            bed: b,
            mean_pressure_drop: rows.iter().map(|r| r.pressure_drop).sum::<f64>() / n,
            series: GasSeries {
                time: rows.iter().map(|r| r.time).collect(),
                inlet_velocity: rows.iter().map(|r| r.velocity).collect(),
                pressure_drop: rows.iter().map(|r| r.pressure_drop).collect(),
                ergun_pressure_drop: rows.iter().map(|r| r.ergun).collect(),
            },
            packed_bed,
            spout,
        })
    }
}

/// Under a jet: closes `series/spout.csv` and reads the spout's metrics from its samples and
/// the bed's pressure drops.
fn close_spout(
    spout: Option<(SpoutRegions, SeriesWriter, Vec<SpoutSample>)>,
    rows: &[BedSample],
    weight_per_area: f64,
) -> Result<Option<SpoutMetrics>> {
    Ok(match spout {
        Some((_, w, samples)) => {
            w.finish()
                .map_err(|e| Error::Run(format!("series/spout.csv: {e}")))?;
            let dp: Vec<f64> = rows.iter().map(|r| r.pressure_drop).collect();
            spout::metrics(&samples, &dp, weight_per_area)
        }
        None => None,
    })
}

/// The run log's line on the spout.
fn log_spout(folder: &RunFolder, m: &SpoutMetrics) {
    folder.log(&format!(
        "spout over {:.2}–{:.2} s: open {:.0} % of the time; bed {:.4} m, spout {:.4} m, \
         fountain {:.4} m; particles rise at {:.3} m/s in the spout and move at {:+.3} m/s \
         in the annulus; ΔP {:.1} Pa = {:.3} W/A",
        m.window_s[0],
        m.window_s[1],
        100.0 * m.open_fraction,
        m.bed_height,
        m.spout_height,
        m.fountain_height,
        m.spout_velocity,
        m.annulus_velocity,
        m.pressure_drop,
        m.pressure_drop_over_weight
    ));
}

/// A ramp's packed and fluidised branches, against Wen–Yu's U_mf and Ergun's at each sample's
/// row voidages.
fn analyse_packed_bed(
    rows: &[BedSample],
    row_voidage: &[Vec<f64>],
    end: f64,
    b: &BedProperties,
    gas: &GasPhase,
) -> Option<RampAnalysis> {
    let s = &gas.solver;
    let u_wy = bed::wen_yu_umf(b.diameter, b.particle_density, s.rho, s.mu, b.gravity);
    let h = s.grid.h[2];
    bed::analyse_ramp(rows, end, b.weight_per_area, u_wy, |i| {
        bed::ergun_umf(
            &row_voidage[i],
            h,
            b.diameter,
            s.rho,
            s.mu,
            b.weight_per_area,
        )
    })
}

/// `plots/pressure_drop.png`: the bed's pressure drop against time, with its weight per area.
fn pressure_drop_chart(folder: &RunFolder, rows: &[BedSample], weight_per_area: f64) -> Result<()> {
    let p = folder.path("plots/pressure_drop.png")?;
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.time, r.pressure_drop)).collect();
    let span = (
        rows.first().map_or(0.0, |r| r.time),
        rows.last().map_or(0.0, |r| r.time),
    );
    line_chart(
        &p,
        "Bed pressure drop",
        "time (s)",
        "pressure drop (Pa)",
        &[
            Series::line("ΔP (inlet − outlet)", pts),
            Series::line(
                "bed weight per area",
                vec![(span.0, weight_per_area), (span.1, weight_per_area)],
            ),
        ],
    )
    .map_err(io(p))
}

/// `plots/pressure_drop_vs_velocity.png`: the ramp's pressure drop against the superficial
/// velocity, with Ergun's, the bed's weight per area and the U_mf of the packed-bed analysis.
fn ramp_chart(
    folder: &RunFolder,
    rows: &[BedSample],
    end: f64,
    weight_per_area: f64,
    packed_bed: Option<&RampAnalysis>,
) -> Result<()> {
    let p = folder.path("plots/pressure_drop_vs_velocity.png")?;
    let ramp: Vec<&BedSample> = rows.iter().filter(|r| r.time <= end).collect();
    let pts: Vec<(f64, f64)> = ramp.iter().map(|r| (r.velocity, r.pressure_drop)).collect();
    let umax = ramp.iter().map(|r| r.velocity).fold(0.0, f64::max);
    // Ergun at the simulated voidage, as far as the bed stays packed (1.2 W/A).
    let ergun: Vec<(f64, f64)> = ramp
        .iter()
        .filter(|r| r.ergun <= 1.2 * weight_per_area)
        .map(|r| (r.velocity, r.ergun))
        .collect();
    let mut series = vec![
        Series::line("Ergun (1952) at the simulated voidage", ergun),
        Series::line(
            "bed weight per area",
            vec![(0.0, weight_per_area), (umax, weight_per_area)],
        ),
        Series::points("ΔP, demx", pts),
    ];
    if let Some(a) = packed_bed {
        let y = 1.1 * weight_per_area;
        series.push(Series::line(
            format!("U_mf from the break {:.3} m/s", a.u_mf_break),
            vec![(a.u_mf_break, 0.0), (a.u_mf_break, y)],
        ));
        series.push(Series::line(
            format!("U_mf Wen–Yu {:.3} m/s", a.u_mf_wen_yu),
            vec![(a.u_mf_wen_yu, 0.0), (a.u_mf_wen_yu, y)],
        ));
    }
    line_chart(
        &p,
        "Pressure drop against superficial velocity",
        "superficial velocity (m/s)",
        "pressure drop (Pa)",
        &series,
    )
    .map_err(io(p))
}

/// The run log's line on the packed bed.
fn log_packed_bed(folder: &RunFolder, a: &RampAnalysis) {
    folder.log(&format!(
        "packed bed: U_mf {:.4} m/s from the break (Wen–Yu {:.4}, Ergun at the simulated \
         voidage {:.4}); plateau {:.2} Pa against W/A {:.2} Pa ({:+.2} %); Ergun within \
         {:.2} % over 0.25–0.9 U_mf",
        a.u_mf_break,
        a.u_mf_wen_yu,
        a.u_mf_ergun,
        a.plateau_pressure_drop,
        a.weight_per_area,
        100.0 * a.plateau_error,
        100.0 * a.max_ergun_deviation
    ));
}

/// The run log's line on the gas's counters and timers.
fn log_gas_stats(folder: &RunFolder, st: GasStats) {
    folder.log(&format!(
        "gas: {} advances, {} steps, {} pressure iterations ({:.1} per step, at most {}), \
         largest residual {:.2e}, {} unconverged; {:.3} s wall",
        st.advances,
        st.steps,
        st.iterations,
        st.iterations as f64 / st.steps.max(1) as f64,
        st.max_iterations,
        st.max_residual,
        st.unconverged,
        st.wall_time
    ));
}

/// The gas fields as VTK ImageData (ASCII), one value per cell.
fn write_vti(w: &mut dyn Write, gas: &GasPhase) -> std::io::Result<()> {
    let s = &gas.solver;
    let g = &s.grid;
    let n = g.n;
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\">"
    )?;
    let extent = format!("0 {} 0 {} 0 {}", n[0], n[1], n[2]);
    writeln!(
        w,
        "  <ImageData WholeExtent=\"{extent}\" Origin=\"{:e} {:e} {:e}\" Spacing=\"{:e} {:e} {:e}\">",
        g.origin[0], g.origin[1], g.origin[2], g.h[0], g.h[1], g.h[2]
    )?;
    writeln!(w, "    <Piece Extent=\"{extent}\">")?;
    writeln!(
        w,
        "      <CellData Scalars=\"voidage\" Vectors=\"velocity\">"
    )?;
    let scalar = |w: &mut dyn Write, name: &str, v: &[f64]| -> std::io::Result<()> {
        writeln!(
            w,
            "        <DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        )?;
        for x in v {
            writeln!(w, "{x:e}")?;
        }
        writeln!(w, "        </DataArray>")
    };
    scalar(w, "voidage", &s.eps)?;
    scalar(w, "pressure", &s.p)?;
    if let Some(t) = &s.turbulence {
        scalar(w, "turbulent_kinetic_energy", &t.k)?;
        scalar(w, "turbulent_dissipation", &t.dissipation)?;
        scalar(w, "turbulent_viscosity", &t.mu_t)?;
    }
    let vel = s.cell_velocity();
    for (name, sup) in [("velocity", false), ("superficial_velocity", true)] {
        writeln!(
            w,
            "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
        )?;
        for (v, e) in vel.iter().zip(&s.eps) {
            let f = if sup { *e } else { 1.0 };
            writeln!(w, "{:e} {:e} {:e}", f * v[0], f * v[1], f * v[2])?;
        }
        writeln!(w, "        </DataArray>")?;
    }
    writeln!(w, "      </CellData>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </ImageData>")?;
    writeln!(w, "</VTKFile>")
}
