//! The gas's outputs in a run folder, beside the particles': `series/gas.csv` (inlet velocity,
//! bed pressure drop, mean voidage, the pressure solver's iterations and residual), the gas
//! fields at every particle snapshot as VTK image data (`vtk/gas_STEP.vti`, cell data: voidage,
//! pressure, velocity, superficial velocity; `vtk/gas.pvd`), and PNG charts of the pressure drop
//! against time and against the inlet velocity (`plots/`).

use std::io::Write;
use std::path::PathBuf;

use super::coupling::GasPhase;
use crate::case::Case;
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;
use crate::io::series::SeriesWriter;
use crate::io::vtk::write_pvd;
use crate::plot::{line_chart, Series};
use crate::run_folder::RunFolder;

/// The columns of `series/gas.csv`.
pub const COLUMNS: [&str; 7] = [
    "time",
    "inlet_velocity",
    "pressure_drop",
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
    pvd: Vec<(f64, String)>,
    /// (time, inlet velocity, pressure drop) of every row.
    rows: Vec<(f64, f64, f64)>,
    last_snapshot: Option<u64>,
    ramp: bool,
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
        Ok(GasRecorder {
            folder,
            series_every: every(case.file.output.series_interval),
            snapshot_every: (case.file.output.snapshot_interval > 0.0)
                .then(|| every(case.file.output.snapshot_interval)),
            vtk: case.file.output.vtk,
            series,
            pvd: Vec::new(),
            rows: Vec::new(),
            last_snapshot: None,
            ramp: case
                .file
                .gas
                .as_ref()
                .is_some_and(|g| g.inlet.ramp.is_some()),
        })
    }

    /// Records the gas at particle step `step` (time `time`) if due, or if `last`.
    pub fn record(&mut self, gas: &GasPhase, step: u64, time: f64, last: bool) -> Result<()> {
        let s = &gas.solver;
        if step.is_multiple_of(self.series_every) || last {
            let dp = s.pressure_drop();
            let eps = s.eps.iter().sum::<f64>() / s.eps.len() as f64;
            let u = gas.inlet_velocity();
            self.series
                .row(&[
                    time,
                    u,
                    dp,
                    eps,
                    s.last.iterations as f64,
                    s.last.residual,
                    gas.stats.steps as f64,
                ])
                .map_err(|e| Error::Run(format!("writing series/gas.csv: {e}")))?;
            self.rows.push((time, u, dp));
        }
        let snap_due = match self.snapshot_every {
            Some(k) => step.is_multiple_of(k),
            None => step == 0,
        };
        if self.vtk && (snap_due || last) && self.last_snapshot != Some(step) {
            let rel = format!("gas_{step:09}.vti");
            let p = self.folder.path(&format!("vtk/{rel}"))?;
            write_atomic(&p, |w| write_vti(w, gas)).map_err(io(p))?;
            self.pvd.push((time, rel));
            self.last_snapshot = Some(step);
        }
        Ok(())
    }

    /// Closes the series and writes the collection and the charts.
    pub fn finish(self, gas: &GasPhase) -> Result<()> {
        self.series
            .finish()
            .map_err(|e| Error::Run(format!("series/gas.csv: {e}")))?;
        if self.vtk && !self.pvd.is_empty() {
            let p = self.folder.path("vtk/gas.pvd")?;
            write_pvd(&p, &self.pvd).map_err(io(p))?;
        }
        let p = self.folder.path("plots/pressure_drop.png")?;
        let pts: Vec<(f64, f64)> = self.rows.iter().map(|r| (r.0, r.2)).collect();
        line_chart(
            &p,
            "Bed pressure drop",
            "time (s)",
            "pressure drop (Pa)",
            &[Series::line("ΔP (inlet − outlet)", pts)],
        )
        .map_err(io(p))?;
        if self.ramp {
            let p = self.folder.path("plots/pressure_drop_vs_velocity.png")?;
            let pts: Vec<(f64, f64)> = self.rows.iter().map(|r| (r.1, r.2)).collect();
            line_chart(
                &p,
                "Pressure drop against superficial velocity",
                "superficial velocity (m/s)",
                "pressure drop (Pa)",
                &[Series::points("ΔP", pts)],
            )
            .map_err(io(p))?;
        }
        let st = gas.stats;
        self.folder.log(&format!(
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
        Ok(())
    }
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
