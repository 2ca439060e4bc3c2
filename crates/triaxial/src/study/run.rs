//! The study folder and the runner: one genesis per genesis key, one test per case, each result
//! in its own file, an index over them.
//!
//! ```text
//! <folder>/study.json           the study (name, file text, plan: every case's spec)
//! <folder>/genesis/<gkey>.h5    a specimen at the end of genesis (triaxial::io::save_specimen)
//! <folder>/genesis/<gkey>.json  its record (status, grains, porosity, seconds, error)
//! <folder>/cases/<key>.h5       the test (triaxial::io::save_test)
//! <folder>/cases/<key>.json     its record (CaseRecord: inputs, status, porosity, M_r per cycle)
//! <folder>/index.csv, index.json  one row per case of the plan
//! ```
//!
//! Every file is written atomically, the record last: a case is finished when its record says
//! `done`; one killed mid-run has no record and runs again; one that failed has a `failed`
//! record with the error and runs again on the next run. The test always starts from the
//! genesis file, so a case's bits do not depend on which process made its genesis, or when.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use std::sync::Mutex;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{Error, Result};
use crate::genesis::{RunOptions, StageProgress, genesis_observed};
use crate::io::{load_specimen, save_specimen, save_test};
use crate::study::spec::{Case, FORMAT, Plan, StudySpec};
use crate::test::triaxial_test_observed;

/// A case's (or a genesis's) state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Finished; its file holds the result.
    Done,
    /// Failed with an error (recorded); runs again on the next run.
    Failed,
    /// Not run yet, or interrupted (no record).
    Pending,
}

impl Status {
    /// `done`, `failed` or `pending`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Done => "done",
            Status::Failed => "failed",
            Status::Pending => "pending",
        }
    }
}

/// The per-cycle figures kept in a case record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleSummary {
    /// The cycle's target (axial strain, or deviator stress in Pa).
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub target: f64,
    /// M_r (Pa).
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub resilient_modulus: f64,
    /// The initial-unloading tangent (Pa).
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub unloading_tangent: f64,
    /// q at the peak (Pa).
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub deviator_peak: f64,
    /// Recoverable strain.
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub recoverable_strain: f64,
}

/// The record of a genesis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisRecord {
    /// The genesis key.
    pub key: String,
    /// Done or failed.
    pub status: Status,
    /// The error (failed).
    pub error: Option<String>,
    /// Grains.
    pub grains: usize,
    /// Porosity at the end of genesis (three spheres).
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub porosity: f64,
    /// Grid balls (0: no grid).
    pub grid_balls: usize,
    /// Model cycles.
    pub cycles: u64,
    /// Wall-clock seconds.
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub seconds: f64,
}

/// The record of a case: inputs, status and results (a row of the index).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    /// The case key.
    pub key: String,
    /// Its genesis key.
    pub genesis_key: String,
    /// The axis values.
    pub axes: BTreeMap<String, Value>,
    /// Done, failed or pending.
    pub status: Status,
    /// The error, for a failed case (a failed genesis fails its cases).
    pub error: Option<String>,
    /// True when the specimen holds a grid.
    pub grid: bool,
    /// σ_c (Pa).
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub confinement: f64,
    /// Suction (Pa), 0 when dry.
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub suction: f64,
    /// Grains.
    pub grains: usize,
    /// Porosity at the end of genesis.
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub genesis_porosity: f64,
    /// Porosity at the start of the test (after moisture and consolidation): the porosity the
    /// gain factors are matched at.
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub porosity: f64,
    /// Wet contacts.
    pub wet_contacts: usize,
    /// Per cycle.
    pub cycles: Vec<CycleSummary>,
    /// Seconds of the genesis (shared by the cases of one genesis).
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub genesis_seconds: f64,
    /// Seconds of the test.
    #[serde(deserialize_with = "crate::study::nan::de")]
    pub test_seconds: f64,
}

impl CaseRecord {
    fn pending(c: &Case) -> Self {
        CaseRecord {
            key: c.key.clone(),
            genesis_key: c.genesis_key.clone(),
            axes: c.axes.clone(),
            status: Status::Pending,
            error: None,
            grid: c.spec.grid.is_some(),
            confinement: c.spec.test.confinement,
            suction: c.spec.moisture.as_ref().map(|m| m.suction).unwrap_or(0.0),
            grains: 0,
            genesis_porosity: f64::NAN,
            porosity: f64::NAN,
            wet_contacts: 0,
            cycles: Vec::new(),
            genesis_seconds: 0.0,
            test_seconds: 0.0,
        }
    }
}

/// What `study.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Stamp {
    format: String,
    name: String,
    plan: Plan,
}

/// A study folder.
#[derive(Debug, Clone)]
pub struct StudyDir {
    /// The folder.
    pub path: PathBuf,
    /// The plan the folder runs.
    pub plan: Plan,
}

fn file_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::File {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(v).map_err(|e| file_err(path, e))?;
    dem_core::write_atomic(path, text.as_bytes())?;
    Ok(())
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Option<T>> {
    match std::fs::read_to_string(path) {
        Ok(t) => serde_json::from_str(&t)
            .map(Some)
            .map_err(|e| file_err(path, format!("not a study record: {e}"))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(file_err(path, e)),
    }
}

/// Events of a run, for progress bars.
#[derive(Debug, Clone)]
pub enum Event<'a> {
    /// Work found: geneses and cases to run, and how many cases were already done.
    Start {
        /// Geneses to run.
        geneses: usize,
        /// Cases to run.
        cases: usize,
        /// Cases skipped (done).
        done: usize,
    },
    /// A genesis finished (or failed).
    Genesis(&'a GenesisRecord),
    /// A case finished (or failed).
    Case(&'a CaseRecord),
}

/// Options of [`StudyDir::run`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyRunOptions {
    /// Cases run at once (default: the cores).
    pub workers: usize,
    /// Engine threads per case (default 1; results do not depend on it).
    pub threads_per_case: usize,
}

impl Default for StudyRunOptions {
    fn default() -> Self {
        StudyRunOptions {
            workers: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
            threads_per_case: 1,
        }
    }
}

/// What [`StudyDir::pending_case`] found: a case still to run, or the record of a done one.
enum Pending<'a> {
    Case(&'a Case),
    Done(CaseRecord),
}

impl StudyDir {
    /// Prepares `folder` for a study: creates it and writes `study.json`; a folder that already
    /// holds this study (by name) is reused — its finished cases count — and its plan replaced.
    ///
    /// # Errors
    /// [`Error::File`] when the folder holds another study (another name), is not a study
    /// folder but not empty, or cannot be written.
    pub fn prepare(folder: &Path, plan: &Plan) -> Result<Self> {
        let stamp_path = folder.join("study.json");
        if folder.exists() {
            match read_json::<Value>(&stamp_path) {
                Ok(Some(v)) => {
                    let name = v.get("name").and_then(Value::as_str).unwrap_or("");
                    if name != plan.study.name {
                        return Err(file_err(
                            folder,
                            format!(
                                "this folder holds the study {name:?}, not {:?}: give another output folder (--out) or remove it",
                                plan.study.name
                            ),
                        ));
                    }
                    let format = v.get("format").and_then(Value::as_str).unwrap_or("");
                    if format != FORMAT {
                        return Err(file_err(
                            folder,
                            format!(
                                "written by study format {format:?}, this pavegrid reads {FORMAT:?}: give another output folder"
                            ),
                        ));
                    }
                }
                Ok(None) => {
                    let non_empty = std::fs::read_dir(folder)
                        .map_err(|e| file_err(folder, e))?
                        .next()
                        .is_some();
                    if non_empty {
                        return Err(file_err(
                            folder,
                            "not a study folder (no study.json) and not empty: give another output folder",
                        ));
                    }
                }
                Err(_) => {
                    return Err(file_err(
                        &stamp_path,
                        "unreadable study stamp: give another output folder or remove it",
                    ));
                }
            }
        }
        for sub in ["genesis", "cases"] {
            std::fs::create_dir_all(folder.join(sub)).map_err(|e| file_err(folder, e))?;
        }
        write_json(
            &stamp_path,
            &Stamp {
                format: FORMAT.into(),
                name: plan.study.name.clone(),
                plan: plan.clone(),
            },
        )?;
        Ok(StudyDir {
            path: folder.to_path_buf(),
            plan: plan.clone(),
        })
    }

    /// Reads the study folder `folder` (its `study.json`).
    ///
    /// # Errors
    /// [`Error::File`] when it is not a study folder.
    pub fn open(folder: &Path) -> Result<Self> {
        let stamp_path = folder.join("study.json");
        let stamp: Stamp = read_json(&stamp_path)?
            .ok_or_else(|| file_err(folder, "not a study folder (no study.json)"))?;
        if stamp.format != FORMAT {
            return Err(file_err(
                folder,
                format!("study format {:?}, expected {FORMAT:?}", stamp.format),
            ));
        }
        Ok(StudyDir {
            path: folder.to_path_buf(),
            plan: stamp.plan,
        })
    }

    /// Plans `study` (its file in `dir`) and prepares `folder`.
    ///
    /// # Errors
    /// As [`StudySpec::plan`] and [`StudyDir::prepare`].
    pub fn create(study: &StudySpec, dir: Option<&Path>, folder: &Path) -> Result<Self> {
        let plan = study.plan(dir)?;
        Self::prepare(folder, &plan)
    }

    /// Resolves a study named on a command line ([`StudyArg::locate`]): a study folder is opened
    /// as it is (`out` omitted or the same folder), a study file or shipped study is planned and
    /// its folder prepared: `out`, else [`StudyArg::default_folder`].
    ///
    /// # Errors
    /// As [`StudyArg::locate`] and [`StudyDir::create`]; [`Error::InvalidParameter`] (`out`) for
    /// a study folder with another `out`.
    pub fn resolve(study: &str, out: Option<&Path>) -> Result<Self> {
        match StudyArg::locate(study)? {
            StudyArg::Folder(p) => match out {
                Some(o) if !same_folder(o, &p) => Err(Error::invalid(
                    "out",
                    o.display(),
                    format!(
                        "a study folder ({}) runs in place: leave out the output folder, or name the study file",
                        p.display()
                    ),
                )),
                _ => Self::open(&p),
            },
            StudyArg::Spec { spec, base_dir } => {
                let folder = out
                    .map(Path::to_path_buf)
                    .unwrap_or_else(|| StudyArg::default_folder(&spec));
                Self::create(&spec, base_dir.as_deref(), &folder)
            }
        }
    }

    /// The genesis file of a genesis key.
    pub fn genesis_file(&self, gkey: &str) -> PathBuf {
        self.path.join("genesis").join(format!("{gkey}.h5"))
    }

    /// The test file of a case.
    pub fn case_file(&self, key: &str) -> PathBuf {
        self.path.join("cases").join(format!("{key}.h5"))
    }

    fn genesis_record_path(&self, gkey: &str) -> PathBuf {
        self.path.join("genesis").join(format!("{gkey}.json"))
    }

    fn case_record_path(&self, key: &str) -> PathBuf {
        self.path.join("cases").join(format!("{key}.json"))
    }

    /// The genesis record, if one was written.
    ///
    /// # Errors
    /// An unreadable record.
    pub fn genesis_record(&self, gkey: &str) -> Result<Option<GenesisRecord>> {
        read_json(&self.genesis_record_path(gkey))
    }

    /// The case record, if one was written.
    ///
    /// # Errors
    /// An unreadable record.
    pub fn case_record(&self, key: &str) -> Result<Option<CaseRecord>> {
        read_json(&self.case_record_path(key))
    }

    fn genesis_done(&self, gkey: &str) -> Result<bool> {
        Ok(self
            .genesis_record(gkey)?
            .is_some_and(|r| r.status == Status::Done)
            && self.genesis_file(gkey).exists())
    }

    fn case_done(&self, key: &str) -> Result<bool> {
        Ok(self
            .case_record(key)?
            .is_some_and(|r| r.status == Status::Done)
            && self.case_file(key).exists())
    }

    /// The genesis keys whose genesis is not done and that some unfinished case needs.
    ///
    /// # Errors
    /// An unreadable record.
    pub fn pending_geneses(&self) -> Result<Vec<String>> {
        let mut out = Vec::new();
        for (g, _) in self.plan.geneses() {
            let needed = self
                .plan
                .cases
                .iter()
                .filter(|c| c.genesis_key == g)
                .try_fold(false, |acc, c| {
                    Ok::<_, Error>(acc || !self.case_done(&c.key)?)
                })?;
            if needed && !self.genesis_done(g)? {
                out.push(g.to_string());
            }
        }
        Ok(out)
    }

    /// The case keys not done.
    ///
    /// # Errors
    /// An unreadable record.
    pub fn pending_cases(&self) -> Result<Vec<String>> {
        let mut out = Vec::new();
        for c in &self.plan.cases {
            if !self.case_done(&c.key)? {
                out.push(c.key.clone());
            }
        }
        Ok(out)
    }

    /// Runs one genesis (skipped when done) and writes its file and record. A failure is
    /// recorded (and returned as a `failed` record, not an error); a stop by `observer` writes
    /// nothing and returns [`Error::Stopped`].
    ///
    /// # Errors
    /// An unknown key, [`Error::Stopped`], a record that cannot be written.
    pub fn run_genesis(
        &self,
        gkey: &str,
        threads: usize,
        observer: &mut (dyn FnMut(&StageProgress) -> bool + Send),
    ) -> Result<GenesisRecord> {
        if self.genesis_done(gkey)? {
            return self.genesis_record(gkey)?.ok_or_else(|| {
                Error::invalid("genesis key", gkey, "its record vanished while reading")
            });
        }
        let case = self
            .plan
            .cases
            .iter()
            .find(|c| c.genesis_key == gkey)
            .ok_or_else(|| Error::invalid("genesis key", gkey, "not a genesis of this study"))?;
        let mut spec = case.spec.clone();
        spec.name = gkey.to_string();
        let t0 = Instant::now();
        let options = RunOptions {
            threads: Some(threads.max(1)),
        };
        let result = genesis_observed(&spec, &options, observer);
        let seconds = t0.elapsed().as_secs_f64();
        let record = match result {
            Ok(s) => match save_specimen(&s, &self.genesis_file(gkey)) {
                Ok(()) => GenesisRecord {
                    key: gkey.into(),
                    status: Status::Done,
                    error: None,
                    grains: s.report.grains,
                    porosity: s.report.porosity,
                    grid_balls: s.report.grid_balls,
                    cycles: s.report.cycles,
                    seconds,
                },
                Err(e) => failed_genesis(gkey, &e, seconds),
            },
            Err((e @ Error::Stopped { .. }, _)) => return Err(e),
            Err((e, _)) => failed_genesis(gkey, &e, seconds),
        };
        write_json(&self.genesis_record_path(gkey), &record)?;
        Ok(record)
    }

    /// The case of `key` when it still has to run, else its record (a done case is skipped).
    ///
    /// # Errors
    /// An unknown key, a record that cannot be read.
    fn pending_case(&self, key: &str) -> Result<Pending<'_>> {
        let case = self
            .plan
            .case(key)
            .ok_or_else(|| Error::invalid("case key", key, "not a case of this study"))?;
        if !self.case_done(key)? {
            return Ok(Pending::Case(case));
        }
        self.labelled_record(case)?
            .map(Pending::Done)
            .ok_or_else(|| Error::invalid("case key", key, "its record vanished while reading"))
    }

    /// The record of `case`, labelled with this plan's axes: a record written under another plan
    /// of this study (same key, so the same inputs, e.g. before an axis was added) keeps its
    /// results and takes this plan's axis names and values, so gain factors group it with the
    /// cases run under this plan.
    fn labelled_record(&self, case: &Case) -> Result<Option<CaseRecord>> {
        Ok(self.case_record(&case.key)?.map(|mut r| {
            r.axes.clone_from(&case.axes);
            r
        }))
    }

    /// Runs one case (skipped when done): loads its genesis (running it first when it is not
    /// done), applies the case's moisture and test, writes the test file and the record. A
    /// failure is recorded and returned as a `failed` record; a stop returns [`Error::Stopped`]
    /// with nothing written.
    ///
    /// # Errors
    /// An unknown key, [`Error::Stopped`], a record that cannot be written.
    pub fn run_case(
        &self,
        key: &str,
        threads: usize,
        observer: &mut (dyn FnMut(&StageProgress) -> bool + Send),
    ) -> Result<CaseRecord> {
        let case = match self.pending_case(key)? {
            Pending::Case(c) => c,
            Pending::Done(record) => return Ok(record),
        };
        let mut record = CaseRecord::pending(case);
        let g = self.run_genesis(&case.genesis_key, threads, observer)?;
        record.genesis_seconds = g.seconds;
        record.grains = g.grains;
        record.genesis_porosity = g.porosity;
        if g.status != Status::Done {
            record.status = Status::Failed;
            record.error = Some(format!(
                "genesis {} failed: {}",
                g.key,
                g.error.unwrap_or_default()
            ));
            write_json(&self.case_record_path(key), &record)?;
            return Ok(record);
        }
        let t0 = Instant::now();
        let outcome = (|| -> Result<_> {
            let mut specimen = load_specimen(&self.genesis_file(&case.genesis_key))?;
            specimen.model.set_threads(Some(threads.max(1)))?;
            specimen.spec = case.spec.clone();
            let r = triaxial_test_observed(&mut specimen, observer)?;
            save_test(&specimen, &r, &self.case_file(key))?;
            Ok(r)
        })();
        record.test_seconds = t0.elapsed().as_secs_f64();
        match outcome {
            Ok(r) => {
                record.status = Status::Done;
                record.porosity = r.initial_porosity;
                record.wet_contacts = r.wet_contacts;
                record.cycles = r
                    .cycles
                    .iter()
                    .map(|c| CycleSummary {
                        target: c.target,
                        resilient_modulus: c.resilient_modulus,
                        unloading_tangent: c.unloading_tangent,
                        deviator_peak: c.deviator_peak,
                        recoverable_strain: c.recoverable_strain,
                    })
                    .collect();
            }
            Err(e @ Error::Stopped { .. }) => return Err(e),
            Err(e) => {
                record.status = Status::Failed;
                record.error = Some(e.to_string());
            }
        }
        write_json(&self.case_record_path(key), &record)?;
        Ok(record)
    }

    /// Records a case as failed with `message` (for a runner whose task died outside the case,
    /// e.g. a Dask worker lost more often than the scheduler allows); a done case is left alone.
    ///
    /// # Errors
    /// An unknown key, a record that cannot be written.
    pub fn record_failure(&self, key: &str, message: &str) -> Result<CaseRecord> {
        let case = match self.pending_case(key)? {
            Pending::Case(c) => c,
            Pending::Done(record) => return Ok(record),
        };
        let mut record = CaseRecord::pending(case);
        record.status = Status::Failed;
        record.error = Some(message.to_string());
        write_json(&self.case_record_path(key), &record)?;
        Ok(record)
    }

    /// The index: one record per case of the plan (pending where no record was written).
    ///
    /// # Errors
    /// An unreadable record.
    pub fn records(&self) -> Result<Vec<CaseRecord>> {
        self.plan
            .cases
            .iter()
            .map(|c| {
                Ok(match self.labelled_record(c)? {
                    Some(r) if r.status != Status::Done || self.case_file(&c.key).exists() => r,
                    _ => CaseRecord::pending(c),
                })
            })
            .collect()
    }

    /// Writes `index.csv` and `index.json` and returns the records.
    ///
    /// # Errors
    /// An unreadable record, a file that cannot be written.
    pub fn write_index(&self) -> Result<Vec<CaseRecord>> {
        let records = self.records()?;
        write_json(&self.path.join("index.json"), &records)?;
        dem_core::write_atomic(
            &self.path.join("index.csv"),
            index_csv(&self.plan, &records).as_bytes(),
        )?;
        Ok(records)
    }

    /// The gain factors of `records` by the plan's gain settings ([`crate::study::gain`]), written
    /// to `gain.csv` and `gain.json`.
    ///
    /// # Errors
    /// A file that cannot be written.
    pub fn write_gain(&self, records: &[CaseRecord]) -> Result<Vec<crate::study::GainRow>> {
        let rows = crate::study::gain_factors(records, &self.plan.study.gain);
        dem_core::write_atomic(
            &self.path.join("gain.csv"),
            crate::study::gain_csv(&rows).as_bytes(),
        )?;
        write_json(&self.path.join("gain.json"), &rows)?;
        Ok(rows)
    }

    /// The modulus-model fits of `records` ([`crate::study::fit_records`]), written to
    /// `fit.json`.
    ///
    /// # Errors
    /// A file that cannot be written.
    pub fn write_fits(&self, records: &[CaseRecord]) -> Result<Vec<crate::study::SideFit>> {
        let fits = crate::study::fit_records(records);
        write_json(&self.path.join("fit.json"), &fits)?;
        Ok(fits)
    }

    /// Runs every pending genesis, then every pending case, on `options.workers` threads,
    /// calling `on_event` as each ends; writes the index at the end (also when stopped).
    /// `stop()` returning true stops the running stages within one check interval (it is asked
    /// at every check of every running stage); finished work is kept.
    ///
    /// # Errors
    /// [`Error::Stopped`] when stopped; a record or the index that cannot be written.
    pub fn run(
        &self,
        options: &StudyRunOptions,
        stop: &(dyn Fn() -> bool + Sync),
        on_event: &mut (dyn FnMut(Event<'_>) + Send),
    ) -> Result<Vec<CaseRecord>> {
        let geneses = self.pending_geneses()?;
        let cases = self.pending_cases()?;
        on_event(Event::Start {
            geneses: geneses.len(),
            cases: cases.len(),
            done: self.plan.cases.len() - cases.len(),
        });
        let on_event = Mutex::new(on_event);
        let workers = options.workers.max(1);
        let threads = options.threads_per_case.max(1);
        let stopped = AtomicBool::new(false);
        let first_error: Mutex<Option<Error>> = Mutex::new(None);
        let run_queue = |keys: &[String], genesis: bool| {
            let next = std::sync::atomic::AtomicUsize::new(0);
            std::thread::scope(|s| {
                for _ in 0..workers.min(keys.len()) {
                    s.spawn(|| {
                        loop {
                            if stop() || stopped.load(Ordering::Relaxed) {
                                return;
                            }
                            let i = next.fetch_add(1, Ordering::Relaxed);
                            let Some(key) = keys.get(i) else { return };
                            let mut observer = |_: &StageProgress| !stop();
                            let res = if genesis {
                                self.run_genesis(key, threads, &mut observer).map(|r| {
                                    (on_event.lock().expect("event lock"))(Event::Genesis(&r))
                                })
                            } else {
                                self.run_case(key, threads, &mut observer).map(|r| {
                                    (on_event.lock().expect("event lock"))(Event::Case(&r))
                                })
                            };
                            if let Err(e) = res {
                                stopped.store(true, Ordering::Relaxed);
                                let mut slot = first_error.lock().expect("error lock");
                                if slot.is_none() {
                                    *slot = Some(e);
                                }
                                return;
                            }
                        }
                    });
                }
            });
        };
        run_queue(&geneses, true);
        if !stopped.load(Ordering::Relaxed) && !stop() {
            run_queue(&cases, false);
        }
        let records = self.write_index()?;
        if let Some(e) = first_error.into_inner().expect("error lock") {
            return Err(e);
        }
        if stop() {
            return Err(Error::Stopped {
                stage: "study".into(),
                cycle: 0,
            });
        }
        Ok(records)
    }
}

fn failed_genesis(gkey: &str, e: &Error, seconds: f64) -> GenesisRecord {
    GenesisRecord {
        key: gkey.into(),
        status: Status::Failed,
        error: Some(e.to_string()),
        grains: 0,
        porosity: f64::NAN,
        grid_balls: 0,
        cycles: 0,
        seconds,
    }
}

fn csv_cell(v: &Value) -> String {
    let s = match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        other => other.to_string(),
    };
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

fn num(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        format!("{v:e}")
    }
}

/// The index as CSV: key, genesis key, the axes (one column each), status, grid, confinement,
/// suction, grains, porosities, wet contacts, M_r and the tangent per cycle (MPa), seconds,
/// error.
pub fn index_csv(plan: &Plan, records: &[CaseRecord]) -> String {
    let axes: Vec<String> = plan.study.axis_keys();
    let n_cycles = records.iter().map(|r| r.cycles.len()).max().unwrap_or(0);
    let mut head: Vec<String> = vec!["key".into(), "genesis_key".into()];
    head.extend(axes.iter().map(|a| a.to_string()));
    head.extend(
        [
            "status",
            "grid",
            "confinement_pa",
            "suction_pa",
            "grains",
            "genesis_porosity",
            "porosity",
            "wet_contacts",
        ]
        .map(String::from),
    );
    for k in 1..=n_cycles {
        head.push(format!("mr_{k}_mpa"));
        head.push(format!("tangent_{k}_mpa"));
    }
    head.extend(["genesis_seconds", "test_seconds", "error"].map(String::from));
    let mut out = head.join(",");
    out.push('\n');
    for r in records {
        let mut row: Vec<String> = vec![r.key.clone(), r.genesis_key.clone()];
        row.extend(
            axes.iter()
                .map(|a| r.axes.get(a).map(csv_cell).unwrap_or_default()),
        );
        row.push(r.status.as_str().into());
        row.push(r.grid.to_string());
        row.push(num(r.confinement));
        row.push(num(r.suction));
        row.push(r.grains.to_string());
        row.push(num(r.genesis_porosity));
        row.push(num(r.porosity));
        row.push(r.wet_contacts.to_string());
        for k in 0..n_cycles {
            match r.cycles.get(k) {
                Some(c) => {
                    row.push(num(c.resilient_modulus / 1e6));
                    row.push(num(c.unloading_tangent / 1e6));
                }
                None => {
                    row.push(String::new());
                    row.push(String::new());
                }
            }
        }
        row.push(num(r.genesis_seconds));
        row.push(num(r.test_seconds));
        row.push(csv_cell(
            &r.error.clone().map(Value::String).unwrap_or(Value::Null),
        ));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// True when `a` and `b` name the same folder (as written, or once resolved).
fn same_folder(a: &Path, b: &Path) -> bool {
    a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// What a study argument of a command line names, by one rule for every command (`pavegrid
/// study plan / run / gain / fit / report`, `pavegrid.study`): a directory is a study folder;
/// else a study file; else the name of a shipped study ([`crate::study::SHIPPED`]).
#[derive(Debug, Clone)]
pub enum StudyArg {
    /// A study folder.
    Folder(PathBuf),
    /// A study file (its folder is where relative paths start) or a shipped study (`base_dir`
    /// `None`).
    Spec {
        /// The study.
        spec: Box<StudySpec>,
        /// The folder relative `base_file` paths start from.
        base_dir: Option<PathBuf>,
    },
}

impl StudyArg {
    /// Reads what `study` names.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`study`) when it is none of the three (the shipped names are
    /// listed); as [`StudySpec::read`] / [`StudySpec::from_toml`].
    pub fn locate(study: &str) -> Result<Self> {
        let p = Path::new(study);
        if p.is_dir() {
            Ok(Self::Folder(p.to_path_buf()))
        } else if p.is_file() {
            Ok(Self::Spec {
                spec: Box::new(StudySpec::read(p)?),
                base_dir: p.parent().map(Path::to_path_buf),
            })
        } else if let Some(text) = crate::study::shipped(study) {
            Ok(Self::Spec {
                spec: Box::new(StudySpec::from_toml(text, study)?),
                base_dir: None,
            })
        } else {
            Err(Error::invalid(
                "study",
                format!("{study:?}"),
                format!(
                    "not a study folder, a study file or a shipped study ({})",
                    crate::study::SHIPPED
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ))
        }
    }

    /// The folder a study runs in when none is given: `pavegrid-out/study/<name>`.
    pub fn default_folder(spec: &StudySpec) -> PathBuf {
        PathBuf::from("pavegrid-out/study").join(&spec.name)
    }

    /// The plan: a folder's as written, or the study's.
    ///
    /// # Errors
    /// As [`StudyDir::open`] and [`StudySpec::plan`].
    pub fn plan(&self) -> Result<Plan> {
        match self {
            Self::Folder(p) => Ok(StudyDir::open(p)?.plan),
            Self::Spec { spec, base_dir } => spec.plan(base_dir.as_deref()),
        }
    }

    /// The study folder to read results from: the folder, or the study's default folder.
    ///
    /// # Errors
    /// As [`StudyDir::open`].
    pub fn open(&self) -> Result<StudyDir> {
        match self {
            Self::Folder(p) => StudyDir::open(p),
            Self::Spec { spec, .. } => StudyDir::open(&Self::default_folder(spec)),
        }
    }
}
