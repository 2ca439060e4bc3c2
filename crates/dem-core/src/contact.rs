//! Contact arrays (one per model and per kind: ball-ball, ball-wall), the force kernels, and the
//! deterministic per-body gather.
//!
//! Kernels: no allocation, no `Result`, no shared writes. Each contact writes only its own output
//! slot; bodies then sum their contacts through a CSR list in a fixed order, so results are
//! bitwise identical for any thread count (no atomics, no locks).

use crate::body::BallStore;
use crate::contact_model::{ContactLaw, Kinematics, LawOut, ModelProps, PairInfo};
use crate::math::{Vec3, cross3, dot3};
use crate::wall::Wall;
use rayon::prelude::*;

/// Contacts per parallel chunk. Fixed, so that per-chunk partial sums do not depend on the
/// thread count. Small enough that the last chunk of a parallel region takes some 10 µs: with
/// 1024 a thread that ran out of work idled up to ~100 µs at a region's end and went to sleep
/// (~5 sleeps per cycle at 5,000 balls), and waking it cost more than the chunking saves
/// (5,000 balls, 2 threads, single runs: speedup 1.14-1.27× with 1024, 1.5-1.7× with 256).
pub(crate) const CHUNK: usize = 256;

/// Balls per parallel chunk of the law of motion and the gathers (fixed, as [`CHUNK`], for
/// the same reason: 5 chunks of 1024 for 5,000 balls left one thread idle for ~100 µs).
pub(crate) const BALL_CHUNK: usize = 256;

/// The contacts of one model and one kind (ball-ball or ball-wall), sorted by their pair key.
#[derive(Debug, Clone)]
pub struct ContactArray<L: ContactLaw> {
    /// (end 1, end 2): ball indices for ball-ball contacts, (ball index, wall index) for
    /// ball-wall contacts. Sorted by [`sort_key`].
    pub keys: Vec<(u32, u32)>,
    /// Assignment-table row that created the contact (`u32::MAX`: created directly, e.g. a bond).
    pub entry: Vec<u32>,
    /// Per-contact model state.
    pub state: Vec<L::State>,
}

impl<L: ContactLaw> Default for ContactArray<L> {
    fn default() -> Self {
        ContactArray {
            keys: Vec::new(),
            entry: Vec::new(),
            state: Vec::new(),
        }
    }
}

impl<L: ContactLaw> ContactArray<L> {
    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.keys.len()
    }
    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
    /// Keeps the contacts for which `keep(k)` is true (order preserved).
    pub(crate) fn retain_index(&mut self, mut keep: impl FnMut(usize) -> bool) {
        let mut w = 0;
        for r in 0..self.keys.len() {
            if keep(r) {
                self.keys.swap(w, r);
                self.entry.swap(w, r);
                self.state.swap(w, r);
                w += 1;
            }
        }
        self.keys.truncate(w);
        self.entry.truncate(w);
        self.state.truncate(w);
    }
    /// Adds a contact at the end (the order is restored by [`Self::merge`] into a sorted array).
    pub(crate) fn push(&mut self, key: (u32, u32), entry: u32, state: L::State) {
        self.keys.push(key);
        self.entry.push(entry);
        self.state.push(state);
    }
    /// Room for exactly `k` more contacts in each column.
    pub(crate) fn reserve_exact(&mut self, k: usize) {
        self.keys.reserve_exact(k);
        self.entry.reserve_exact(k);
        self.state.reserve_exact(k);
    }
    /// Merges new contacts (in any order: they are sorted first, stably, so contacts with the
    /// same key keep their order) into the sorted array. An empty array takes the new columns
    /// over as they are; otherwise they are merged in place from the back (no second copy of the
    /// arrays), old items before new ones with the same key, and the columns grow to their exact
    /// new length (no doubling of their capacity).
    pub(crate) fn merge(&mut self, mut new: ContactArray<L>, ball_ball: bool) {
        if new.is_empty() {
            return;
        }
        let key = |k: (u32, u32)| if ball_ball { sort_key(k) } else { k };
        if !new.keys.is_sorted_by_key(|&k| key(k)) {
            let mut idx: Vec<u32> = (0..new.len() as u32).collect();
            idx.sort_by_key(|&r| key(new.keys[r as usize]));
            let mut seen = vec![false; idx.len()];
            permute_in_place(&mut new.keys, &idx, &mut seen);
            permute_in_place(&mut new.entry, &idx, &mut seen);
            permute_in_place(&mut new.state, &idx, &mut seen);
        }
        if self.is_empty() {
            *self = new;
            return;
        }
        let (m, k) = (self.keys.len(), new.len());
        self.reserve_exact(k);
        let fill = (new.keys[0], new.entry[0], new.state[0]);
        self.keys.resize(m + k, fill.0);
        self.entry.resize(m + k, fill.1);
        self.state.resize(m + k, fill.2);
        let (mut i, mut w) = (m, m + k);
        for n in (0..k).rev() {
            let item = new.keys[n];
            while i > 0 && key(self.keys[i - 1]) > key(item) {
                i -= 1;
                w -= 1;
                self.keys[w] = self.keys[i];
                self.entry[w] = self.entry[i];
                self.state[w] = self.state[i];
            }
            w -= 1;
            self.keys[w] = item;
            self.entry[w] = new.entry[n];
            self.state[w] = new.state[n];
        }
    }
}

/// `v[k] = old v[idx[k]]` for every k, in place (by cycles), so a large array is never copied;
/// `seen` is scratch of `v`'s length.
pub(crate) fn permute_in_place<T: Copy>(v: &mut [T], idx: &[u32], seen: &mut [bool]) {
    seen.iter_mut().for_each(|s| *s = false);
    for start in 0..v.len() {
        if seen[start] {
            continue;
        }
        let first = v[start];
        let mut j = start;
        loop {
            seen[j] = true;
            let src = idx[j] as usize;
            if src == start {
                v[j] = first;
                break;
            }
            v[j] = v[src];
            j = src;
        }
    }
}

/// The order of ball-ball contacts: by (smaller index, larger index), whichever is end 1.
#[inline(always)]
pub fn sort_key(k: (u32, u32)) -> (u32, u32) {
    if k.0 <= k.1 { k } else { (k.1, k.0) }
}

/// Per-contact output of the force pass: the force on end 2 and the moments on both ends about
/// their centres.
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactOut {
    /// Force on end 2 (end 1 receives −force) (N).
    pub force: Vec3,
    /// Moment on end 1 about its centre (N·m).
    pub moment1: Vec3,
    /// Moment on end 2 about its centre (N·m); unused for walls.
    pub moment2: Vec3,
}

/// Per-contact contribution to the diagonal stiffness of its two bodies (time-step estimate).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StiffRow {
    pub trans: Vec3,
    pub rot1: Vec3,
    pub rot2: Vec3,
}

/// Generates [`Contacts`] and [`NewContacts`] from [`crate::contact_model_list!`].
#[macro_export]
#[doc(hidden)]
macro_rules! __contact_arrays {
    (() $( $(#[$cfg:meta])* $variant:ident($law:ident, $props:ident) $bb:ident $bw:ident $bm:ident $doc:literal; )*) => {
        /// All contact arrays of a model: one ball-ball and one ball-wall array per line of
        /// [`crate::contact_model_list!`].
        #[derive(Debug, Clone, Default)]
        pub struct Contacts {
            $(
                $(#[$cfg])*
                #[doc = concat!($doc, ", ball-ball.")]
                pub $bb: ContactArray<$crate::contact_model::$law>,
            )*
            $(
                $(#[$cfg])*
                #[doc = concat!($doc, ", ball-wall.")]
                pub $bw: ContactArray<$crate::contact_model::$law>,
            )*
        }

        /// Contacts about to be added, one list per model (fields named after the model's
        /// ball-ball array), routed by their assignment-table row's [`ModelProps`].
        #[derive(Default)]
        pub(crate) struct NewContacts {
            $( $(#[$cfg])* $bb: NewList<$crate::contact_model::$law>, )*
        }

        impl NewContacts {
            /// Adds a contact `key` made by table row `row` (`props`) between `pair`.
            pub(crate) fn push(&mut self, props: &ModelProps, key: (u32, u32), row: u32, pair: &PairInfo) {
                use $crate::contact_model::ContactLaw as _;
                match props {
                    $(
                        $(#[$cfg])*
                        ModelProps::$variant(p) => self.$bb.push(
                            key,
                            row,
                            $crate::contact_model::$law::new_state(p, pair),
                        ),
                    )*
                }
            }
            /// Room for exactly `k` more contacts of the model of `props` than its list has
            /// room for now (several table rows may use one model).
            pub(crate) fn reserve_more(&mut self, props: &ModelProps, k: usize) {
                match props {
                    $(
                        $(#[$cfg])*
                        ModelProps::$variant(_) => {
                            let a = &mut self.$bb;
                            a.reserve_exact(a.keys.capacity() - a.len() + k);
                        }
                    )*
                }
            }
            /// Number of contacts.
            pub(crate) fn len(&self) -> usize {
                let mut n = 0;
                $( $(#[$cfg])* { n += self.$bb.len(); } )*
                n
            }
            /// Merges the lists into the ball-ball (`bb`) or ball-wall arrays.
            pub(crate) fn merge_into(self, c: &mut Contacts, bb: bool) {
                $(
                    $(#[$cfg])*
                    if bb {
                        c.$bb.merge(self.$bb, true);
                    } else {
                        c.$bw.merge(self.$bb, false);
                    }
                )*
            }
        }
    };
}
crate::contact_model_list!(__contact_arrays!());

/// New contacts of one model, in the order they were found (sorted by [`ContactArray::merge`]).
type NewList<L> = ContactArray<L>;

/// Applies `$body` to every contact array in a fixed order (the ball-ball arrays in the order of
/// [`crate::contact_model_list!`], then the ball-wall arrays), binding the array to `$arr`, a bool
/// `$bb` (ball-ball?) and the law type to `$law`.
#[macro_export]
#[doc(hidden)]
macro_rules! for_each_contact_array {
    ($contacts:expr, |$arr:ident, $bb:ident, $law:ident| $body:block) => {
        $crate::contact_model_list!(__each_contact_array!(__borrow_mut ($contacts) $arr $bb $law $body))
    };
}

/// Same as [`for_each_contact_array!`] with shared references.
#[macro_export]
#[doc(hidden)]
macro_rules! for_each_contact_array_ref {
    ($contacts:expr, |$arr:ident, $bb:ident, $law:ident| $body:block) => {
        $crate::contact_model_list!(__each_contact_array!(__borrow_ref ($contacts) $arr $bb $law $body))
    };
}

/// `&mut` of a place (for [`__each_contact_array!`]).
#[macro_export]
#[doc(hidden)]
macro_rules! __borrow_mut {
    ($place:expr) => {
        &mut $place
    };
}

/// `&` of a place (for [`__each_contact_array!`]).
#[macro_export]
#[doc(hidden)]
macro_rules! __borrow_ref {
    ($place:expr) => {
        &$place
    };
}

/// The expansion of [`for_each_contact_array!`] over the lines of [`crate::contact_model_list!`].
#[macro_export]
#[doc(hidden)]
macro_rules! __each_contact_array {
    (($borrow:ident ($contacts:expr) $arr:ident $bbv:ident $lawv:ident $body:block)
     $( $(#[$cfg:meta])* $variant:ident($law:ident, $props:ident) $bb:ident $bw:ident $bm:ident $doc:literal; )*) => {{
        $(
            $(#[$cfg])*
            {
                #[allow(dead_code)]
                type $lawv = $crate::contact_model::$law;
                let $bbv = true;
                let $arr = $crate::$borrow!($contacts.$bb);
                $body
            }
        )*
        $(
            $(#[$cfg])*
            {
                #[allow(dead_code)]
                type $lawv = $crate::contact_model::$law;
                let $bbv = false;
                let $arr = $crate::$borrow!($contacts.$bw);
                $body
            }
        )*
    }};
}

impl Contacts {
    /// Total number of contacts (all models, both kinds).
    pub fn len(&self) -> usize {
        let mut n = 0;
        for_each_contact_array_ref!(self, |a, _bb, L| {
            n += a.len();
        });
        n
    }
    /// True when there are no contacts.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Read-only views of the ball columns the ball-ball kernel reads, with reads that skip the
/// bounds check once a chunk's keys are known to index balls ([`BallView::check`]).
#[derive(Clone, Copy)]
pub(crate) struct BallView<'a> {
    pos: &'a [Vec3],
    vel: &'a [Vec3],
    spin: &'a [Vec3],
    radius: &'a [f64],
    /// The length of the shortest column: every index below it is valid in all four.
    len: usize,
}

impl<'a> BallView<'a> {
    pub(crate) fn new(b: &'a BallStore) -> Self {
        let len = b
            .pos
            .len()
            .min(b.vel.len())
            .min(b.spin.len())
            .min(b.radius.len());
        BallView {
            pos: &b.pos,
            vel: &b.vel,
            spin: &b.spin,
            radius: &b.radius,
            len,
        }
    }
    /// The keys of a chunk of ball-ball contacts, checked to index balls: panics unless every
    /// end of `keys` is below the ball count. One vectorisable pass over the keys instead of
    /// eight bounds checks per contact in the kernels.
    #[inline(always)]
    pub(crate) fn check(self, keys: &'a [(u32, u32)]) -> ChunkKeys<'a> {
        let max = keys.iter().fold(0u32, |m, &(i, j)| m.max(i).max(j));
        assert!(
            keys.is_empty() || (max as usize) < self.len,
            "contact key {max} beyond the {} balls",
            self.len
        );
        ChunkKeys { keys, view: self }
    }
}

/// One end of a ball-ball contact: position, velocity, spin, radius.
pub(crate) type End<'a> = (&'a Vec3, &'a Vec3, &'a Vec3, f64);

/// Contact keys whose ends are known to index the balls of `view` (made only by
/// [`BallView::check`]), so the kernels read the ends without bounds checks.
#[derive(Clone, Copy)]
pub(crate) struct ChunkKeys<'a> {
    keys: &'a [(u32, u32)],
    view: BallView<'a>,
}

impl<'a> ChunkKeys<'a> {
    /// Number of contacts.
    #[inline(always)]
    pub(crate) fn len(&self) -> usize {
        self.keys.len()
    }
    /// Keys `range` (the invariant holds for any part).
    #[inline(always)]
    pub(crate) fn part(&self, range: std::ops::Range<usize>) -> ChunkKeys<'a> {
        ChunkKeys {
            keys: &self.keys[range],
            view: self.view,
        }
    }
    /// The two ends of contact `k`.
    #[inline(always)]
    #[allow(unsafe_code)]
    pub(crate) fn ends(&self, k: usize) -> (End<'a>, End<'a>) {
        assert!(
            k < self.keys.len(),
            "contact {k} beyond the chunk's {}",
            self.keys.len()
        );
        // SAFETY: checked just above.
        unsafe { self.ends_unchecked(k) }
    }
    /// [`ChunkKeys::ends`] without the check of `k`.
    ///
    /// # Safety
    /// `k` is below [`ChunkKeys::len`].
    #[inline(always)]
    #[allow(unsafe_code)]
    pub(crate) unsafe fn ends_unchecked(&self, k: usize) -> (End<'a>, End<'a>) {
        debug_assert!(k < self.keys.len());
        // SAFETY: the caller's contract.
        let (i, j) = unsafe { *self.keys.get_unchecked(k) };
        let (i, j) = (i as usize, j as usize);
        let v = &self.view;
        debug_assert!(i < v.len && j < v.len);
        // SAFETY: a `ChunkKeys` is made only by `BallView::check`, which asserted that both
        // ends of every key are below `v.len`, the length of the shortest of the four columns;
        // the columns are borrowed for 'a, so they cannot shrink meanwhile.
        unsafe {
            (
                (
                    v.pos.get_unchecked(i),
                    v.vel.get_unchecked(i),
                    v.spin.get_unchecked(i),
                    *v.radius.get_unchecked(i),
                ),
                (
                    v.pos.get_unchecked(j),
                    v.vel.get_unchecked(j),
                    v.spin.get_unchecked(j),
                    *v.radius.get_unchecked(j),
                ),
            )
        }
    }
}

/// Geometry and relative motion of a ball-ball contact (hill memo Eq. 3-6; the contact point is
/// centred in the overlap or gap), from the branch vector d = x₂ − x₁, its length and the gap.
/// Returns the kinematics and the lever arms l₁ = R₁ + g/2, l₂ = R₂ + g/2 (the contact point is
/// at x₁ + l₁ n̂ = x₂ − l₂ n̂).
///
/// With r_c1 = l₁ n̂ and r_c2 = −l₂ n̂ the relative velocity at the contact point,
/// (v₂ + ω₂ × r_c2) − (v₁ + ω₁ × r_c1), is (v₂ − v₁) − (l₁ ω₁ + l₂ ω₂) × n̂: one cross product.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kin_ball_ball_from(
    v1: &Vec3,
    w1: &Vec3,
    r1: f64,
    v2: &Vec3,
    w2: &Vec3,
    r2: f64,
    d: Vec3,
    dist: f64,
    gap: f64,
    dt: f64,
) -> (Kinematics, f64, f64) {
    let n = if dist > 0.0 {
        d * (1.0 / dist)
    } else {
        Vec3::x()
    };
    let l1 = r1 + 0.5 * gap;
    let l2 = r2 + 0.5 * gap;
    let arm = w1 * l1 + w2 * l2;
    (
        Kinematics {
            n,
            gap,
            vel: (v2 - v1) - cross3(&arm, &n),
            spin: w2 - w1,
            dt,
        },
        l1,
        l2,
    )
}

/// Geometry and relative motion of a ball-wall contact; `None` when the ball is beyond the
/// wall's extent (the contact is then treated as wide open).
#[inline(always)]
pub(crate) fn kin_ball_wall(
    b: &BallStore,
    i: usize,
    w: &Wall,
    dt: f64,
) -> Option<(Kinematics, Vec3, Vec3)> {
    let r1 = b.radius[i];
    let g = w.contact_geom(&b.pos[i], r1)?;
    let rc1 = g.n * (r1 + 0.5 * g.gap);
    let vc1 = b.vel[i] + b.spin[i].cross(&rc1);
    Some((
        Kinematics {
            n: g.n,
            gap: g.gap,
            vel: g.wall_vel - vc1,
            spin: -b.spin[i],
            dt,
        },
        rc1,
        g.wall_vel,
    ))
}

/// What the balls do to one wall in a force pass.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WallAcc {
    /// Total force on the wall (N).
    pub force: Vec3,
    /// Σ F_c·n̂_c (compressive > 0) (N).
    pub normal_force: f64,
    /// Σ k_n of the active contacts (N/m).
    pub kn: f64,
    /// Number of active contacts.
    pub contacts: u32,
    /// Σ F_c·v_wall (W): the power the balls take from the wall's motion, negated.
    pub power: f64,
}

/// Output of one kernel run over an array.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct KernelReport {
    /// Index (in the array) of the first contact whose overlap exceeds the allowed ratio.
    pub first_overlap: Option<usize>,
}

/// What the force pass and the time-step estimate ask of a model beyond [`ContactLaw`]: whether a
/// contact's overlap is checked, the kernel that runs a chunk of its ball-ball contacts and the one
/// that gives their stiffness rows. Every method has a default (the scalar kernels), so a model
/// that needs nothing special implements it with an empty `impl`.
pub(crate) trait ContactKernel: ContactLaw + Sized {
    /// False for contacts whose overlap is not checked against the allowed ratio (bonded linear
    /// parallel bond contacts: grid balls overlap by construction). The default: checked.
    fn check_overlap(_s: &Self::State) -> bool {
        true
    }
    /// The force pass over one chunk of ball-ball contacts (`keys`, `st`, `os`, `ws` aligned);
    /// returns the index in the chunk of the first contact overlapping beyond `ratio` × the
    /// smaller radius, or `usize::MAX`. The default runs [`scalar_chunk_bb`]; a model may
    /// override it with a kernel of its own that gives the same bits.
    #[inline(always)]
    fn chunk_bb<const ENERGY: bool>(
        keys: ChunkKeys,
        st: &mut [Self::State],
        os: &mut [ContactOut],
        ws: Option<&mut [[f64; 2]]>,
        dt: f64,
        ratio: f64,
    ) -> usize {
        scalar_chunk_bb::<Self, ENERGY>(keys, st, os, ws, dt, ratio)
    }
    /// The time-step estimate's stiffness rows of a run of ball-ball contacts (`keys[k]`, `st[k]`
    /// → `out[k]`). The default evaluates [`stiffness_row_from`] per contact; a model may override
    /// it with a kernel that gives the same bits.
    #[inline(always)]
    fn rows_bb(
        keys: &[(u32, u32)],
        st: &[Self::State],
        pos: &[Vec3],
        radius: &[f64],
        out: &mut [StiffRow],
    ) {
        for ((&key, s), r) in keys.iter().zip(st).zip(out.iter_mut()) {
            *r = scalar_row_bb::<Self>(key, s, pos, radius);
        }
    }
}

/// The stiffness row of one ball-ball contact (`key`, state `s`): [`stiffness_row_from`] with the
/// model's stiffnesses (the default of [`ContactKernel::rows_bb`], per contact).
#[inline(always)]
pub(crate) fn scalar_row_bb<L: ContactLaw>(
    key: (u32, u32),
    s: &L::State,
    pos: &[Vec3],
    radius: &[f64],
) -> StiffRow {
    let (i, j) = (key.0 as usize, key.1 as usize);
    stiffness_row_from(&L::stiffness(s), &pos[i], &pos[j], radius[i], radius[j])
}

/// The output of a ball-ball contact: with r_c1 = l₁ n̂ and r_c2 = −l₂ n̂ the moments
/// r_c1 × (−F) − M and r_c2 × F + M are −l₁ (n̂ × F) − M and −l₂ (n̂ × F) + M.
#[inline(always)]
fn write_out_bb(o: &mut ContactOut, lo: &LawOut, n: &Vec3, l1: f64, l2: f64) {
    let t = cross3(n, &lo.force);
    o.force = lo.force;
    o.moment1 = -(t * l1) - lo.moment;
    o.moment2 = -(t * l2) + lo.moment;
}

#[inline(always)]
pub(crate) fn write_out(o: &mut ContactOut, lo: &LawOut, rc1: &Vec3, rc2: &Vec3) {
    o.force = lo.force;
    o.moment1 = rc1.cross(&(-lo.force)) - lo.moment;
    o.moment2 = rc2.cross(&lo.force) + lo.moment;
}

/// The force pass over one chunk of ball-ball contacts, one contact at a time (see
/// [`ContactKernel::chunk_bb`]).
#[inline(always)]
pub(crate) fn scalar_chunk_bb<L: ContactLaw + ContactKernel, const ENERGY: bool>(
    keys: ChunkKeys,
    st: &mut [L::State],
    os: &mut [ContactOut],
    mut ws: Option<&mut [[f64; 2]]>,
    dt: f64,
    max_overlap_ratio: f64,
) -> usize {
    let mut bad = usize::MAX;
    let n = keys.len().min(st.len()).min(os.len());
    for (k, (s, o)) in st[..n].iter_mut().zip(os[..n].iter_mut()).enumerate() {
        let ((p1, v1, w1, ri), (p2, v2, w2, rj)) = keys.ends(k);
        let d = p2 - p1;
        let dist = dot3(&d, &d).sqrt();
        let gap = dist - ri - rj;
        if L::open_update(s, gap) {
            *o = ContactOut::default();
            if ENERGY && let Some(w) = ws.as_deref_mut() {
                w[k] = [0.0, 0.0];
            }
            continue;
        }
        let (kin, l1, l2) = kin_ball_ball_from(v1, w1, ri, v2, w2, rj, d, dist, gap, dt);
        let lo = L::force::<ENERGY>(s, &kin);
        write_out_bb(o, &lo, &kin.n, l1, l2);
        if ENERGY && let Some(w) = ws.as_deref_mut() {
            w[k] = [lo.slip, lo.dashpot];
        }
        if -kin.gap > max_overlap_ratio * ri.min(rj) && L::check_overlap(s) && bad == usize::MAX {
            bad = k;
        }
    }
    bad
}

/// The force pass over ball-ball contacts of one model.
pub(crate) fn forces_ball_ball<L: ContactKernel, const ENERGY: bool>(
    arr: &mut ContactArray<L>,
    balls: &BallStore,
    dt: f64,
    out: &mut [ContactOut],
    work: &mut [[f64; 2]],
    max_overlap_ratio: f64,
) -> KernelReport {
    let keys = &arr.keys;
    let view = BallView::new(balls);
    let body =
        |c0: usize, st: &mut [L::State], os: &mut [ContactOut], ws: Option<&mut [[f64; 2]]>| {
            let ks = view.check(&keys[c0..c0 + st.len()]);
            let bad = L::chunk_bb::<ENERGY>(ks, st, os, ws, dt, max_overlap_ratio);
            if bad == usize::MAX { bad } else { c0 + bad }
        };
    let first = if ENERGY {
        arr.state
            .par_chunks_mut(CHUNK)
            .zip(out.par_chunks_mut(CHUNK))
            .zip(work.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(ci, ((st, os), ws))| body(ci * CHUNK, st, os, Some(ws)))
            .min()
    } else {
        arr.state
            .par_chunks_mut(CHUNK)
            .zip(out.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(ci, (st, os))| body(ci * CHUNK, st, os, None))
            .min()
    };
    KernelReport {
        first_overlap: first.filter(|&b| b != usize::MAX),
    }
}

/// Ball-wall contacts per parallel chunk (fixed, so the per-chunk wall sums, added in chunk
/// order, do not depend on the thread count). These arrays hold a few thousand contacts at
/// most; a sequential pass over them capped the speedup (~4 % of a cycle on one thread).
pub(crate) const WALL_CHUNK: usize = 256;

impl WallAcc {
    fn add(&mut self, o: &WallAcc) {
        self.force += o.force;
        self.normal_force += o.normal_force;
        self.kn += o.kn;
        self.contacts += o.contacts;
        self.power += o.power;
    }
}

/// The force pass over ball-wall contacts of one model, in parallel chunks of [`WALL_CHUNK`];
/// each chunk sums its wall loads, and the chunk sums are added to `loads` in chunk order.
#[allow(clippy::too_many_arguments)]
pub(crate) fn forces_ball_wall<L: ContactKernel, const ENERGY: bool>(
    arr: &mut ContactArray<L>,
    balls: &BallStore,
    walls: &[Wall],
    dt: f64,
    out: &mut [ContactOut],
    work: &mut [[f64; 2]],
    loads: &mut [WallAcc],
    max_overlap_ratio: f64,
) -> KernelReport {
    let n = arr.keys.len();
    let nw = walls.len();
    if n == 0 || nw == 0 {
        return KernelReport::default();
    }
    let keys = &arr.keys;
    let mut partial = vec![WallAcc::default(); n.div_ceil(WALL_CHUNK) * nw];
    let body = |c0: usize,
                st: &mut [L::State],
                os: &mut [ContactOut],
                mut ws: Option<&mut [[f64; 2]]>,
                acc: &mut [WallAcc]|
     -> usize {
        let mut bad = usize::MAX;
        for (k, (s, o)) in st.iter_mut().zip(os.iter_mut()).enumerate() {
            let (i, wu) = (keys[c0 + k].0 as usize, keys[c0 + k].1 as usize);
            let Some((kin, rc1, wall_vel)) = kin_ball_wall(balls, i, &walls[wu], dt) else {
                // Beyond the wall's extent: wide open (a wet bridge ruptures).
                let far = Kinematics {
                    n: Vec3::x(),
                    gap: f64::INFINITY,
                    vel: Vec3::zeros(),
                    spin: Vec3::zeros(),
                    dt,
                };
                let lo = L::force::<ENERGY>(s, &far);
                write_out(o, &lo, &Vec3::zeros(), &Vec3::zeros());
                if ENERGY && let Some(w) = ws.as_deref_mut() {
                    w[k] = [0.0, 0.0];
                }
                continue;
            };
            if L::open_update(s, kin.gap) {
                *o = ContactOut::default();
                if ENERGY && let Some(w) = ws.as_deref_mut() {
                    w[k] = [0.0, 0.0];
                }
                continue;
            }
            let lo = L::force::<ENERGY>(s, &kin);
            write_out(o, &lo, &rc1, &Vec3::zeros());
            if ENERGY && let Some(w) = ws.as_deref_mut() {
                w[k] = [lo.slip, lo.dashpot];
            }
            let a = &mut acc[wu];
            a.force += lo.force;
            a.normal_force += lo.force.dot(&kin.n);
            a.power += lo.force.dot(&wall_vel);
            if L::active(s) {
                a.kn += L::stiffness(s).kn;
                a.contacts += 1;
            }
            if -kin.gap > max_overlap_ratio * balls.radius[i]
                && L::check_overlap(s)
                && bad == usize::MAX
            {
                bad = c0 + k;
            }
        }
        bad
    };
    let first = if ENERGY {
        arr.state
            .par_chunks_mut(WALL_CHUNK)
            .zip(out.par_chunks_mut(WALL_CHUNK))
            .zip(work.par_chunks_mut(WALL_CHUNK))
            .zip(partial.par_chunks_mut(nw))
            .enumerate()
            .map(|(ci, (((st, os), ws), acc))| body(ci * WALL_CHUNK, st, os, Some(ws), acc))
            .min()
    } else {
        arr.state
            .par_chunks_mut(WALL_CHUNK)
            .zip(out.par_chunks_mut(WALL_CHUNK))
            .zip(partial.par_chunks_mut(nw))
            .enumerate()
            .map(|(ci, ((st, os), acc))| body(ci * WALL_CHUNK, st, os, None, acc))
            .min()
    };
    for chunk in partial.chunks(nw) {
        for (l, p) in loads.iter_mut().zip(chunk) {
            l.add(p);
        }
    }
    KernelReport {
        first_overlap: first.filter(|&b| b != usize::MAX),
    }
}

/// The stiffness row of a ball-ball contact with stiffnesses `st` between balls at `p1`, `p2`
/// of radii `r1`, `r2` (the four-lane version in `kernel` performs these operations in order).
#[inline(always)]
pub(crate) fn stiffness_row_from(
    st: &crate::contact_model::Stiffness,
    p1: &Vec3,
    p2: &Vec3,
    r1: f64,
    r2: f64,
) -> StiffRow {
    let d = p2 - p1;
    let dist = d.norm();
    let n = if dist > 0.0 { d / dist } else { Vec3::x() };
    let gap = dist - r1 - r2;
    stiff_row(st, &n, r1 + 0.5 * gap, r2 + 0.5 * gap)
}

/// The stiffness row of ball-wall contact `c`.
#[inline(always)]
pub(crate) fn stiffness_row_bw<L: ContactLaw>(
    arr: &ContactArray<L>,
    balls: &BallStore,
    walls: &[Wall],
    c: usize,
) -> StiffRow {
    let (i, w) = arr.keys[c];
    let i = i as usize;
    let st = L::stiffness(&arr.state[c]);
    match walls[w as usize].contact_geom(&balls.pos[i], balls.radius[i]) {
        Some(g) => stiff_row(&st, &g.n, balls.radius[i] + 0.5 * g.gap, 0.0),
        None => StiffRow::default(),
    }
}

#[inline(always)]
pub(crate) fn stiff_row(
    st: &crate::contact_model::Stiffness,
    n: &Vec3,
    l1: f64,
    l2: f64,
) -> StiffRow {
    let n2 = n.component_mul(n);
    let one = Vec3::repeat(1.0);
    let perp = one - n2;
    StiffRow {
        trans: n2 * st.kn + perp * st.ks,
        rot1: perp * (st.ks * l1 * l1 + st.kb) + n2 * st.kt,
        rot2: perp * (st.ks * l2 * l2 + st.kb) + n2 * st.kt,
    }
}

/// The body → contact incidence list: for body `b`, `entries[start[b]..split[b]]` are the
/// global indices of the contacts where it is end 1, `entries[split[b]..start[b+1]]` those where
/// it is end 2 — each in the fixed array order.
#[derive(Debug, Clone, Default)]
pub(crate) struct Csr {
    start: Vec<u32>,
    split: Vec<u32>,
    entries: Vec<u32>,
    /// The number of contacts it was built for: every entry is below it.
    contacts: usize,
}

impl Csr {
    /// Builds the list from the arrays, in the fixed array order, contacts in array order, then
    /// `extra`: one more entry per item, with its ball as end 1 (the ball–mesh pairs).
    pub(crate) fn build(n_balls: usize, contacts: &Contacts, extra: &[u32]) -> Csr {
        let mut c1 = vec![0u32; n_balls];
        let mut c2 = vec![0u32; n_balls];
        for_each_contact_array_ref!(contacts, |a, bb, L| {
            for &(i, j) in &a.keys {
                c1[i as usize] += 1;
                if bb {
                    c2[j as usize] += 1;
                }
            }
        });
        for &i in extra {
            c1[i as usize] += 1;
        }
        let mut start = vec![0u32; n_balls + 1];
        let mut split = vec![0u32; n_balls];
        for b in 0..n_balls {
            split[b] = start[b] + c1[b];
            start[b + 1] = split[b] + c2[b];
        }
        let mut f1 = start[..n_balls].to_vec();
        let mut f2 = split.clone();
        let mut entries = vec![0u32; start[n_balls] as usize];
        let mut g = 0u32;
        for_each_contact_array_ref!(contacts, |a, bb, L| {
            for &(i, j) in &a.keys {
                entries[f1[i as usize] as usize] = g;
                f1[i as usize] += 1;
                if bb {
                    entries[f2[j as usize] as usize] = g;
                    f2[j as usize] += 1;
                }
                g += 1;
            }
        });
        for &i in extra {
            entries[f1[i as usize] as usize] = g;
            f1[i as usize] += 1;
            g += 1;
        }
        Csr {
            start,
            split,
            entries,
            contacts: g as usize,
        }
    }

    /// The contacts of body `b`: (those where it is end 1, those where it is end 2).
    #[inline(always)]
    pub(crate) fn of(&self, b: usize) -> (&[u32], &[u32]) {
        let (s, mid, e) = (
            self.start[b] as usize,
            self.split[b] as usize,
            self.start[b + 1] as usize,
        );
        (&self.entries[s..mid], &self.entries[mid..e])
    }
}

/// The CSR and the contact outputs of one run of balls, checked once (every ball of the run has
/// its three CSR offsets, every entry indexes an output), so that [`GatherView::sum`] reads
/// them without bounds checks.
#[derive(Clone, Copy)]
pub(crate) struct GatherView<'a> {
    /// `start[b0..=b1]`.
    start: &'a [u32],
    /// `split[b0..b1]`.
    split: &'a [u32],
    entries: &'a [u32],
    out: &'a [ContactOut],
}

impl Csr {
    /// The gather view of balls `balls` (panics unless the CSR covers them and `out` holds
    /// every contact the CSR was built for).
    #[inline(always)]
    pub(crate) fn view<'a>(
        &'a self,
        out: &'a [ContactOut],
        balls: std::ops::Range<usize>,
    ) -> GatherView<'a> {
        assert!(
            out.len() >= self.contacts,
            "contact outputs and CSR out of step"
        );
        GatherView {
            start: &self.start[balls.start..balls.end + 1],
            split: &self.split[balls],
            entries: &self.entries,
            out,
        }
    }
}

impl GatherView<'_> {
    /// The contact force and moment on the `k`-th ball of the view: its CSR entries summed in
    /// their fixed order (those where it is end 1, then those where it is end 2). Panics unless
    /// `k` is in the view's range.
    #[inline(always)]
    #[allow(unsafe_code)]
    pub(crate) fn sum(&self, k: usize) -> (Vec3, Vec3) {
        let mid = self.split[k] as usize;
        // SAFETY: `start` is one longer than `split`, so `k + 1` is in it. `Csr::build` makes
        // `start[b] <= split[b] <= start[b + 1] <= entries.len()` for every ball and writes
        // only entries below `contacts`, which `Csr::view` checked `out` to hold; the fields
        // are private to this module and never changed after the build.
        unsafe {
            let (s, e) = (
                *self.start.get_unchecked(k) as usize,
                *self.start.get_unchecked(k + 1) as usize,
            );
            debug_assert!(s <= mid && mid <= e && e <= self.entries.len());
            let mut fa = Vec3::zeros();
            let mut ma = Vec3::zeros();
            for &en in self.entries.get_unchecked(s..mid) {
                let o = self.out.get_unchecked(en as usize);
                fa -= o.force;
                ma += o.moment1;
            }
            for &en in self.entries.get_unchecked(mid..e) {
                let o = self.out.get_unchecked(en as usize);
                fa += o.force;
                ma += o.moment2;
            }
            (fa, ma)
        }
    }
}

/// Sums contact forces and moments into each ball (parallel over balls, fixed order per ball).
pub(crate) fn gather(csr: &Csr, out: &[ContactOut], force: &mut [Vec3], moment: &mut [Vec3]) {
    force
        .par_chunks_mut(BALL_CHUNK)
        .zip(moment.par_chunks_mut(BALL_CHUNK))
        .enumerate()
        .for_each(|(ci, (fs, ms))| {
            let b0 = ci * BALL_CHUNK;
            let view = csr.view(out, b0..b0 + fs.len());
            for (k, (f, m)) in fs.iter_mut().zip(ms.iter_mut()).enumerate() {
                (*f, *m) = view.sum(k);
            }
        });
}
