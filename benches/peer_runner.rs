//! pavegrid's side of the peer DEM benchmark (`benches/peers/decks/`): reads the settled packing
//! that LIGGGHTS and Yade start from, builds the same system in dem-core, runs `--settle` untimed
//! warm-up steps, times `--steps` steps and prints one machine-readable `RESULT` line.
//! `benches/peers/compare.py` runs it beside the peers; see `benches/README.md`.
//!
//! ```text
//! cargo bench --bench peer_runner -- DATA [--length L | --box LX LY LZ] [--threads N] [--settle NS]
//!     [--steps NB] [--skin M] [--gravity-factor G] [--time-step DT] [--restitution E]
//!     [--stage-times] [--mesh-walls N]
//! cargo bench --bench peer_runner -- --check-restitution     # two-ball and ball-wall rebounds
//! ```
//!
//! `--mesh-walls N` makes the six walls triangle meshes (issue 11's bench): squares of N × N quads
//! in the face planes, 12 N² triangles in all (N = 91: 99,372), with the plane walls' contact
//! model.
//!
//! The walls are the six planes of the box [0, LX] × [0, LY] × [0, LZ]: `--box`, else `box=LX,LY,LZ`
//! in the data file's title line (`benches/peers/tile_packing.py` writes it), else the cube of
//! side `--length` or the title's `L=`.
//!
//! The `MEMORY` line gives the process' resident set after each phase and, from a counting
//! global allocator (two relaxed atomic additions per allocation), the live heap after each phase
//! and its peak within each phase (`heap MB live/peak-in-phase`).
//!
//! `--stage-times` also prints a `STAGES` line: the timed steps' wall time per stage of the cycle
//! (`Model::set_stage_timing`; the clock is read twice per stage, so time the run without it).
//!
//! The system, matched to `in.liggghts` (LIGGGHTS `gran model hertz tangential history`):
//! hill contacts (Hertz-Mindlin springs, dashpots, Coulomb friction μ = 0.4) between grains,
//! frictionless hill contacts with the six walls of the cube [0, L]³ (the wall is a half-space
//! with the grain's E and ν, as LIGGGHTS' type-2 walls are), E = 29 GPa, ν = 0.15, no local
//! damping, gravity `G`·9.81 m/s² along −z, a fixed step, and a detection skin of 2 mm (pairs
//! with a gap below the skin are tracked; rebuild when a ball moved half of it, as LIGGGHTS'
//! `neighbor 0.002 bin`).
//!
//! # The damping constant α_h for a restitution e
//!
//! LIGGGHTS' hertz normal dashpot is F_d = −γ_n v_n with
//! γ_n = −2 √(5/6) β √(S_n m*), S_n = 2 E* √(R* δ), β = ln e / √(ln² e + π²),
//! i.e. γ_n = −2 √(5/6) β √(2 E* √R* m*) · δ^1/4.
//! The hill normal dashpot (hill memo Eq. 13, Table 4) is η_n δ^1/4 with η_n = α_h √(m_e k̃_n),
//! k̃_n = 4/3 E_e √R_e, i.e. α_h √(4/3 E_e √R_e m_e) · δ^1/4.
//! E*, R*, m* of LIGGGHTS are E_e, R_e, m_e of the memo (against a wall R_e = R, m_e = m), so
//! the two are equal for every pair when
//! α_h √(4/3) = −2 √(5/6) β √2, i.e. **α_h = −√5 β** (= 0.48177 for e = 0.5).
//! The runner checks it on every contact of the packing (`CHECK pavegrid dashpot` line), and
//! `--check-restitution` measures e in head-on impacts (`in.restitution.liggghts` in
//! `benches/peers/` does the same in LIGGGHTS).
//!
//! What remains different: hill uses the same α_h for the shear dashpot, η_s = α_h √(m_e k̃_s)
//! with k̃_s = 8 G_e √R_e, while LIGGGHTS uses γ_t = −2 √(5/6) β √(S_t m*), S_t = 8 G* √(R* δ),
//! with the same G. So hill's shear dashpot is √5 / √(10/3) = √1.5 = 1.225 times LIGGGHTS'.
//! The shear springs also differ in form: hill (Mindlin) accumulates force increments
//! −k_s(δ) Δu_s, LIGGGHTS `tangential history` multiplies the accumulated displacement by the
//! current k_t(δ); hill caps the spring and the spring + dashpot total at μ max(−F_n, 0) in two
//! steps (memo Eq. 15-18), LIGGGHTS caps spring + dashpot at μ |F_n|.
#![allow(missing_docs)]

use dem_core::contact_model::{HillProps, ModelProps};
use dem_core::{BallSpec, Model, SimParams, TimeStep};
use std::alloc::{GlobalAlloc, Layout, System};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Instant;

/// The system allocator, counting live heap bytes and their peak (for the `MEMORY` line).
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let now = LIVE.fetch_add(by, Relaxed) + by;
    PEAK.fetch_max(now, Relaxed);
}

// SAFETY: every call is forwarded to `System` unchanged; only counters are updated beside it.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is `System::alloc`'s.
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            grew(l.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.alloc_zeroed(l) };
        if !p.is_null() {
            grew(l.size());
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: as `alloc`.
        unsafe { System.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        // SAFETY: as `alloc`.
        let q = unsafe { System.realloc(p, l, new) };
        if !q.is_null() {
            if new >= l.size() {
                grew(new - l.size());
            } else {
                LIVE.fetch_sub(l.size() - new, Relaxed);
            }
        }
        q
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap phases for the `MEMORY` line: live heap at the end of each phase and its peak within it.
#[derive(Default)]
struct HeapPhases(Vec<String>);

impl HeapPhases {
    /// Starts a phase: the peak counter restarts from the live heap.
    fn start(&self) {
        PEAK.store(LIVE.load(Relaxed), Relaxed);
    }
    /// Ends phase `name`: records `name=live/peak` (MB).
    fn end(&mut self, name: &str) {
        let mb = |b: usize| b as f64 / 1e6;
        self.0.push(format!(
            "{name}={:.1}/{:.1}",
            mb(LIVE.load(Relaxed)),
            mb(PEAK.load(Relaxed))
        ));
    }
}

/// Default number of untimed warm-up steps (as `run_all.sh`).
const SETTLE: u64 = 200;
/// Default number of timed steps.
const STEPS: u64 = 1000;
/// E (Pa) of grains and walls.
const YOUNG: f64 = 29e9;
/// ν of grains and walls.
const POISSON: f64 = 0.15;
/// μ between grains; the walls are frictionless.
const FRICTION: f64 = 0.4;

const USAGE: &str = "usage: cargo bench --bench peer_runner -- DATA [--length L | --box LX LY LZ] [--threads N] \
[--settle NS] [--steps NB] [--skin M] [--gravity-factor G] [--time-step DT] [--restitution E] [--stage-times]
       [--mesh-walls N]
       cargo bench --bench peer_runner -- --check-restitution [--restitution E]
DATA: a LAMMPS data file from gen_packing.py or LIGGGHTS write_data (Atoms: id type diameter density x y z;
optional Velocities: id vx vy vz wx wy wz). L: side of the wall cube (m); default: `L=` in the title line.
LX LY LZ: the wall box [0, LX] x [0, LY] x [0, LZ] (m); default: `box=LX,LY,LZ` in the title line, else the cube.
Defaults: N = 1, NS = 200, NB = 1000, M = 0.002 m, G = 50, DT = 1e-6 s, E = 0.5.";

/// α_h of the hill model whose normal dashpot equals LIGGGHTS' hertz dashpot for restitution `e`.
fn hill_damping_for_restitution(e: f64) -> f64 {
    -5f64.sqrt() * liggghts_beta(e)
}

/// β = ln e / √(ln² e + π²) of LIGGGHTS' hertz model (negative for e < 1).
fn liggghts_beta(e: f64) -> f64 {
    let l = e.ln();
    l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

/// LIGGGHTS' hertz normal damping coefficient divided by δ^1/4 (kg·m^-1/4·s^-1).
fn liggghts_gamma_n_per_quarter(e: f64, e_eff: f64, r_eff: f64, m_eff: f64) -> f64 {
    -2.0 * (5.0f64 / 6.0).sqrt() * liggghts_beta(e) * (2.0 * e_eff * r_eff.sqrt() * m_eff).sqrt()
}

#[derive(Debug)]
struct Args {
    data: Option<String>,
    length: Option<f64>,
    /// `--box LX LY LZ`: the wall box [0, LX] × [0, LY] × [0, LZ].
    box_size: Option<[f64; 3]>,
    threads: usize,
    settle: u64,
    steps: u64,
    skin: f64,
    gravity_factor: f64,
    time_step: f64,
    restitution: f64,
    check_restitution: bool,
    stage_times: bool,
    /// `--final-rebuild`: after the timed steps, one more contact detection (untimed), so the
    /// memory figures include a rebuild of the steady state.
    final_rebuild: bool,
    /// `--mesh-walls N`: the six walls as mesh squares of N × N quads (12 N² triangles).
    mesh_walls: Option<u32>,
    /// Options this runner does not know (an error unless it has nothing to run: `cargo bench`
    /// hands criterion's options to every bench).
    unknown: Vec<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        data: None,
        length: None,
        box_size: None,
        threads: 1,
        settle: SETTLE,
        steps: STEPS,
        skin: 0.002,
        gravity_factor: 50.0,
        time_step: 1e-6,
        restitution: 0.5,
        check_restitution: false,
        stage_times: false,
        final_rebuild: false,
        mesh_walls: None,
        unknown: Vec::new(),
    };
    let mut it = std::env::args().skip(1);
    fn num<T: std::str::FromStr>(name: &str, v: Option<String>) -> Result<T, String> {
        let v = v.ok_or_else(|| format!("{name}: missing value"))?;
        v.parse()
            .map_err(|_| format!("{name} = {v}: not a valid number"))
    }
    while let Some(s) = it.next() {
        match s.as_str() {
            // `cargo bench` passes `--bench` to harness-less benches.
            "--bench" => {}
            "-h" | "--help" => return Err(String::new()),
            "--length" => a.length = Some(num("--length", it.next())?),
            "--box" => {
                a.box_size = Some([
                    num("--box", it.next())?,
                    num("--box", it.next())?,
                    num("--box", it.next())?,
                ])
            }
            "--threads" => a.threads = num("--threads", it.next())?,
            "--settle" => a.settle = num("--settle", it.next())?,
            "--steps" => a.steps = num("--steps", it.next())?,
            "--skin" => a.skin = num("--skin", it.next())?,
            "--gravity-factor" => a.gravity_factor = num("--gravity-factor", it.next())?,
            "--time-step" => a.time_step = num("--time-step", it.next())?,
            "--restitution" => a.restitution = num("--restitution", it.next())?,
            "--check-restitution" => a.check_restitution = true,
            "--stage-times" => a.stage_times = true,
            "--final-rebuild" => a.final_rebuild = true,
            "--mesh-walls" => a.mesh_walls = Some(num("--mesh-walls", it.next())?),
            x if x.starts_with('-') => a.unknown.push(x.to_string()),
            x => {
                if a.data.replace(x.to_string()).is_some() {
                    return Err(format!("{x}: only one data file"));
                }
            }
        }
    }
    if a.threads == 0 {
        return Err("--threads = 0: must be >= 1".into());
    }
    if a.steps == 0 {
        return Err("--steps = 0: must be >= 1".into());
    }
    if !(a.restitution > 0.0 && a.restitution <= 1.0) {
        return Err(format!(
            "--restitution = {}: must be in (0, 1]",
            a.restitution
        ));
    }
    if let Some(l) = a.length
        && !(l.is_finite() && l > 0.0)
    {
        return Err(format!("--length = {l}: must be > 0"));
    }
    if let Some(b) = a.box_size {
        if a.length.is_some() {
            return Err("--length and --box: give one of them".into());
        }
        if !b.iter().all(|l| l.is_finite() && *l > 0.0) {
            return Err(format!("--box = {b:?}: every side must be > 0"));
        }
    }
    Ok(a)
}

/// One sphere of the data file.
#[derive(Debug, Clone)]
struct Atom {
    id: u64,
    diameter: f64,
    density: f64,
    pos: [f64; 3],
    vel: [f64; 3],
    spin: [f64; 3],
}

/// A LAMMPS data file of atom style sphere/granular, as written by gen_packing.py and LIGGGHTS.
#[derive(Debug)]
struct DataFile {
    atoms: Vec<Atom>,
    /// `L=` of the title line, if any (m).
    title_length: Option<f64>,
    /// `box=LX,LY,LZ` of the title line, if any (m).
    title_box: Option<[f64; 3]>,
}

/// `box=LX,LY,LZ` of a title line.
fn parse_title_box(title: &str) -> Result<Option<[f64; 3]>, String> {
    let Some(v) = title
        .split_whitespace()
        .find_map(|w| w.strip_prefix("box="))
    else {
        return Ok(None);
    };
    let bad = || format!("`box={v}`: expected three numbers > 0, as box=LX,LY,LZ");
    let sides: Vec<f64> = v
        .split(',')
        .map(|x| x.parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    match sides[..] {
        [x, y, z] if [x, y, z].iter().all(|l| l.is_finite() && *l > 0.0) => Ok(Some([x, y, z])),
        _ => Err(bad()),
    }
}

fn read_data(path: &str) -> Result<DataFile, String> {
    use std::io::BufRead;
    // Line by line: a 1M-ball file is ~250 MB of text, more than the model's own memory per ball.
    let file = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    let mut lines = std::io::BufReader::with_capacity(1 << 20, file)
        .lines()
        .enumerate();
    let title = match lines.next() {
        Some((_, l)) => l.map_err(|e| format!("{path}: {e}"))?,
        None => String::new(),
    };
    let title_box = parse_title_box(&title).map_err(|e| format!("{path}:1: {e}"))?;
    let title_length = title
        .split_whitespace()
        .find_map(|w| w.strip_prefix("L="))
        .map(|v| {
            v.parse::<f64>()
                .map_err(|_| format!("{path}:1: `L={v}` is not a number"))
        })
        .transpose()?;
    let mut declared: Option<usize> = None;
    let mut atoms: Vec<Atom> = Vec::new();
    let mut vels: Vec<(u64, [f64; 6])> = Vec::new();
    #[derive(PartialEq)]
    enum Sec {
        Header,
        Atoms,
        Velocities,
        Other,
    }
    let mut sec = Sec::Header;
    for (k, raw) in lines {
        let raw = raw.map_err(|e| format!("{path}:{}: {e}", k + 1))?;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = || format!("{path}:{}", k + 1);
        if line.starts_with(|c: char| c.is_ascii_alphabetic()) {
            sec = match line.split_whitespace().next() {
                Some("Atoms") => Sec::Atoms,
                Some("Velocities") => Sec::Velocities,
                _ => Sec::Other,
            };
            continue;
        }
        let w: Vec<&str> = line.split_whitespace().collect();
        let f = |i: usize| -> Result<f64, String> {
            w.get(i)
                .ok_or_else(|| format!("{}: expected at least {} columns", at(), i + 1))?
                .parse::<f64>()
                .map_err(|_| format!("{}: column {} = `{}` is not a number", at(), i + 1, w[i]))
        };
        let id = |s: &str| -> Result<u64, String> {
            s.parse::<u64>()
                .map_err(|_| format!("{}: atom id `{s}` is not an integer", at()))
        };
        match sec {
            Sec::Header => {
                if w.len() == 2 && w[1] == "atoms" {
                    declared = Some(
                        w[0].parse()
                            .map_err(|_| format!("{}: `{}` atoms is not a count", at(), w[0]))?,
                    );
                }
            }
            Sec::Atoms => {
                let a = Atom {
                    id: id(w[0])?,
                    diameter: f(2)?,
                    density: f(3)?,
                    pos: [f(4)?, f(5)?, f(6)?],
                    vel: [0.0; 3],
                    spin: [0.0; 3],
                };
                if !(a.diameter > 0.0 && a.density > 0.0) {
                    return Err(format!(
                        "{}: atom {}: diameter {} and density {} must be > 0",
                        at(),
                        a.id,
                        a.diameter,
                        a.density
                    ));
                }
                atoms.push(a);
            }
            Sec::Velocities => vels.push((id(w[0])?, [f(1)?, f(2)?, f(3)?, f(4)?, f(5)?, f(6)?])),
            Sec::Other => {}
        }
    }
    if let Some(n) = declared
        && n != atoms.len()
    {
        return Err(format!(
            "{path}: header declares {n} atoms, the Atoms section has {}",
            atoms.len()
        ));
    }
    if atoms.is_empty() {
        return Err(format!("{path}: no Atoms section"));
    }
    // Yade and LIGGGHTS both order bodies by id; do the same so the initial order matches.
    atoms.sort_by_key(|a| a.id);
    for p in atoms.windows(2) {
        if p[0].id == p[1].id {
            return Err(format!("{path}: atom id {} appears twice", p[0].id));
        }
    }
    for (id, v) in vels {
        let k = atoms
            .binary_search_by_key(&id, |a| a.id)
            .map_err(|_| format!("{path}: Velocities names atom {id}, not in Atoms"))?;
        atoms[k].vel = [v[0], v[1], v[2]];
        atoms[k].spin = [v[3], v[4], v[5]];
    }
    atoms.shrink_to_fit();
    Ok(DataFile {
        atoms,
        title_length,
        title_box,
    })
}

/// Peak resident set (VmHWM) of this process (kB).
fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

/// Current resident set (VmRSS) and its peak so far (VmHWM) of this process, as `rss/peak` kB.
fn rss_now_and_peak() -> String {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let f = |key: &str| {
        s.lines()
            .find(|l| l.starts_with(key))
            .and_then(|l| l.split_whitespace().nth(1))
            .unwrap_or("nan")
            .to_string()
    };
    format!("{}/{}", f("VmRSS:"), f("VmHWM:"))
}

/// Heap bytes (by capacity) of the ball columns and of the hill contact arrays that dem-core
/// exposes, for the MEMORY line.
fn model_bytes(m: &Model) -> (usize, usize) {
    fn cap<T>(v: &Vec<T>) -> usize {
        v.capacity() * std::mem::size_of::<T>()
    }
    let b = m.balls();
    let balls = cap(&b.id)
        + cap(&b.pos)
        + cap(&b.vel)
        + cap(&b.spin)
        + cap(&b.force)
        + cap(&b.moment)
        + cap(&b.applied_force)
        + cap(&b.applied_moment)
        + cap(&b.radius)
        + cap(&b.density)
        + cap(&b.mass)
        + cap(&b.inertia)
        + cap(&b.inertial_mass)
        + cap(&b.inertial_inertia)
        + cap(&b.fix)
        + cap(&b.group);
    let c = m.contacts();
    let arrays = [&c.hill_bb, &c.hill_bw];
    let contacts = arrays
        .iter()
        .map(|a| cap(&a.keys) + cap(&a.entry) + cap(&a.state))
        .sum();
    (balls, contacts)
}

/// Number of OS threads of this process.
fn os_threads() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with("Threads:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

/// CPU time of all threads of this process so far (s), from /proc/self/task/*/schedstat.
fn cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for t in std::fs::read_dir("/proc/self/task").ok()? {
        let p = t.ok()?.path().join("schedstat");
        let s = std::fs::read_to_string(p).ok()?;
        ns += s.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

fn hill_props(restitution: f64) -> HillProps {
    HillProps::new(YOUNG, POISSON)
        .friction(FRICTION)
        .damping_constant(hill_damping_for_restitution(restitution))
}

/// The benchmark system: grains `grain`, the six walls of the box [0, `size`] in group `wall`.
fn build(atoms: &[Atom], size: [f64; 3], a: &Args) -> Result<Model, String> {
    let params = SimParams {
        gravity: [0.0, 0.0, -9.81 * a.gravity_factor],
        local_damping: 0.0,
        time_step: TimeStep::Fixed(a.time_step),
        skin: Some(a.skin),
        ..Default::default()
    };
    let mut m = Model::new(params).map_err(|e| e.to_string())?;
    m.set_threads(Some(a.threads)).map_err(|e| e.to_string())?;
    match a.mesh_walls {
        None => {
            m.add_cuboid_vessel([0.0; 3], size)
                .map_err(|e| e.to_string())?;
        }
        Some(n) => {
            // Squares in the cube's face planes, 5 % wider than a face on each side (no ball
            // reaches a rim); the same contacts as the plane walls (dem-core's
            // `a_box_of_mesh_squares_gives_the_plane_walls_bits`).
            let faces = dem_core::mesh::MeshWall::cuboid_faces(
                [0.0; 3],
                size,
                0.05 * size.iter().cloned().fold(0.0, f64::max),
                n,
            )
            .map_err(|e| e.to_string())?;
            for (name, w) in faces {
                m.add_mesh_wall(name, "wall", w)
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    let specs: Vec<BallSpec> = atoms
        .iter()
        .map(|t| BallSpec {
            velocity: t.vel,
            spin: t.spin,
            ..BallSpec::new(t.pos, 0.5 * t.diameter, t.density).group("grain")
        })
        .collect();
    m.add_balls(&specs).map_err(|e| e.to_string())?;
    let grain = hill_props(a.restitution);
    let wall = hill_props(a.restitution).friction(0.0);
    m.set_contact_model("grain", "grain", ModelProps::Hill(grain))
        .map_err(|e| e.to_string())?;
    m.set_contact_model("grain", "wall", ModelProps::Hill(wall))
        .map_err(|e| e.to_string())?;
    Ok(m)
}

/// Translational kinetic energy Σ ½ m v² (J), as LIGGGHTS' thermo `ke`.
fn translational_ke(m: &Model) -> f64 {
    let b = m.balls();
    b.mass
        .iter()
        .zip(&b.vel)
        .map(|(m, v)| 0.5 * m * v.norm_squared())
        .sum()
}

/// Contacts per particle as the peers count them (sphere-sphere pairs with overlap > 0, × 2 / N),
/// the number of overlapping sphere-wall contacts, and the tracked sphere-sphere pairs.
fn contact_counts(m: &Model) -> (f64, usize, usize) {
    let c = m.contacts();
    let pp = c.hill_bb.state.iter().filter(|s| s.overlap > 0.0).count();
    let pw = c.hill_bw.state.iter().filter(|s| s.overlap > 0.0).count()
        + m.mesh_contacts()
            .hill_bm
            .slots
            .iter()
            .flatten()
            .filter(|s| s.gap < 0.0)
            .count();
    (2.0 * pp as f64 / m.ball_count() as f64, pw, c.hill_bb.len())
}

/// Largest relative difference between dem-core's normal dashpot coefficient η_n and LIGGGHTS'
/// γ_n / δ^1/4 over the grain-grain and grain-wall contacts, and the numbers compared.
fn dashpot_check(m: &Model, restitution: f64) -> (f64, usize, usize) {
    let b = m.balls();
    // LIGGGHTS' Y_eff = 1 / ((1 − ν1²)/E1 + (1 − ν2²)/E2), the walls (type 2) with the same E, ν.
    let e_eff = YOUNG / (2.0 * (1.0 - POISSON * POISSON));
    let mut worst = 0.0f64;
    let mut check = |eta_n: f64, r_eff: f64, m_eff: f64| {
        let g = liggghts_gamma_n_per_quarter(restitution, e_eff, r_eff, m_eff);
        worst = worst.max((eta_n / g - 1.0).abs());
    };
    let bb = &m.contacts().hill_bb;
    for (&(i, j), s) in bb.keys.iter().zip(&bb.state) {
        let (i, j) = (i as usize, j as usize);
        let r_eff = 1.0 / (1.0 / b.radius[i] + 1.0 / b.radius[j]);
        check(s.eta_n, r_eff, 1.0 / (1.0 / b.mass[i] + 1.0 / b.mass[j]));
    }
    // Against a wall: R* = R and m* = m of the grain.
    let bw = &m.contacts().hill_bw;
    for (&(i, _), s) in bw.keys.iter().zip(&bw.state) {
        check(s.eta_n, b.radius[i as usize], b.mass[i as usize]);
    }
    (worst, bb.len(), bw.len())
}

fn run(a: &Args) -> Result<(), String> {
    let path = a.data.as_deref().ok_or("no data file")?;
    let t0 = Instant::now();
    let mut heap = HeapPhases::default();
    heap.start();
    let df = read_data(path)?;
    // The command line first, then the title line; `box=` before the cube's `L=`.
    let size = a
        .box_size
        .or(a.length.map(|l| [l; 3]))
        .or(df.title_box)
        .or(df.title_length.map(|l| [l; 3]))
        .ok_or_else(|| {
            format!(
                "{path}: no `box=` or `L=` in the title line; pass --length (the wall cube side, m) or --box"
            )
        })?;
    // Every centre inside the wall box; small wall overlaps are part of a settled packing.
    if let Some(t) = df
        .atoms
        .iter()
        .find(|t| (0..3).any(|k| !(0.0..=size[k]).contains(&t.pos[k])))
    {
        return Err(format!(
            "{path}: atom {} at {:?} lies outside the wall box [0, {size:?}]",
            t.id, t.pos
        ));
    }
    let mem_read = rss_now_and_peak();
    heap.end("read");
    heap.start();
    let mut m = build(&df.atoms, size, a)?;
    drop(df);
    heap.end("add_balls");
    let mem_added = rss_now_and_peak();
    // The first contact detection alone (`create_contacts_within` rebuilds when due and then adds
    // no contact: every pair within a gap of 0 is within the skin), then the rest of `prepare`
    // (the priming force pass, the time-step check), so the MEMORY line has each one's peak.
    heap.start();
    m.create_contacts_within(0.0).map_err(|e| e.to_string())?;
    heap.end("detect");
    let mem_detected = rss_now_and_peak();
    heap.start();
    m.prepare().map_err(|e| e.to_string())?;
    heap.end("prime_and_check");
    let mem_built = rss_now_and_peak();
    let (worst, n_bb, n_bw) = dashpot_check(&m, a.restitution);
    println!(
        "CHECK pavegrid dashpot alpha_h={:.6} (e={}, beta={:.6}) max|eta_n/gamma_n_liggghts-1|={worst:.2e} over {n_bb} grain-grain and {n_bw} grain-wall pairs",
        hill_damping_for_restitution(a.restitution),
        a.restitution,
        liggghts_beta(a.restitution)
    );
    let setup = t0.elapsed().as_secs_f64();
    heap.start();
    m.cycle(a.settle).map_err(|e| format!("warm-up: {e}"))?;
    heap.end("warmup");
    let (z0, _, _) = contact_counts(&m);
    let ke0 = translational_ke(&m);
    let mem_settled = rss_now_and_peak();
    let cpu0 = cpu_seconds();
    let rebuilds0 = m.rebuild_count();
    m.set_stage_timing(a.stage_times);
    heap.start();
    let t1 = Instant::now();
    m.cycle(a.steps).map_err(|e| format!("timed run: {e}"))?;
    let wall = t1.elapsed().as_secs_f64();
    heap.end("timed");
    if let Some(t) = m.stage_times() {
        let total = t.total();
        let parts: Vec<String> = dem_core::Stage::ALL
            .iter()
            .map(|&s| {
                format!(
                    "{}={:.4e}s({:.1}%)",
                    s.name(),
                    t.get(s),
                    100.0 * t.get(s) / total
                )
            })
            .collect();
        println!(
            "STAGES pavegrid cycles={} total={total:.4e}s {}",
            t.cycles,
            parts.join(" ")
        );
    }
    let cpu = cpu_seconds()
        .zip(cpu0)
        .map(|(x, y)| x - y)
        .unwrap_or(f64::NAN);
    let (z1, pw1, tracked) = contact_counts(&m);
    let ke1 = translational_ke(&m);
    let n = m.ball_count();
    let rebuilds = m.rebuild_count() - rebuilds0;
    let mem_timed = rss_now_and_peak();
    let mut mem_final = String::new();
    if a.final_rebuild {
        // Setting a ball's centre to itself marks the contacts for re-detection.
        let (id, x) = (m.balls().id[0], m.balls().pos[0]);
        m.set_position(id, [x.x, x.y, x.z])
            .map_err(|e| e.to_string())?;
        heap.start();
        m.prepare().map_err(|e| e.to_string())?;
        heap.end("final_rebuild");
        mem_final = format!(" after_final_rebuild={}", rss_now_and_peak());
    }
    println!(
        "MEMORY pavegrid VmRSS/VmHWM kB: after_read={mem_read} after_add_balls={mem_added} after_detect={mem_detected} after_build={mem_built} \
after_warmup={mem_settled} after_timed={mem_timed}{mem_final} | heap MB live/peak-in-phase: {} | heap by capacity: \
ball columns {} B, hill contact arrays {} B ({} B per HillState, {} + {} contacts)",
        heap.0.join(" "),
        model_bytes(&m).0,
        model_bytes(&m).1,
        std::mem::size_of::<dem_core::contact_model::HillState>(),
        m.contacts().hill_bb.len(),
        m.contacts().hill_bw.len(),
    );
    println!(
        "RESULT pavegrid threads={} N={n} steps={} settle={} dt={:e} wall={wall:.3} cpu={cpu:.3} wall_per_step={:.4e} \
particle_steps_per_s={:.4e} Z_pp_start={z0:.3} Z_pp_end={z1:.3} wall_contacts_end={pw1} tracked_pairs_end={tracked} KE_start={ke0:.6e} KE_end={ke1:.6e} \
peak_rss_kB={} os_threads={} setup_s={setup:.3} rebuilds={}",
        a.threads,
        a.steps,
        a.settle,
        a.time_step,
        wall / a.steps as f64,
        n as f64 * a.steps as f64 / wall,
        peak_rss_kb().map_or("nan".into(), |v| v.to_string()),
        os_threads().map_or("nan".into(), |v| v.to_string()),
        rebuilds,
    );
    // The bits of the end state, to check that a change to the engine left the results alone.
    println!("STATE pavegrid bits_hash={:016x}", state_hash(&m));
    Ok(())
}

/// FNV-1a over the bits of every ball's position, velocity and spin, in ball order.
fn state_hash(m: &Model) -> u64 {
    let b = m.balls();
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    for col in [&b.pos, &b.vel, &b.spin] {
        for v in col.iter() {
            for x in v.iter() {
                for byte in x.to_bits().to_le_bytes() {
                    h = (h ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
    }
    h
}

/// Head-on impacts without gravity: two equal grains (d = 17 mm) at ±0.5 m/s, and one grain at
/// 1 m/s onto a wall; prints the measured restitution (rebound / approach normal speed).
fn check_restitution(a: &Args) -> Result<(), String> {
    let r = 8.5e-3;
    let rho = 2650.0;
    let dt = 1e-7;
    let params = SimParams {
        local_damping: 0.0,
        time_step: TimeStep::Fixed(dt),
        ..Default::default()
    };
    let rebound = |walls: bool| -> Result<f64, String> {
        let mut m = Model::new(params.clone()).map_err(|e| e.to_string())?;
        let (v0, ids) = if walls {
            m.add_cuboid_vessel([-0.1, -0.1, 0.0], [0.1, 0.1, 0.2])
                .map_err(|e| e.to_string())?;
            let s = BallSpec {
                velocity: [0.0, 0.0, -1.0],
                ..BallSpec::new([0.0, 0.0, r + 1e-5], r, rho).group("grain")
            };
            (1.0, m.add_balls(&[s]).map_err(|e| e.to_string())?)
        } else {
            let s1 = BallSpec {
                velocity: [0.0, 0.0, 0.5],
                ..BallSpec::new([0.0, 0.0, 0.05], r, rho).group("grain")
            };
            let s2 = BallSpec {
                velocity: [0.0, 0.0, -0.5],
                ..BallSpec::new([0.0, 0.0, 0.05 + 2.0 * r + 1e-5], r, rho).group("grain")
            };
            (1.0, m.add_balls(&[s1, s2]).map_err(|e| e.to_string())?)
        };
        m.set_contact_model(
            "grain",
            "grain",
            ModelProps::Hill(hill_props(a.restitution)),
        )
        .map_err(|e| e.to_string())?;
        m.set_contact_model(
            "grain",
            "wall",
            ModelProps::Hill(hill_props(a.restitution).friction(0.0)),
        )
        .map_err(|e| e.to_string())?;
        m.cycle(2000).map_err(|e| e.to_string())?; // 0.2 ms: the impact lasts ~0.05 ms
        let vz = |k: usize| m.balls().vel[m.index_of(ids[k]).unwrap_or(0)].z;
        Ok(if walls {
            vz(0) / v0
        } else {
            (vz(1) - vz(0)) / v0
        })
    };
    let e_bb = rebound(false)?;
    let e_bw = rebound(true)?;
    println!(
        "CHECK pavegrid restitution target e={} alpha_h={:.6}: grain-grain e={e_bb:.5}, grain-wall e={e_bw:.5} (head-on, 1 m/s, d=17 mm, dt=1e-7)",
        a.restitution,
        hill_damping_for_restitution(a.restitution)
    );
    Ok(())
}

/// A positional argument that is neither an existing file nor looks like a path is a bench filter.
fn is_bench_filter(arg: &str) -> bool {
    !std::path::Path::new(arg).exists() && !arg.contains('/') && !arg.contains(".data")
}

fn main() -> ExitCode {
    let a = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("peer_runner: {e}");
            }
            eprintln!("{USAGE}");
            return if e.is_empty() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(2)
            };
        }
    };
    // The model runs on its own pool of `--threads`; the global pool (used outside `cycle`) gets
    // the same size so no other worker threads exist.
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build_global();
    let filter = a.data.as_deref().filter(|d| is_bench_filter(d));
    if !a.check_restitution && (a.data.is_none() || filter.is_some()) {
        // A plain `cargo bench` runs every bench, and `cargo bench -- NAME` hands the criterion
        // filter NAME (and criterion's options) to this one too: nothing to run then.
        match filter {
            Some(d) => eprintln!(
                "peer_runner: `{d}` is no file; taken as a `cargo bench` filter, nothing to run"
            ),
            None => eprintln!(
                "peer_runner: no data file given, nothing to run (see benches/README.md)\n{USAGE}"
            ),
        }
        return ExitCode::SUCCESS;
    }
    if !a.unknown.is_empty() {
        eprintln!(
            "peer_runner: unknown option(s) {}\n{USAGE}",
            a.unknown.join(" ")
        );
        return ExitCode::from(2);
    }
    let r = if a.check_restitution {
        check_restitution(&a)
    } else {
        run(&a)
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("peer_runner: {e}");
            ExitCode::FAILURE
        }
    }
}
