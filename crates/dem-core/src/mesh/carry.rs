//! Contact history across features: which of last step's contacts of a ball each of this
//! step's takes over (see the module docs of [`crate::mesh`], "Contact history across features").

use super::{MeshContact, MeshFeature, MeshWall};

impl MeshWall {
    /// Maps this step's contacts of one ball (`current`) to last step's (`previous`), so that the
    /// contact history follows a contact across features of one patch: for each current contact,
    /// in order, the index of the previous contact whose history it takes over, or `None` (a new
    /// contact). Preference: the same feature; else a feature sharing a vertex with it; else the
    /// nearest previous point within `reach` (m). Among equals, the nearest point, then the lower
    /// index. Each previous contact is taken at most once.
    pub fn carry_history(
        &self,
        previous: &[MeshContact],
        current: &[MeshContact],
        reach: f64,
    ) -> Vec<Option<usize>> {
        let mut out = Vec::new();
        self.carry_with(
            previous.len(),
            |i| (previous[i].feature, previous[i].point),
            current,
            reach,
            &mut Vec::new(),
            &mut out,
        );
        out
    }

    /// [`carry_history`](Self::carry_history) with the previous contacts given by their count
    /// and a function returning each one's (feature, point), into `out` (cleared first), with
    /// `taken` as scratch: no allocation once the buffers have grown.
    pub(crate) fn carry_with(
        &self,
        n_previous: usize,
        previous: impl Fn(usize) -> (MeshFeature, [f64; 3]),
        current: &[MeshContact],
        reach: f64,
        taken: &mut Vec<bool>,
        out: &mut Vec<Option<usize>>,
    ) {
        out.clear();
        taken.clear();
        taken.resize(n_previous, false);
        let dist = |a: &[f64; 3], b: &[f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        for c in current {
            // The same feature ranks first: the nearest such (contacts are one per feature, so
            // there is at most one) is the choice without looking at the others' vertices.
            let mut best: Option<(u8, f64, usize)> = None;
            for (i, seen) in taken.iter().enumerate() {
                let (pf, pp) = previous(i);
                if !*seen && pf == c.feature {
                    let d = dist(&c.point, &pp);
                    if best.is_none_or(|b| d < b.1) {
                        best = Some((0, d, i));
                    }
                }
            }
            if let Some(b) = best {
                taken[b.2] = true;
                out.push(Some(b.2));
                continue;
            }
            let (cv, cn) = self.feature_vertices(c.feature);
            for (i, seen) in taken.iter().enumerate() {
                if *seen {
                    continue;
                }
                let (pf, pp) = previous(i);
                let d = dist(&c.point, &pp);
                let rank = if pf == c.feature {
                    0
                } else {
                    let (pv, pn) = self.feature_vertices(pf);
                    if cv[..cn].iter().any(|v| pv[..pn].contains(v)) {
                        1
                    } else if d <= reach {
                        2
                    } else {
                        continue;
                    }
                };
                if best.is_none_or(|b| (rank, d) < (b.0, b.1)) {
                    best = Some((rank, d, i));
                }
            }
            out.push(best.map(|b| {
                taken[b.2] = true;
                b.2
            }));
        }
    }
}
