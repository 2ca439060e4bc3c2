//! Responses of a layered structure to circular loads at any points: the inverse Hankel integrals.
//!
//! For every load, a point's cylindrical response is
//!
//! ```text
//! w(r, z) = q a ∫₀^∞ J1(ma) W(m, z) J0(mr) dm,   σ_z = q a ∫ J1(ma) S(m, z) J0(mr) dm, …
//! ```
//!
//! (kernel amplitudes in the private `kernel` module). For points in the top layer the half-space kernel of the top
//! layer's material is subtracted and added back in closed form (private `halfspace` module); what remains decays like
//! exp(−m(2h₀ − z)), so surface points, points under the load edge and points far away converge as fast as
//! points at depth. Below the top layer the kernel decays like exp(−m z). The integral is cut where the decay
//! has reached `exp(−decay_e_folds)`.
//!
//! Quadrature: panels between the zeros of J0(m(a + r_max)) (the fastest oscillation of the Bessel products
//! in a batch), each subdivided where the kernel varies faster (panel ≤ max(0.25/L, 0.5 m) for the longest
//! length L of the structure, [`Structure::length_scale`]), with Gauss–Legendre nodes in each panel. The nodes are shared by all points and
//! loads of a batch, so the layered system is solved once per node, not once per point.
//!
//! Determinism: the kernel at each node and the response at each point are computed independently (rayon
//! `par_iter` + ordered `collect`), and every sum runs sequentially over nodes in a fixed order, so results are
//! bitwise identical for any number of threads.

use crate::error::Result;
use crate::halfspace::{Cylindrical, half_space_response};
use crate::kernel::{self, F_P, F_Q, F_S, F_T, F_U, F_W, LayerConsts, LayerKernel};
use crate::load::{CircularLoad, Point};
use crate::response::{Response, SymmetricTensor};
use crate::special::{
    BESSEL_ASYMPTOTIC_FROM, BESSEL_SERIES_TO, BESSEL_TABLE_PER_UNIT, BesselPieces, bessel_j0_j1,
    bessel_j0_zeros, gauss_legendre,
};
use crate::structure::Structure;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// Integration settings. The defaults give about 1e-8 relative accuracy (tests/layered_limits.rs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accuracy {
    /// Gauss–Legendre nodes per panel (a panel spans at most half a period of the fastest oscillation).
    pub nodes_per_panel: usize,
    /// The integrals stop where the kernel's exponential decay reaches exp(−decay_e_folds).
    pub decay_e_folds: f64,
}

/// The default integration settings (8 nodes per panel, 30 e-folds): [`Accuracy::default`], the TOML files'
/// `[accuracy]` keys left out, and the Python `pavegrid.lea.Accuracy()` (through `pavegrid._core.lea_defaults`).
pub const DEFAULT_ACCURACY: Accuracy = Accuracy {
    nodes_per_panel: 8,
    decay_e_folds: 30.0,
};

impl Default for Accuracy {
    fn default() -> Self {
        DEFAULT_ACCURACY
    }
}

impl Accuracy {
    /// A tighter setting (12 nodes, 40 e-folds) used as the reference in convergence tests.
    pub fn high() -> Self {
        Self {
            nodes_per_panel: 12,
            decay_e_folds: 40.0,
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        crate::error::ensure!(
            (4..=64).contains(&self.nodes_per_panel),
            "accuracy.nodes_per_panel",
            self.nodes_per_panel,
            "must lie in 4..=64"
        );
        crate::error::ensure!(
            self.decay_e_folds.is_finite() && (10.0..=200.0).contains(&self.decay_e_folds),
            "accuracy.decay_e_folds",
            self.decay_e_folds,
            "must lie in [10, 200]"
        );
        Ok(())
    }
}

/// Panel width (× 1/L, L = [`Structure::length_scale`]) near m = 0, where the kernel of a stiff layer on
/// a soft foundation varies fastest. Tuned with the convergence tests (0.25 → 2e-8 where 3 gave 1e-4 for a stiff layer on a soft foundation).
const SMALL_M_RESOLUTION: f64 = 0.25;
/// Beyond the first panels, a panel may be this fraction of its starting m wide.
const PANEL_GROWTH: f64 = 0.5;

/// Quadrature nodes and weights on [0, m_cut].
#[derive(Clone, Debug, Default)]
pub(crate) struct Grid {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}

impl Grid {
    /// Panels between zeros of J0(m·r_osc), subdivided to width ≤ max(3/l_max, 0.1·m), up to past `m_cut`.
    pub(crate) fn new(r_osc: f64, m_cut: f64, l_max: f64, nodes_per_panel: usize) -> Grid {
        let (gx, gw) = gauss_legendre(nodes_per_panel);
        let n_zeros = ((m_cut * r_osc / std::f64::consts::PI) as usize + 2).max(1);
        let zeros = bessel_j0_zeros(n_zeros);
        let mut nodes = Vec::new();
        let mut weights = Vec::new();
        let mut lo = 0.0;
        let res0 = SMALL_M_RESOLUTION / l_max;
        let mut k = 0;
        while lo < m_cut {
            let hi = if k < zeros.len() {
                zeros[k] / r_osc
            } else {
                lo + std::f64::consts::PI / r_osc
            };
            k += 1;
            // within the interval the panels grow geometrically from the fine width near m = 0
            let mut a = lo;
            while a < hi {
                let width = res0.max(PANEL_GROWTH * a);
                // avoid a sliver at the end of the interval
                let b = if a + 1.5 * width >= hi { hi } else { a + width };
                let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
                for (x, w) in gx.iter().zip(&gw) {
                    nodes.push(c + h * x);
                    weights.push(h * w);
                }
                a = b;
            }
            lo = hi;
        }
        Grid { nodes, weights }
    }
}

/// Most quadrature nodes one batch may use (about 1 GB of kernel tables for a five-layer structure).
const MAX_NODES: f64 = 4e6;

/// Errors out before building a grid of more than [`MAX_NODES`] nodes.
/// `what` names the batch or point in the message (formatted only on error).
pub(crate) fn check_grid_size<S: Into<String>>(
    m_cut: f64,
    r_osc: f64,
    nodes_per_panel: usize,
    what: impl FnOnce() -> S,
    z: f64,
) -> Result<()> {
    let estimate = m_cut * r_osc / std::f64::consts::PI * nodes_per_panel as f64;
    crate::error::ensure!(
        estimate <= MAX_NODES,
        what(),
        format!(
            "{:.0} quadrature nodes needed (horizontal reach {r_osc:.3} m, depth {z} m)",
            estimate
        ),
        format!(
            "at most {MAX_NODES:.0}: the point is too far from the loads relative to the top layer's thickness; split the batch or use a thicker top layer"
        )
    );
    Ok(())
}

/// A point located in the structure, with its integration limit.
#[derive(Clone, Copy, Debug)]
struct Located {
    layer: usize,
    zl: f64,
    /// Upper limit of the m-integral for this point (0 when nothing is left to integrate).
    m_max: f64,
}

/// Kernels at every node of a grid: `kernels[node * n_layers + layer]`.
struct KernelTable {
    grid: Grid,
    kernels: Vec<LayerKernel>,
    n_layers: usize,
}

impl KernelTable {
    fn build(consts: &[LayerConsts], s: &Structure, grid: Grid, subtract_top: bool) -> KernelTable {
        let n_layers = consts.len();
        let mut kernels = vec![LayerKernel::EMPTY; grid.nodes.len() * n_layers];
        kernels
            .par_chunks_mut(n_layers)
            .zip(grid.nodes.par_iter())
            .for_each_init(kernel::Scratch::default, |scratch, (out, &m)| {
                kernel::solve_into(consts, s.interfaces(), m, subtract_top, scratch, out)
            });
        KernelTable {
            grid,
            kernels,
            n_layers,
        }
    }
}

/// Per node of a table, [a·w·J1(m a), a·w·J1(m a)/m] for one load radius a (w the node's weight).
type LoadWeights = Vec<[f64; 2]>;

/// Responses at `points` to all `loads` (superposed), default accuracy.
///
/// ```
/// use lea::{CircularLoad, Layer, Point, Structure, responses};
/// let s = Structure::new(vec![
///     Layer::new(0.10, 2.5e9, 0.35),
///     Layer::new(0.25, 1.0e8, 0.40),
///     Layer::half_space(3.0e7, 0.45),
/// ])?;
/// let load = CircularLoad::from_force(40e3, 0.15, 0.0, 0.0)?;
/// let r = responses(&s, &[load], &[Point::new(0.0, 0.0, 0.0)])?;
/// assert!(r[0].deflection() > 0.0); // downward
/// # Ok::<(), lea::Error>(())
/// ```
pub fn responses(
    structure: &Structure,
    loads: &[CircularLoad],
    points: &[Point],
) -> Result<Vec<Response>> {
    responses_with(structure, loads, points, &Accuracy::default())
}

/// [`responses`] with explicit integration settings.
pub fn responses_with(
    structure: &Structure,
    loads: &[CircularLoad],
    points: &[Point],
    acc: &Accuracy,
) -> Result<Vec<Response>> {
    evaluate(structure, loads, points, acc, true)
}

/// One independent analysis of a batch: a structure, its loads and its points.
#[derive(Clone, Debug)]
pub struct Case {
    /// The structure.
    pub structure: Structure,
    /// The loads, superposed.
    pub loads: Vec<CircularLoad>,
    /// Where responses are wanted.
    pub points: Vec<Point>,
}

/// Many structures (each with its loads and points) in parallel; results in the order of `cases`.
pub fn responses_many(cases: &[Case], acc: &Accuracy) -> Result<Vec<Vec<Response>>> {
    cases
        .par_iter()
        .map(|c| evaluate(&c.structure, &c.loads, &c.points, acc, true))
        .collect()
}

pub(crate) fn validate_inputs(
    loads: &[CircularLoad],
    points: &[Point],
    acc: &Accuracy,
) -> Result<()> {
    acc.validate()?;
    crate::error::ensure!(!loads.is_empty(), "loads", "[]", "at least one load");
    // checked without a path first: the path is formatted only for the error's message
    for (i, l) in loads.iter().enumerate() {
        l.validate("")
            .or_else(|_| l.validate(&format!("loads[{i}]")))?;
    }
    for (i, p) in points.iter().enumerate() {
        p.validate("")
            .or_else(|_| p.validate(&format!("points[{i}]")))?;
    }
    Ok(())
}

/// The driver. `subtract_top = false` integrates the raw kernel everywhere (only for tests at depth).
///
/// Points are grouped by the fastest oscillation they see, R = a_max + r_max (in classes a_max·2^(j/2)), and each
/// group gets its own grid, so that points near the load do not pay for the fine panels of far ones.
pub(crate) fn evaluate(
    s: &Structure,
    loads: &[CircularLoad],
    points: &[Point],
    acc: &Accuracy,
    subtract_top: bool,
) -> Result<Vec<Response>> {
    validate_inputs(loads, points, acc)?;
    let n = s.len();
    let layers = s.layers();
    let h0 = layers[0].thickness;
    let a_max = loads.iter().map(|l| l.radius).fold(0.0, f64::max);
    let mut classes: Vec<i32> = Vec::with_capacity(points.len());
    let located: Vec<Located> = points
        .iter()
        .map(|p| {
            let (layer, zl) = s.locate(p.z, p.side);
            let decay = if n == 1 && subtract_top {
                f64::INFINITY // the closed form is the whole answer
            } else if layer == 0 && subtract_top {
                2.0 * h0 - zl
            } else {
                p.z
            };
            let m_max = if decay.is_finite() {
                acc.decay_e_folds / decay
            } else {
                0.0
            };
            let r_far = loads
                .iter()
                .map(|l| (p.x - l.x).hypot(p.y - l.y))
                .fold(0.0, f64::max);
            classes.push((2.0 * ((a_max + r_far) / a_max).log2()).ceil().max(0.0) as i32);
            Located { layer, zl, m_max }
        })
        .collect();
    let length = s.length_scale();
    let consts = LayerConsts::for_structure(s);
    // one kernel table per oscillation class that has something to integrate
    let mut keys: Vec<i32> = classes
        .iter()
        .zip(&located)
        .filter(|(_, l)| l.m_max > 0.0)
        .map(|(c, _)| *c)
        .collect();
    keys.sort_unstable();
    keys.dedup();
    // guard the memory a far point or a very thin top layer would take (nodes grow like m_cut · r)
    for (i, ((c, l), p)) in classes.iter().zip(&located).zip(points).enumerate() {
        let r_osc = a_max * std::f64::consts::SQRT_2.powi(*c);
        check_grid_size(
            l.m_max,
            r_osc,
            acc.nodes_per_panel,
            || format!("points[{i}]"),
            p.z,
        )?;
    }
    // the load weights depend on a load only through its radius: the first load of each radius
    let weight_row: Vec<usize> = loads
        .iter()
        .enumerate()
        .map(|(k, l)| {
            loads
                .iter()
                .position(|o| o.radius.to_bits() == l.radius.to_bits())
                .unwrap_or(k)
        })
        .collect();
    let tables: Vec<(i32, KernelTable, Vec<LoadWeights>)> = keys
        .par_iter()
        .map(|&key| {
            let members = || {
                classes
                    .iter()
                    .zip(points.iter().zip(&located))
                    .filter(move |(c, _)| **c == key)
                    .map(|(_, pl)| pl)
            };
            let m_cut = members().map(|(_, l)| l.m_max).fold(0.0, f64::max);
            let z_max = members().map(|(p, _)| p.z).fold(0.0, f64::max);
            let l_max = length.max(z_max).max(a_max);
            let r_osc = a_max * std::f64::consts::SQRT_2.powi(key);
            let grid = Grid::new(r_osc, m_cut, l_max, acc.nodes_per_panel);
            let table = KernelTable::build(&consts, s, grid, subtract_top);
            // w·a·J1(m a) per node, for the first load of each radius (the rows `weight_row` names;
            // the others stay empty: dual tyres of one radius need one row)
            let lw = loads
                .iter()
                .enumerate()
                .map(|(k, l)| {
                    if weight_row[k] != k {
                        return Vec::new();
                    }
                    table
                        .grid
                        .nodes
                        .iter()
                        .zip(&table.grid.weights)
                        .map(|(&m, &w)| {
                            let aj = w * l.radius * bessel_j0_j1(m * l.radius).1;
                            [aj, aj / m]
                        })
                        .collect()
                })
                .collect();
            (key, table, lw)
        })
        .collect();
    let mu_ref = layers[0].shear_modulus();
    let table_of = |key: i32| {
        tables
            .iter()
            .find(|t| t.0 == key)
            .map(|t| (&t.1, t.2.as_slice()))
    };
    // The radial sums, shared: points at one depth (same class, layer and limit) share each node's
    // kernel fields, and (point, load) pairs at the same distance from loads of the same radius share
    // the whole sum (a design line across dual tyres: two depths, mirror-image distances).
    let geo: Vec<(f64, f64, f64)> = points
        .iter()
        .flat_map(|p| loads.iter().map(move |l| geometry(p, l)))
        .collect();
    let nl = loads.len();
    let mut group_index: BTreeMap<(i32, usize, u64, u64), usize> = BTreeMap::new();
    let mut groups: Vec<DepthGroup> = Vec::new();
    let mut group_of: Vec<Option<usize>> = vec![None; points.len()];
    let mut job_of = vec![0usize; points.len() * nl];
    for (i, (loc, key)) in located.iter().zip(&classes).enumerate() {
        if loc.m_max <= 0.0 {
            continue; // nothing to integrate: the sums stay 0
        }
        let gi = *group_index
            .entry((*key, loc.layer, loc.zl.to_bits(), loc.m_max.to_bits()))
            .or_insert_with(|| {
                groups.push(DepthGroup {
                    key: *key,
                    loc: *loc,
                    jobs: Vec::new(),
                    index: BTreeMap::new(),
                });
                groups.len() - 1
            });
        group_of[i] = Some(gi);
        let g = &mut groups[gi];
        for k in 0..nl {
            let r = geo[i * nl + k].0;
            let next = g.jobs.len();
            let j = *g.index.entry((r.to_bits(), weight_row[k])).or_insert(next);
            if j == next {
                g.jobs.push((r, weight_row[k]));
            }
            job_of[i * nl + k] = j;
        }
    }
    // Work items, in parallel: a group of more than RADIAL_CHUNK jobs in chunks of RADIAL_CHUNK jobs
    // (each chunk evaluates its nodes' fields once); the smaller groups of one table and layer in blocks
    // of up to FIELD_BLOCK groups, which share each node's kernel (one pass over the table for all).
    let mut items: Vec<Vec<(usize, std::ops::Range<usize>)>> = Vec::new();
    let mut small: Vec<usize> = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        if g.jobs.len() > RADIAL_CHUNK {
            items.extend(
                (0..g.jobs.len())
                    .step_by(RADIAL_CHUNK)
                    .map(|a| vec![(gi, a..(a + RADIAL_CHUNK).min(g.jobs.len()))]),
            );
        } else {
            small.push(gi);
        }
    }
    small.sort_by_key(|&gi| (groups[gi].key, groups[gi].loc.layer));
    for run in small.chunk_by(|&a, &b| {
        (groups[a].key, groups[a].loc.layer) == (groups[b].key, groups[b].loc.layer)
    }) {
        items.extend(run.chunks(FIELD_BLOCK).map(|c| {
            c.iter()
                .map(|&gi| (gi, 0..groups[gi].jobs.len()))
                .collect::<Vec<_>>()
        }));
    }
    let sums: Vec<Vec<Vec<[f64; 6]>>> = items
        .par_iter()
        .map(|item| {
            let g0 = &groups[item[0].0];
            match table_of(g0.key) {
                Some(t) => {
                    let members: Vec<(&Located, &[(f64, usize)])> = item
                        .iter()
                        .map(|(gi, range)| (&groups[*gi].loc, &groups[*gi].jobs[range.clone()]))
                        .collect();
                    radial_sums(s, g0.loc.layer, t, &members)
                }
                None => item.iter().map(|(_, r)| vec![[0.0; 6]; r.len()]).collect(),
            }
        })
        .collect();
    // each group's sums in job order (a big group's chunks come in order)
    let mut group_sums: Vec<Vec<[f64; 6]>> = vec![Vec::new(); groups.len()];
    for (item, v) in items.iter().zip(sums) {
        for ((gi, _), v) in item.iter().zip(v) {
            group_sums[*gi].extend(v);
        }
    }
    let out = points
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let loc = &located[i];
            let g = &geo[i * nl..(i + 1) * nl];
            let acc: Vec<[f64; 6]> = match group_of[i] {
                Some(gi) => (0..nl)
                    .map(|k| group_sums[gi][job_of[i * nl + k]])
                    .collect(),
                None => vec![[0.0; 6]; nl],
            };
            assemble(s, loads, p, loc, g, &acc, mu_ref, subtract_top)
        })
        .collect();
    Ok(out)
}

/// Radial jobs per chunk of a depth group: enough to share each node's fields, small enough that a
/// design line's two depths still spread over every thread.
const RADIAL_CHUNK: usize = 16;

/// Depth groups of one table and layer whose fields are evaluated together, tile by tile of the nodes
/// ([`radial_sums`]): each kernel is fetched once for all of them, not once per group (a table is
/// megabytes, a group's reads of it strided).
const FIELD_BLOCK: usize = 8;

/// The points of one depth (class, layer, depth in the layer, integration limit) and their distinct
/// radial sums: (distance r, the index of the first load with this radius), with their index.
struct DepthGroup {
    key: i32,
    loc: Located,
    jobs: Vec<(f64, usize)>,
    index: BTreeMap<(u64, usize), usize>,
}

/// (r, cos, sin) of a point about a load's centre.
fn geometry(p: &Point, l: &CircularLoad) -> (f64, f64, f64) {
    let (dx, dy) = (p.x - l.x, p.y - l.y);
    let r = dx.hypot(dy);
    if r > 0.0 {
        (r, dx / r, dy / r)
    } else {
        (r, 1.0, 0.0)
    }
}

/// Nodes per tile of [`radial_sums`]' field pass (32 kernels of a layer: 6.6 kB).
const FIELD_TILE: usize = 32;

/// A node's factors of J0(mr) and J1(mr) in the sums from its fields `f` and `lw` = [a·w·J1(ma),
/// a·w·J1(ma)/m]: a·w·J1(ma) × [W/m, U/m, S, T, P + Q, Q/m, P, 0], in the lanes (J0, J1) × 4 (one
/// cache line a node; no division per node).
#[inline(always)]
fn weigh(f: [f64; 6], [aj, ajm]: [f64; 2]) -> [f64; 8] {
    [
        ajm * f[F_W],
        ajm * f[F_U],
        aj * f[F_S],
        aj * f[F_T],
        aj * (f[F_P] + f[F_Q]),
        ajm * f[F_Q],
        aj * f[F_P],
        0.0,
    ]
}

/// The remainder integrals [w, u_r, σ_z, τ_rz, σ_r, σ_θ] (per unit pressure) of each member (a depth
/// in `layer` and its jobs: distance r, load-weight row), all of one table: each member's kernel
/// fields at every node it reaches, weighted per load-weight row ([`weigh`]) as they come, tile by
/// tile of [`FIELD_TILE`] nodes (so that a tile's kernels are fetched once for all members), then every
/// job's Bessel products, summed over the nodes in order (so a job's sum has the same bits whatever
/// else is in its work item).
fn radial_sums(
    s: &Structure,
    layer: usize,
    (t, load_weights): (&KernelTable, &[LoadWeights]),
    members: &[(&Located, &[(f64, usize)])],
) -> Vec<Vec<[f64; 6]>> {
    let h = s.layers()[layer].thickness;
    // per member: its nodes (m ≤ its limit), its load-weight rows, their weighted factors (filled in
    // node order, tile by tile)
    struct Member {
        zl: f64,
        n_active: usize,
        rows: Vec<usize>,
        weighted: Vec<Vec<[f64; 8]>>,
    }
    let mut ms: Vec<Member> = members
        .iter()
        .map(|(loc, jobs)| {
            let n_active = t.grid.nodes.partition_point(|&m| m <= loc.m_max);
            let mut rows: Vec<usize> = jobs.iter().map(|j| j.1).collect();
            rows.sort_unstable();
            rows.dedup();
            let weighted = rows.iter().map(|_| Vec::with_capacity(n_active)).collect();
            Member {
                zl: loc.zl,
                n_active,
                rows,
                weighted,
            }
        })
        .collect();
    // a tile's kernels stay in the first-level cache while every member that reaches it takes its
    // fields from them, weighted per row as they come (with several rows, the tile's fields first)
    let n_max = ms.iter().map(|mb| mb.n_active).max().unwrap_or(0);
    let layer_kernels = &t.kernels[layer..];
    for start in (0..n_max).step_by(FIELD_TILE) {
        for mb in ms.iter_mut().filter(|mb| mb.n_active > start) {
            let end = mb.n_active.min(start + FIELD_TILE);
            let nodes = &t.grid.nodes[start..end];
            let kernels = || {
                layer_kernels[start * t.n_layers..]
                    .iter()
                    .step_by(t.n_layers)
            };
            let zl = mb.zl;
            if let [row] = mb.rows[..] {
                mb.weighted[0].extend(
                    nodes
                        .iter()
                        .zip(kernels())
                        .zip(&load_weights[row][start..end])
                        .map(|((&m, k), &lw)| weigh(kernel::fields_at(k, m, zl, h), lw)),
                );
            } else {
                let fields: Vec<[f64; 6]> = nodes
                    .iter()
                    .zip(kernels())
                    .map(|(&m, k)| kernel::fields_at(k, m, zl, h))
                    .collect();
                for (w, &row) in mb.weighted.iter_mut().zip(&mb.rows) {
                    w.extend(
                        fields
                            .iter()
                            .zip(&load_weights[row][start..end])
                            .map(|(&f, &lw)| weigh(f, lw)),
                    );
                }
            }
        }
    }
    ms.iter()
        .zip(members)
        .map(|(mb, (_, jobs))| {
            let nodes = &t.grid.nodes[..mb.n_active];
            jobs.iter()
                .map(|&(r, k)| {
                    let g = &mb.weighted[mb.rows.partition_point(|&x| x < k)];
                    if r >= AXIS_R {
                        sum_nodes::<false>(nodes, g, r)
                    } else {
                        sum_nodes::<true>(nodes, g, r)
                    }
                })
                .collect()
        })
        .collect()
}

/// One job's six sums over the nodes from the weighted factors `g` (see [`radial_sums`]) at
/// distance `r`. The σ_r and σ_θ sums take (Q/m)·J1(mr)/r = Q·J1(mr)/(mr) as one sum Σ (Q/m)·J1(mr)
/// over the nodes, times 1/r at the end; on the axis (`AXIS`, r = 0), J1(mr)/r = m·J1(mr)/(mr) → m/2
/// per node. The nodes increase, so the three pieces of J0/J1 ([`BesselPieces`]) each serve one run of
/// them, summed in node order.
#[inline(always)]
fn sum_nodes<const AXIS: bool>(nodes: &[f64], g: &[[f64; 8]], r: f64) -> [f64; 6] {
    let series_end = nodes.partition_point(|&m| m * r <= BESSEL_SERIES_TO);
    let table_end =
        series_end + nodes[series_end..].partition_point(|&m| m * r < BESSEL_ASYMPTOTIC_FROM);
    let p = BesselPieces::get();
    // Σ g·(J0, J1, J0, J1, J0, J1, J0, J1) (the sixth with m·J1(mr)/(mr) on the axis)
    let mut a = [0.0f64; 8];
    let (n, w) = (&nodes[..series_end], &g[..series_end]);
    add_nodes::<AXIS>(&mut a, n, w, |m| BesselPieces::series(m * r));
    let (n, w) = (&nodes[series_end..table_end], &g[series_end..table_end]);
    // the table takes 8·m·r as m·(8r) (the same bits, a product less per node)
    let r8 = r * BESSEL_TABLE_PER_UNIT;
    add_nodes::<AXIS>(&mut a, n, w, |m| p.table_eighths(m * r8));
    let (n, w) = (&nodes[table_end..], &g[table_end..nodes.len()]);
    add_nodes::<AXIS>(&mut a, n, w, |m| p.hankel(m * r));
    let q = if AXIS { a[5] } else { a[5] * (1.0 / r) };
    [a[0], a[1], a[2], a[3], a[4] - q, a[6] + q]
}

/// Adds the nodes' terms to the eight sums `a` of [`sum_nodes`], J0, J1 and J1/x of m·r from `bessel(m)`.
#[inline(always)]
fn add_nodes<const AXIS: bool>(
    a: &mut [f64; 8],
    nodes: &[f64],
    g: &[[f64; 8]],
    bessel: impl Fn(f64) -> (f64, f64, f64),
) {
    for (&m, g) in nodes.iter().zip(g) {
        let (j0, j1, j1x) = bessel(m);
        let jq = if AXIS { m * j1x } else { j1 };
        let f = [j0, j1, j0, j1, j0, jq, j0, j1];
        for ((s, gk), fk) in a.iter_mut().zip(g).zip(f) {
            *s += gk * fk;
        }
    }
}

/// Below this distance from a load's axis (m) a job takes J1(mr)/(mr) from the Bessel routine rather than
/// J1(mr)·(1/r)/m (in practice only r = 0).
const AXIS_R: f64 = 1e-100;

/// A point's response from its remainder sums `acc` (one per load, [`radial_sums`]) and its geometry
/// about each load `geo` ([`geometry`]): each load's cylindrical fields, the top layer's half-space part
/// added back in closed form, turned to Cartesian and superposed.
#[allow(clippy::too_many_arguments)]
fn assemble(
    s: &Structure,
    loads: &[CircularLoad],
    p: &Point,
    loc: &Located,
    geo: &[(f64, f64, f64)],
    acc: &[[f64; 6]],
    mu_ref: f64,
    subtract_top: bool,
) -> Response {
    let layer = &s.layers()[loc.layer];
    let mut stress = SymmetricTensor::default();
    let mut disp = [0.0; 3];
    for (k, l) in loads.iter().enumerate() {
        let (r, c, sn) = geo[k];
        let q = l.pressure;
        let a = &acc[k];
        let mut cyl = Cylindrical {
            w: q * a[0] / (2.0 * mu_ref),
            ur: q * a[1] / (2.0 * mu_ref),
            sz: q * a[2],
            trz: q * a[3],
            sr: q * a[4],
            st: q * a[5],
        };
        if loc.layer == 0 && subtract_top {
            let top = &s.layers()[0];
            cyl.add(&half_space_response(
                q,
                l.radius,
                top.modulus,
                top.poisson,
                r,
                p.z,
            ));
        }
        // cylindrical → Cartesian
        stress.add(&SymmetricTensor {
            xx: cyl.sr * c * c + cyl.st * sn * sn,
            yy: cyl.sr * sn * sn + cyl.st * c * c,
            zz: cyl.sz,
            yz: cyl.trz * sn,
            xz: cyl.trz * c,
            xy: (cyl.sr - cyl.st) * sn * c,
        });
        disp[0] += cyl.ur * c;
        disp[1] += cyl.ur * sn;
        disp[2] += cyl.w;
    }
    let strain = hooke(&stress, layer.modulus, layer.poisson);
    Response {
        layer: loc.layer,
        stress,
        strain,
        displacement: disp,
    }
}

/// ε = ((1+ν) σ − ν tr(σ) I) / E (tensor shear components).
pub(crate) fn hooke(s: &SymmetricTensor, e: f64, nu: f64) -> SymmetricTensor {
    let tr = s.trace();
    let a = (1.0 + nu) / e;
    let b = nu * tr / e;
    SymmetricTensor {
        xx: a * s.xx - b,
        yy: a * s.yy - b,
        zz: a * s.zz - b,
        yz: a * s.yz,
        xz: a * s.xz,
        xy: a * s.xy,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::Layer;

    #[test]
    fn shared_radial_sums_keep_a_batch_exact() {
        // A design line across dual tyres: two depths, every distance met twice (mirror images). The
        // points of a depth share each node's fields and equal distances share their sums; a point and
        // its mirror image then agree to the bit (xz, yz and u_x change sign), and a batch with every
        // point twice gives each copy the bits of the batch without the copies.
        let s = Structure::new(vec![
            Layer::new(0.1, 3e9, 0.35),
            Layer::new(0.25, 1e8, 0.4),
            Layer::half_space(3e7, 0.45),
        ])
        .unwrap();
        let loads = crate::load::dual_tires(20e3, 690e3, 0.343).unwrap();
        let xs: Vec<f64> = (0..40).map(|i| 0.013 * i as f64).collect();
        let mut pts = Vec::new();
        for &z in &[0.1, 0.35] {
            for &x in &xs {
                pts.push(Point::new(x, 0.02, z));
                pts.push(Point::new(-x, 0.02, z));
            }
        }
        let r = evaluate(&s, &loads, &pts, &Accuracy::default(), true).unwrap();
        for pair in r.chunks(2) {
            let (a, b) = (&pair[0], &pair[1]);
            assert_eq!(a.stress.xx.to_bits(), b.stress.xx.to_bits());
            assert_eq!(a.stress.zz.to_bits(), b.stress.zz.to_bits());
            // exact, with 0 == −0 on the axis of symmetry
            assert!(a.stress.xz == -b.stress.xz);
            assert!(a.displacement[0] == -b.displacement[0]);
            assert_eq!(a.displacement[2].to_bits(), b.displacement[2].to_bits());
        }
        let twice: Vec<Point> = pts.iter().chain(&pts).copied().collect();
        let r2 = evaluate(&s, &loads, &twice, &Accuracy::default(), true).unwrap();
        for (k, x) in r2.iter().enumerate() {
            assert_eq!(x, &r[k % pts.len()]);
        }
    }

    #[test]
    fn raw_quadrature_reproduces_boussinesq_at_depth() {
        // one layer, no subtraction: the quadrature alone must give the closed form
        let s = Structure::new(vec![Layer::half_space(1e8, 0.4)]).unwrap();
        let load = CircularLoad::from_pressure(7e5, 0.1, 0.0, 0.0).unwrap();
        let pts = [
            Point::new(0.0, 0.0, 0.05),
            Point::new(0.1, 0.0, 0.1),
            Point::new(0.35, 0.2, 0.3),
        ];
        let raw = evaluate(&s, &[load], &pts, &Accuracy::default(), false).unwrap();
        let exact = evaluate(&s, &[load], &pts, &Accuracy::default(), true).unwrap();
        for (a, b) in raw.iter().zip(&exact) {
            let scale = b
                .stress
                .to_array()
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            for (x, y) in a.stress.to_array().iter().zip(b.stress.to_array()) {
                assert!((x - y).abs() < 1e-8 * scale, "{a:?}\n{b:?}");
            }
            assert!((a.deflection() - b.deflection()).abs() < 1e-8 * b.deflection().abs());
        }
    }
}
