//! The dense index of each ball id.

/// The dense index of each ball id. Ids are 1, 2, … in order of creation and never reused, so a
/// table indexed by id (4 B per id ever given out; `u32::MAX`: no such ball) stands in for a hash
/// map (36 B per ball at 10⁶ balls).
#[derive(Debug, Clone, Default)]
pub(crate) struct IdIndex(Vec<u32>);

const NONE: u32 = u32::MAX;

impl IdIndex {
    /// The index of every id of `ids` (dense order).
    pub(crate) fn of(ids: &[u64]) -> Self {
        let top = ids.iter().copied().max().map_or(0, |m| m as usize + 1);
        let mut t = vec![NONE; top];
        for (k, &id) in ids.iter().enumerate() {
            t[id as usize] = k as u32;
        }
        IdIndex(t)
    }
    /// The dense index of ball `id`, if there is one.
    #[inline]
    pub(crate) fn get(&self, id: u64) -> Option<u32> {
        usize::try_from(id)
            .ok()
            .and_then(|i| self.0.get(i))
            .copied()
            .filter(|&k| k != NONE)
    }
    /// Room for ids up to `top - 1` without growing by doubling.
    pub(crate) fn reserve_to(&mut self, top: u64) {
        let top = top as usize;
        self.0.reserve_exact(top.saturating_sub(self.0.len()));
    }
    /// Ball `id` is at dense index `k`.
    pub(crate) fn insert(&mut self, id: u64, k: u32) {
        let i = id as usize;
        if i >= self.0.len() {
            self.0.resize(i + 1, NONE);
        }
        self.0[i] = k;
    }
}

impl std::ops::Index<&u64> for IdIndex {
    type Output = u32;
    /// The dense index of ball `id`; panics when there is none.
    fn index(&self, id: &u64) -> &u32 {
        match self.0.get(*id as usize) {
            Some(k) if *k != NONE => k,
            _ => panic!("no ball with id {id}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_map_to_their_dense_index() {
        let mut t = IdIndex::of(&[3, 1, 7]);
        assert_eq!((t.get(3), t.get(1), t.get(7)), (Some(0), Some(1), Some(2)));
        assert_eq!(
            (t.get(0), t.get(2), t.get(8), t.get(u64::MAX)),
            (None, None, None, None)
        );
        assert_eq!(t[&7], 2);
        t.reserve_to(10);
        t.insert(9, 3);
        assert_eq!(t.get(9), Some(3));
        assert_eq!(t.get(8), None);
        assert_eq!(IdIndex::of(&[]).get(1), None);
    }
}
