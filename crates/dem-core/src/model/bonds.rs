//! Moisture (make_wet / make_dry, hill memo §1.8), parallel bonds, and per-contact properties.

use super::*;

impl Model {
    // ------------------------------------------------------------------ moisture and bonds

    /// make_wet(ψ, g_m) (hill memo §1.8): every hill contact whose gap is at most `moisture_gap`
    /// becomes wet with suction `suction`; contacts are first created for all routed pairs within
    /// the moisture gap. Returns the number of contacts made wet.
    pub fn make_wet(&mut self, suction: f64, moisture_gap: f64) -> Result<usize> {
        crate::error::check_non_negative("suction", suction)?;
        crate::error::check_non_negative("moisture_gap", moisture_gap)?;
        self.create_contacts_within(moisture_gap)?;
        let b = &self.balls;
        let mut n = 0;
        let arr = &mut self.contacts.hill_bb;
        for (c, &(i, j)) in arr.keys.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            let gap = (b.pos[j] - b.pos[i]).norm() - b.radius[i] - b.radius[j];
            if gap <= moisture_gap + touch_tol(b.radius[i], b.radius[j]) {
                arr.state[c].make_wet(suction);
                n += 1;
            }
        }
        let walls = &self.walls;
        let arr = &mut self.contacts.hill_bw;
        for (c, &(i, w)) in arr.keys.iter().enumerate() {
            if let Some(g) =
                walls[w as usize].contact_geom(&b.pos[i as usize], b.radius[i as usize])
                && g.gap <= moisture_gap + TOUCH * b.radius[i as usize]
            {
                arr.state[c].make_wet(suction);
                n += 1;
            }
        }
        self.changes.contact_states_changed();
        Ok(n)
    }

    /// make_dry (hill memo §1.8): every hill contact becomes dry.
    pub fn make_dry(&mut self) {
        for s in self
            .contacts
            .hill_bb
            .state
            .iter_mut()
            .chain(self.contacts.hill_bw.state.iter_mut())
        {
            s.make_dry();
        }
        self.changes.contact_states_changed();
    }

    /// Bonds every pair of balls of groups `a` and `b` whose gap is at most `gap` with a linear
    /// parallel bond of properties `props` (replacing any other contact of the pair). Bonds
    /// persist until they break. Returns the number of bonds made.
    pub fn bond_groups(
        &mut self,
        a: &str,
        b: &str,
        gap: f64,
        props: &LinearPbondProps,
    ) -> Result<usize> {
        LinearPbond::validate(props, "bond")?;
        crate::error::check_non_negative("bond.gap", gap)?;
        let ga = self.groups.iter().position(|g| g == a).map(|k| k as u16);
        let gb = self.groups.iter().position(|g| g == b).map(|k| k as u16);
        let (Some(ga), Some(gb)) = (ga, gb) else {
            return Err(Error::NotFound {
                kind: "group",
                name: format!("{a} / {b}"),
                hint: format!(" (known: {})", self.groups.join(", ")),
            });
        };
        let bl = &self.balls;
        let r_max = bl.radius.iter().cloned().fold(0.0, f64::max);
        let pairs: Vec<(u32, u32)> =
            detect::ball_pairs(&bl.pos, &bl.radius, gap + 4.0 * TOUCH * r_max)
                .into_iter()
                .filter(|&(i, j)| {
                    let (iu, ju) = (i as usize, j as usize);
                    if bl.is_pebble(iu) && bl.clump[iu] == bl.clump[ju] {
                        return false; // pebbles of one clump
                    }
                    let (gi, gj) = (bl.group[iu], bl.group[ju]);
                    let d = (bl.pos[ju] - bl.pos[iu]).norm() - bl.radius[iu] - bl.radius[ju];
                    ((gi == ga && gj == gb) || (gi == gb && gj == ga))
                        && d <= gap + touch_tol(bl.radius[iu], bl.radius[ju])
                })
                .collect();
        self.bond_pairs_inner(&pairs, props)
    }

    /// Bonds the given pairs of ball ids with linear parallel bonds of `props`.
    pub fn bond_pairs(&mut self, pairs: &[(u64, u64)], props: &LinearPbondProps) -> Result<usize> {
        LinearPbond::validate(props, "bond")?;
        let mut p = Vec::with_capacity(pairs.len());
        for &(a, b) in pairs {
            if a == b {
                return Err(Error::invalid(
                    "bond.pairs",
                    format!("({a}, {b})"),
                    "a ball cannot be bonded to itself",
                ));
            }
            let (i, j) = (self.index_of(a)? as u32, self.index_of(b)? as u32);
            if self.same_clump(i, j) {
                return Err(Error::invalid(
                    "bond.pairs",
                    format!("({a}, {b})"),
                    "the two balls are pebbles of the same clump (a clump is rigid already)",
                ));
            }
            p.push(sort_key((i, j)));
        }
        p.sort_unstable();
        p.dedup();
        self.bond_pairs_inner(&p, props)
    }

    fn bond_pairs_inner(
        &mut self,
        pairs: &[(u32, u32)],
        props: &LinearPbondProps,
    ) -> Result<usize> {
        // Remove other contacts of these pairs.
        for_each_contact_array!(self.contacts, |a, bb, L| {
            if bb {
                let keep: Vec<bool> = a
                    .keys
                    .iter()
                    .map(|k| pairs.binary_search(&sort_key(*k)).is_err())
                    .collect();
                a.retain_index(|r| keep[r]);
            }
        });
        let mut new = ContactArray::default();
        new.reserve_exact(pairs.len());
        for &(i, j) in pairs {
            let pair = self.pair_info(i as usize, j as usize);
            let mut s = LinearPbond::new_state(props, &pair);
            s.bond();
            new.push((i, j), u32::MAX, s);
        }
        let n = new.len();
        self.contacts.pbond_bb.merge(new, true);
        self.after_contacts_changed();
        Ok(n)
    }

    /// Bonds the given pairs of ball ids with linear parallel bonds of `props`, each with its own
    /// bond radius R̄ (m) (the geogrid's exponential radii, Eq. 6). Pairs may have a positive gap.
    pub fn bond_pairs_with_radii(
        &mut self,
        bonds: &[(u64, u64, f64)],
        props: &LinearPbondProps,
    ) -> Result<usize> {
        for (k, &(_, _, r)) in bonds.iter().enumerate() {
            crate::error::check_positive(&format!("bonds[{k}].radius"), r)?;
        }
        let pairs: Vec<(u64, u64)> = bonds.iter().map(|&(a, b, _)| (a, b)).collect();
        let n = self.bond_pairs(&pairs, props)?;
        let arr = &mut self.contacts.pbond_bb;
        for &(a, b, r) in bonds {
            let key = sort_key((self.id_index[&a], self.id_index[&b]));
            if let Ok(c) = arr.keys.binary_search_by_key(&key, |x| sort_key(*x)) {
                arr.state[c].radius = r;
            }
        }
        self.changes.contact_states_changed();
        Ok(n)
    }

    /// Sets the bond radius R̄ (m) of the bond between two balls.
    pub fn set_bond_radius(&mut self, a: u64, b: u64, radius: f64) -> Result<()> {
        crate::error::check_positive("bond.radius", radius)?;
        let k = sort_key((self.index_of(a)? as u32, self.index_of(b)? as u32));
        let arr = &mut self.contacts.pbond_bb;
        match arr.keys.binary_search_by_key(&k, |x| sort_key(*x)) {
            Ok(c) => {
                arr.state[c].radius = radius;
                self.changes.contact_states_changed();
                Ok(())
            }
            Err(_) => Err(Error::NotFound {
                kind: "bond",
                name: format!("({a}, {b})"),
                hint: String::new(),
            }),
        }
    }

    /// Sets a property of existing contacts of model `model` (`"linear"`, `"hill"`,
    /// `"linear_pbond"`), optionally only those between groups `a` and `b`. Returns how many.
    pub fn set_contact_property(
        &mut self,
        model: &str,
        groups: Option<(&str, &str)>,
        name: &str,
        value: f64,
    ) -> Result<usize> {
        let known = ModelProps::names();
        if !known.contains(&model) {
            return Err(Error::NotFound {
                kind: "contact model",
                name: model.into(),
                hint: format!(" (known: {})", known.join(", ")),
            });
        }
        // Each side: `None` = any group (`"*"`), else the group number.
        let side = |x: &str| -> Result<Option<u16>> {
            if x == "*" {
                return Ok(None);
            }
            match self.groups.iter().position(|g| g == x) {
                Some(k) => Ok(Some(k as u16)),
                None => Err(Error::NotFound {
                    kind: "group",
                    name: x.into(),
                    hint: format!(" (known: {})", self.groups.join(", ")),
                }),
            }
        };
        let gsel = match groups {
            None => None,
            Some((a, b)) => Some((side(a)?, side(b)?)),
        };
        let wall_groups: Vec<Option<u16>> = self
            .walls
            .iter()
            .map(|w| {
                self.groups
                    .iter()
                    .position(|g| *g == w.group)
                    .map(|p| p as u16)
            })
            .collect();
        let balls = &self.balls;
        let sel = |bb: bool, k: (u32, u32)| -> bool {
            let Some((x, y)) = gsel else {
                return true;
            };
            let g1 = Some(balls.group[k.0 as usize]);
            let g2 = if bb {
                Some(balls.group[k.1 as usize])
            } else {
                wall_groups[k.1 as usize]
            };
            let m = |g: Option<u16>, want: Option<u16>| want.is_none() || g == want;
            (m(g1, x) && m(g2, y)) || (m(g1, y) && m(g2, x))
        };
        let mut n = 0;
        let mut err = None;
        for_each_contact_array!(self.contacts, |a, bb, L| {
            if L::NAME == model && err.is_none() {
                for c in 0..a.len() {
                    if sel(bb, a.keys[c]) {
                        if let Err(e) = L::set_property(&mut a.state[c], name, value) {
                            err = Some(e);
                            break;
                        }
                        n += 1;
                    }
                }
            }
        });
        if let Some(e) = err {
            return Err(e);
        }
        self.changes.contact_states_changed();
        Ok(n)
    }

    /// The contacts.
    pub fn contacts(&self) -> &Contacts {
        &self.contacts
    }
}
