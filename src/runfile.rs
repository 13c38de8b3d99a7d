//! The run file `run.h5` (layout in docs/run_file.md), written as
//! `run.h5.partial` and renamed to `run.h5` only when closed, with a root
//! attribute `complete` (1 when the run reached its end time, 0 when it
//! stopped early, with `stop_reason`). A killed process leaves only the
//! `.partial` file: nothing that looks complete.
//!
//! Coupling samples are appended frame by frame to resizable datasets, so
//! the recording keeps up with the run instead of piling up in memory.

use anyhow::Context;
use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, File};
use ndarray::{s, Array1, Array2};
use near_field::coupling_surface::{CouplingSample, CouplingSurface};
use near_field::energy::EnergySeries;
use near_field::run::{PeakRecord, RunStats};
use near_field::sensors::SensorSeries;
use std::path::{Path, PathBuf};

/// Run-file format version.
pub const FORMAT_VERSION: u32 = 1;

/// Write a string attribute.
pub fn str_attr(loc: &hdf5::Location, name: &str, value: &str) -> anyhow::Result<()> {
    let v: VarLenUnicode = value
        .parse()
        .map_err(|e| anyhow::anyhow!("attribute {name}: {e:?}"))?;
    loc.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&v)?;
    Ok(())
}

/// Write a scalar f64 attribute.
pub fn f64_attr(loc: &hdf5::Location, name: &str, value: f64) -> anyhow::Result<()> {
    loc.new_attr::<f64>().create(name)?.write_scalar(&value)?;
    Ok(())
}

fn vec3(v: &[[f64; 3]]) -> Array2<f64> {
    let mut a = Array2::zeros((v.len(), 3));
    for (i, x) in v.iter().enumerate() {
        for k in 0..3 {
            a[(i, k)] = x[k];
        }
    }
    a
}

/// One recorded coupling surface.
struct CouplingWriter {
    time: Dataset,
    traction: Dataset,
    velocity: Dataset,
    displacement: Dataset,
    n_faces: usize,
    frames: usize,
}

/// The run file being written.
pub struct RunFile {
    file: Option<File>,
    partial: PathBuf,
    path: PathBuf,
    coupling: Vec<CouplingWriter>,
}

impl RunFile {
    /// Create `dir/run.h5.partial` with the root attributes.
    pub fn create(dir: &Path, config_toml: &str) -> anyhow::Result<RunFile> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))?;
        let path = dir.join("run.h5");
        let partial = dir.join("run.h5.partial");
        let _ = std::fs::remove_file(&partial);
        let file = File::create(&partial)
            .with_context(|| format!("cannot create {}", partial.display()))?;
        str_attr(&file, "cosim_version", env!("CARGO_PKG_VERSION"))?;
        file.new_attr::<u32>()
            .create("format_version")?
            .write_scalar(&FORMAT_VERSION)?;
        str_attr(&file, "config", config_toml)?;
        str_attr(&file, "created", &now_iso())?;
        Ok(RunFile {
            file: Some(file),
            partial,
            path,
            coupling: Vec::new(),
        })
    }

    fn f(&self) -> &File {
        self.file.as_ref().expect("run file open")
    }

    /// A root attribute.
    pub fn root_f64(&self, name: &str, v: f64) -> anyhow::Result<()> {
        f64_attr(self.f(), name, v)
    }

    /// A root string attribute.
    pub fn root_str(&self, name: &str, v: &str) -> anyhow::Result<()> {
        str_attr(self.f(), name, v)
    }

    /// `/coupling/<name>` geometry and empty resizable series.
    pub fn begin_coupling(
        &mut self,
        surfaces: &[CouplingSurface],
        lambda: f64,
        mu: f64,
        rho: f64,
    ) -> anyhow::Result<()> {
        let g = self.f().create_group("coupling")?;
        for s in surfaces {
            let sg = g.create_group(&s.name)?;
            f64_attr(&sg, "radius", s.radius)?;
            f64_attr(&sg, "lambda", lambda)?;
            f64_attr(&sg, "mu", mu)?;
            f64_attr(&sg, "rho", rho)?;
            str_attr(&sg, "symmetry", "sector")?;
            sg.new_dataset_builder()
                .with_data(&vec3(&s.centroid))
                .create("centroid")?;
            sg.new_dataset_builder()
                .with_data(&vec3(&s.normal))
                .create("normal")?;
            sg.new_dataset_builder()
                .with_data(&Array1::from(s.area.clone()))
                .create("area")?;
            let nf = s.n_faces();
            let mk3 = |name: &str| -> anyhow::Result<Dataset> {
                Ok(sg
                    .new_dataset::<f64>()
                    .chunk((1, nf.max(1), 3))
                    .shape([
                        hdf5::Extent::resizable(0),
                        hdf5::Extent::fixed(nf),
                        hdf5::Extent::fixed(3),
                    ])
                    .create(name)?)
            };
            let time = sg
                .new_dataset::<f64>()
                .chunk((256,))
                .shape(hdf5::Extent::resizable(0))
                .create("time")?;
            self.coupling.push(CouplingWriter {
                time,
                traction: mk3("traction")?,
                velocity: mk3("velocity")?,
                displacement: mk3("displacement")?,
                n_faces: nf,
                frames: 0,
            });
        }
        Ok(())
    }

    /// Append one coupling sample to surface `k`.
    pub fn append_coupling(
        &mut self,
        k: usize,
        time: f64,
        s: &CouplingSample,
    ) -> anyhow::Result<()> {
        let w = &mut self.coupling[k];
        let t = w.frames;
        w.time.resize((t + 1,))?;
        w.time.write_slice(&[time], t..t + 1)?;
        for (ds, data) in [
            (&w.traction, &s.traction),
            (&w.velocity, &s.velocity),
            (&w.displacement, &s.displacement),
        ] {
            ds.resize((t + 1, w.n_faces, 3))?;
            ds.write_slice(&vec3(data), s![t, .., ..])?;
        }
        w.frames += 1;
        Ok(())
    }

    /// `/mesh`.
    pub fn write_mesh(
        &self,
        nodes: &[[f64; 3]],
        tets: &[[u32; 4]],
        material: &[u8],
    ) -> anyhow::Result<()> {
        let g = self.f().create_group("mesh")?;
        g.new_dataset_builder()
            .with_data(&vec3(nodes))
            .create("nodes")?;
        let mut t = Array2::<u32>::zeros((tets.len(), 4));
        for (i, x) in tets.iter().enumerate() {
            for k in 0..4 {
                t[(i, k)] = x[k];
            }
        }
        g.new_dataset_builder().with_data(&t).create("tets")?;
        g.new_dataset_builder()
            .with_data(&Array1::from(material.to_vec()))
            .create("material")?;
        str_attr(&g, "material_codes", "0 target, 1 impactor")?;
        Ok(())
    }

    /// `/sensors/<name>`.
    pub fn write_sensors(&self, sensors: &[SensorSeries]) -> anyhow::Result<()> {
        let g = self.f().create_group("sensors")?;
        for s in sensors {
            let sg = g.create_group(&s.name)?;
            sg.new_attr::<f64>()
                .shape(3)
                .create("position")?
                .write(&Array1::from(s.position.to_vec()))?;
            str_attr(
                &sg,
                "units",
                "time s, acc m/s^2, vel m/s, disp m, pressure Pa (compression positive)",
            )?;
            sg.new_dataset_builder()
                .with_data(&Array1::from(s.time.clone()))
                .create("time")?;
            sg.new_dataset_builder()
                .with_data(&vec3(&s.acc))
                .create("acc")?;
            sg.new_dataset_builder()
                .with_data(&vec3(&s.vel))
                .create("vel")?;
            sg.new_dataset_builder()
                .with_data(&vec3(&s.disp))
                .create("disp")?;
            sg.new_dataset_builder()
                .with_data(&Array1::from(s.pressure.clone()))
                .create("pressure")?;
        }
        Ok(())
    }

    /// `/peak`.
    pub fn write_peak(&self, p: &PeakRecord) -> anyhow::Result<()> {
        let g = self.f().create_group("peak")?;
        g.new_dataset_builder()
            .with_data(&vec3(&p.centroid))
            .create("centroid")?;
        g.new_dataset_builder()
            .with_data(&Array1::from(p.distance.clone()))
            .create("distance")?;
        g.new_dataset_builder()
            .with_data(&Array1::from(p.pressure.clone()))
            .create("pressure")?;
        g.new_dataset_builder()
            .with_data(&Array1::from(p.crush_strain.clone()))
            .create("crush_strain")?;
        let y: Vec<u8> = p.yielded.iter().map(|&b| b as u8).collect();
        g.new_dataset_builder()
            .with_data(&Array1::from(y))
            .create("yielded")?;
        Ok(())
    }

    /// `/energy`.
    pub fn write_energy(&self, e: &EnergySeries) -> anyhow::Result<()> {
        let g = self.f().create_group("energy")?;
        let col = |f: &dyn Fn(&near_field::energy::EnergyLedger) -> f64| {
            Array1::from(e.values.iter().map(f).collect::<Vec<_>>())
        };
        g.new_dataset_builder()
            .with_data(&Array1::from(e.time.clone()))
            .create("time")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.kinetic))
            .create("kinetic")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.internal))
            .create("internal")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.viscous))
            .create("viscous")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.contact))
            .create("contact")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.friction_dissipated))
            .create("friction_dissipated")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.debris_dissipated))
            .create("debris_dissipated")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.dashpot_dissipated))
            .create("dashpot_dissipated")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.gravity_work))
            .create("gravity_work")?;
        g.new_dataset_builder()
            .with_data(&col(&|l| l.total()))
            .create("total")?;
        Ok(())
    }

    /// `/stats` as a JSON attribute on the root (`stats`).
    pub fn write_stats(&self, stats: &RunStats) -> anyhow::Result<()> {
        self.root_str("stats", &serde_json::to_string_pretty(stats)?)
    }

    /// Close: mark complete or not, flush, rename to `run.h5`.
    pub fn finish(mut self, complete: bool, stop_reason: &str) -> anyhow::Result<PathBuf> {
        {
            let f = self.f();
            f.new_attr::<u8>()
                .create("complete")?
                .write_scalar(&(complete as u8))?;
            str_attr(f, "stop_reason", stop_reason)?;
            f.flush()?;
        }
        let file = self.file.take().expect("open");
        file.close()?;
        std::fs::rename(&self.partial, &self.path).with_context(|| {
            format!(
                "renaming {} to {}",
                self.partial.display(),
                self.path.display()
            )
        })?;
        Ok(self.path.clone())
    }
}

/// Current UTC time as ISO 8601 (from the system clock, no time zone crate).
pub fn now_iso() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let days = secs / 86400;
    let rem = secs % 86400;
    // Civil from days (Howard Hinnant's algorithm, public domain description).
    let z = days as i64 + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem % 3600) / 60,
        rem % 60
    )
}
