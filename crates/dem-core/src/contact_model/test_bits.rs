//! Bit patterns of contact outputs and states, for the kernels' tests (the four-lane paths
//! against the scalar one, bit for bit).

use super::ContactLaw;
use crate::contact::ContactOut;

/// The force's and both moments' bits.
pub(crate) fn out(o: &ContactOut) -> [u64; 9] {
    let mut b = [0u64; 9];
    for k in 0..3 {
        b[k] = o.force[k].to_bits();
        b[3 + k] = o.moment1[k].to_bits();
        b[6 + k] = o.moment2[k].to_bits();
    }
    b
}

/// The bits of every number of a contact state (its checkpoint columns).
pub(crate) fn state<L: ContactLaw>(s: &L::State) -> Vec<u64> {
    let mut v = Vec::new();
    L::pack(s, &mut v);
    v.iter().map(|x| x.to_bits()).collect()
}
