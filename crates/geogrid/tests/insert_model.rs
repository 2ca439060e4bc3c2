//! Inserting the AG_SS20 grid set into a dem-core model (issue item 3).
//!
//! Memo (shared/reference/000_cc31a12ac4635ad0.txt): grid-grid contacts are linear parallel
//! bonds, the other contact types linear (line 2185); bonds of infinite strength with stiffnesses
//! from E_g* and κ_g* (line 2238); linear part of the bonds at zero stiffness (footnote 6, line
//! 2246); linear grid-grain and new grid-grid contacts from E_gg*, κ_gg*, frictionless linear
//! grid-wall contacts from the vessel modulus (footnote 5, line 2244); 1143 grid balls joined by
//! 2388 parallel bonds (line 2434); E_g ≥ 0, `gd_Estr` (line 2193); the grid fixed during
//! genesis steps 1-4 and freed in step 5 (lines 2369, 2376).

use std::collections::HashSet;

use dem_core::contact_model::{ContactLaw, LinearProps, ModelProps};
use dem_core::{BallSpec, Fixity, Model, SimParams, Wall};
use geogrid::{BallKind, Error, GridHandle, GridSetGeometry, GridSetSpec, InsertOptions};

fn ss20_model(params: SimParams) -> (Model, GridSetGeometry, GridSetSpec, GridHandle) {
    let spec = GridSetSpec::ss20();
    let geometry = geogrid::build(&spec).unwrap();
    let mut model = Model::new(params).unwrap();
    let grid = geogrid::insert(&mut model, &geometry, &spec, &InsertOptions::default()).unwrap();
    (model, geometry, spec, grid)
}

/// Contacts of each ball-ball pair (by model ids), over every contact array.
fn contacts_per_pair(model: &Model) -> std::collections::HashMap<(u64, u64), Vec<&'static str>> {
    let ids = model.ball_ids();
    let c = model.contacts();
    let mut map: std::collections::HashMap<(u64, u64), Vec<&'static str>> = Default::default();
    let mut add = |keys: &[(u32, u32)], name: &'static str| {
        for &(i, j) in keys {
            let (a, b) = (ids[i as usize], ids[j as usize]);
            map.entry((a.min(b), a.max(b))).or_default().push(name);
        }
    };
    add(&c.linear_bb.keys, dem_core::contact_model::Linear::NAME);
    add(&c.hill_bb.keys, dem_core::contact_model::Hill::NAME);
    add(&c.pbond_bb.keys, dem_core::contact_model::LinearPbond::NAME);
    map
}

#[test]
fn ag_ss20_inserts_1143_balls_and_2388_intact_parallel_bonds() {
    // Memo line 2434: 1143 grid balls, 2388 internal grid contacts (parallel bonds).
    let (model, geometry, spec, grid) = ss20_model(SimParams::default());
    assert_eq!(model.ball_count(), 1143);
    assert_eq!(grid.ball_count(), 1143);
    assert_eq!(model.group_ids("grid").unwrap().len(), 1143);
    assert_eq!(model.contacts().pbond_bb.len(), 2388);
    assert_eq!(
        model.contacts().linear_bb.len(),
        0,
        "no contact detected yet"
    );
    assert_eq!(grid.intact_bonds(&model).unwrap(), 2388);
    for k in 0..3 {
        assert_eq!(grid.grid_ball_ids(k).len(), 381);
    }

    // Balls: position, radius and ρ_b = ρ_g (Table 1, line 2217).
    let balls = model.balls();
    for (b, &id) in geometry.balls.iter().zip(&grid.ball_ids) {
        let i = model.index_of(id).unwrap();
        assert_eq!(balls.radius[i], b.radius);
        assert_eq!(balls.density[i], 950.0);
        assert_eq!([balls.pos[i].x, balls.pos[i].y, balls.pos[i].z], b.position);
        assert_eq!(balls.fix[i], Fixity::FREE);
    }

    // Bonds: per-bond radius (Eq. 6, λ̄_j), k̄_n = E_g* / (R1 + R2), k̄_s = k̄_n / κ_g*, linear part
    // at zero stiffness (footnote 6), infinite strength.
    for (bond, &[a, b]) in geometry.bonds.iter().zip(&grid.bonds) {
        let c = model.contact_between(a, b).unwrap().unwrap();
        assert_eq!(c.model, "linear_pbond");
        assert_eq!(c.get("pb_state"), Some(1.0));
        assert_eq!(c.get("pb_radius"), Some(bond.radius));
        let l = geometry.balls[bond.balls[0]].radius + geometry.balls[bond.balls[1]].radius;
        let kn = c.get("pb_kn").unwrap();
        assert!((kn / (spec.effective_modulus / l) - 1.0).abs() < 1e-12);
        assert!((c.get("pb_ks").unwrap() / (kn / spec.stiffness_ratio) - 1.0).abs() < 1e-12);
        assert_eq!(c.get("kn"), Some(0.0));
        assert_eq!(c.get("ks"), Some(0.0));
    }
    for s in &model.contacts().pbond_bb.state {
        assert!(s.tensile_strength.is_infinite() && s.cohesion.is_infinite());
    }
}

#[test]
fn bonds_persist_across_rebuilds_including_the_positive_gap_join_bonds() {
    // A small skin makes the rigidly translating grid rebuild its contacts every few hundred
    // cycles; dem-core reorders the balls every 20 rebuilds. The join-ball–m1 bonds (gap 0.49 mm,
    // far beyond the skin) are never detection candidates: they live only because intact bonds
    // persist.
    let (mut model, geometry, _, grid) = ss20_model(SimParams {
        skin: Some(2e-5),
        ..SimParams::default()
    });
    let gapped: Vec<[u64; 2]> = geometry
        .bonds
        .iter()
        .zip(&grid.bonds)
        .filter(|(b, _)| b.gap > 0.4e-3)
        .map(|(_, &ids)| ids)
        .collect();
    assert_eq!(gapped.len(), 3 * 48, "one join-ball–m1 bond per join ball");
    for &id in &grid.ball_ids {
        model.set_velocity(id, [0.2, -0.1, 0.05]).unwrap();
        model.set_fixity(id, Fixity::ALL).unwrap();
    }
    let first_ids = model.ball_ids().to_vec();
    model.cycle(8000).unwrap();
    assert!(
        model.rebuild_count() > 40,
        "rebuilds: {}",
        model.rebuild_count()
    );
    assert_ne!(model.ball_ids(), &first_ids[..], "balls were reordered");

    assert_eq!(model.contacts().pbond_bb.len(), 2388);
    assert_eq!(grid.intact_bonds(&model).unwrap(), 2388);
    for &[a, b] in &gapped {
        let c = model.contact_between(a, b).unwrap().unwrap();
        assert_eq!(c.model, "linear_pbond");
        assert_eq!(c.get("pb_state"), Some(1.0));
        assert!(c.get("gap").unwrap() > 0.4e-3);
    }
    // A rigid translation strains nothing.
    assert!(grid.strain_energy(&model).unwrap() < 1e-20);
}

#[test]
fn a_bonded_pair_never_gets_a_second_contact() {
    // Deform the free grid (loads on node balls, a small skin for many rebuilds) so that
    // detection sees every bonded pair that touches as a candidate again and again.
    let (mut model, geometry, _, grid) = ss20_model(SimParams {
        skin: Some(5e-5),
        ..SimParams::default()
    });
    for (b, &id) in geometry.balls.iter().zip(&grid.ball_ids) {
        if b.kind == BallKind::Node {
            let sign = if (b.cross_element[0] + b.cross_element[1]) % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            model
                .set_applied_load(id, [0.0, 0.0, sign * 20.0], [0.0; 3])
                .unwrap();
        }
    }
    model.cycle(3000).unwrap();
    assert!(model.rebuild_count() > 3);
    let per_pair = contacts_per_pair(&model);
    for &[a, b] in &grid.bonds {
        assert_eq!(
            per_pair.get(&(a.min(b), a.max(b))),
            Some(&vec!["linear_pbond"]),
            "pair ({a}, {b})"
        );
    }
    // Any other grid-grid contact is a single linear contact of an unbonded pair.
    let bonded: HashSet<(u64, u64)> = grid
        .bonds
        .iter()
        .map(|&[a, b]| (a.min(b), a.max(b)))
        .collect();
    for (pair, models) in &per_pair {
        if !bonded.contains(pair) {
            assert_eq!(models, &vec!["linear"], "pair {pair:?}");
        }
    }
    assert_eq!(model.contacts().pbond_bb.len(), 2388);
    assert_eq!(grid.intact_bonds(&model).unwrap(), 2388);
}

#[test]
fn grid_grain_contacts_are_linear_with_friction_and_grid_wall_contacts_frictionless() {
    // Footnote 5 (line 2244): linear grid-grain contacts from E_gg*, κ_gg* (and μ_gg, Table 1);
    // frictionless linear grid-wall contacts whose normal stiffness comes from the vessel's
    // effective modulus (500 MPa, line 2389).
    let (mut model, geometry, spec, grid) = ss20_model(SimParams::default());
    // The rows: grid-grid contacts that form later and grid-grain contacts get the same linear
    // model; grid-wall contacts a frictionless one.
    let table = model.assignment_table();
    let row = |a: &str, b: &str| &table.rows[table.lookup(a, b).unwrap()].props;
    let grid_grain = ModelProps::Linear(LinearProps::new(500e6, 2.0).friction(0.5));
    assert_eq!(row("grid", "grid"), &grid_grain);
    assert_eq!(row("grain", "grid"), &grid_grain);
    assert_eq!(
        row("grid", "wall"),
        &ModelProps::Linear(LinearProps::new(500e6, 1.0))
    );
    assert_eq!(
        table.lookup("grain", "grain"),
        None,
        "grains are not the grid's business"
    );
    // A floor just under the bottom grid: its node balls (radius 2 mm) overlap it by 1 µm.
    let z0 = spec.grid_z(0);
    model
        .add_wall(Wall::plane(
            "floor",
            [0.0, 0.0, z0 - 2e-3 + 1e-6],
            [0.0, 0.0, 1.0],
        ))
        .unwrap();
    // A grain resting on the top grid's central node ball, overlapping it by 1 µm.
    let centre = geometry
        .balls
        .iter()
        .position(|b| b.grid == 2 && b.kind == BallKind::Node && b.cross_element == [1, 1])
        .unwrap();
    let p = geometry.balls[centre].position;
    let grain_r = 8e-3;
    let grain = model
        .add_ball(
            &BallSpec::new([p[0], p[1], p[2] + 2e-3 + grain_r - 1e-6], grain_r, 2650.0)
                .group("grain"),
        )
        .unwrap();
    model.prepare().unwrap();

    let c = model
        .contact_between(grid.ball_ids[centre], grain)
        .unwrap()
        .unwrap();
    assert_eq!(c.model, "linear");
    let (r1, r2) = (2e-3, grain_r);
    let kn = std::f64::consts::PI * r1 * r1 * spec.grid_grain_effective_modulus / (r1 + r2);
    assert!((c.get("kn").unwrap() / kn - 1.0).abs() < 1e-12);
    assert!((c.get("ks").unwrap() / (kn / spec.grid_grain_stiffness_ratio) - 1.0).abs() < 1e-12);
    assert_eq!(c.get("friction"), Some(spec.grid_grain_friction));

    let walls = &model.contacts().linear_bw;
    let touching: Vec<_> = walls.state.iter().filter(|s| s.gap < 0.0).collect();
    assert_eq!(touching.len(), 9, "the nine node balls of the bottom grid");
    for s in touching {
        assert_eq!(s.friction, 0.0);
        // Deformability method against a wall: k_n = π r E_v* (A = π r², L = r).
        let kn = std::f64::consts::PI * 2e-3 * geogrid::MEMO_VESSEL_EFFECTIVE_MODULUS;
        assert!((s.kn / kn - 1.0).abs() < 1e-12);
    }
    assert!(model.contacts().hill_bw.is_empty() && model.contacts().pbond_bw.is_empty());
}

#[test]
fn grid_strain_energy_is_zero_before_loading_and_positive_after_fix_and_free() {
    // E_g ≥ 0 (line 2193). Genesis: fixed in steps 1-4 (line 2369), freed in step 5 (line 2376).
    let spec = GridSetSpec::ss20();
    let geometry = geogrid::build(&spec).unwrap();
    let mut model = Model::new(SimParams::default()).unwrap();
    let options = InsertOptions {
        fixed: true,
        ..InsertOptions::default()
    };
    let grid = geogrid::insert(&mut model, &geometry, &spec, &options).unwrap();
    assert!(model.balls().fix.iter().all(|&f| f == Fixity::ALL));
    assert_eq!(grid.strain_energy(&model).unwrap(), 0.0);

    // Push the node balls of the middle grid up and hold the corner nodes with the fixed grid.
    let mut pushed = Vec::new();
    for (b, &id) in geometry.balls.iter().zip(&grid.ball_ids) {
        if b.kind == BallKind::Node && b.cross_element == [1, 1] {
            model
                .set_applied_load(id, [0.0, 0.0, 10.0], [0.0; 3])
                .unwrap();
            pushed.push(id);
        }
    }
    let before = positions(&model, &grid);
    model.cycle(500).unwrap();
    assert!(
        positions(&model, &grid) == before,
        "a fixed grid does not move"
    );
    assert_eq!(grid.strain_energy(&model).unwrap(), 0.0);

    grid.free(&mut model).unwrap();
    // Hold the corner nodes so the pushed grids bend rather than fly off.
    for (b, &id) in geometry.balls.iter().zip(&grid.ball_ids) {
        if b.kind == BallKind::Node && b.cross_element[0] != 1 && b.cross_element[1] != 1 {
            model.set_fixity(id, Fixity::ALL).unwrap();
        }
    }
    model.cycle(3000).unwrap();
    let e_g = grid.strain_energy(&model).unwrap();
    assert!(e_g > 0.0, "E_g = {e_g}");
    assert_eq!(e_g, model.strain_energy_within(&["grid"]).unwrap());
    let lifted = model.balls().pos[model.index_of(pushed[0]).unwrap()].z;
    assert!(lifted > geometry.balls[0].position[2]);

    // Fixing again stops the grid where it is.
    grid.fix(&mut model).unwrap();
    let held = positions(&model, &grid);
    model.cycle(200).unwrap();
    assert!(
        positions(&model, &grid) == held,
        "a fixed grid stays where it is"
    );
}

/// Positions of the grid balls, by id (dem-core reorders its dense arrays).
fn positions(model: &Model, grid: &GridHandle) -> Vec<[f64; 3]> {
    grid.ball_ids
        .iter()
        .map(|&id| {
            let p = model.balls().pos[model.index_of(id).unwrap()];
            [p.x, p.y, p.z]
        })
        .collect()
}

#[test]
fn exclusion_regions_travel_with_the_handle() {
    let (_, geometry, spec, grid) = ss20_model(SimParams::default());
    assert_eq!(grid.exclusion_regions(), &geometry.exclusion_regions[..]);
    assert_eq!(grid.exclusion_regions().len(), 3);
    // A grain centred between two grids does not overlap; one straddling a grid plane does.
    let mid = 0.5 * (spec.grid_z(0) + spec.grid_z(1));
    assert!(!grid.overlaps_exclusion([0.0, 0.0, mid], 8e-3));
    assert!(grid.overlaps_exclusion([0.0, 0.0, spec.grid_z(1) + 9e-3], 8e-3));
    assert!(!grid.overlaps_exclusion([0.2, 0.0, spec.grid_z(1)], 8e-3));
    // The handle survives a JSON round trip (e.g. beside a checkpoint).
    let text = serde_json::to_string(&grid).unwrap();
    let back: GridHandle = serde_json::from_str(&text).unwrap();
    assert_eq!(
        (&back.group, &back.ball_ids, &back.grid_balls, &back.bonds),
        (&grid.group, &grid.ball_ids, &grid.grid_balls, &grid.bonds)
    );
    for (a, b) in back.exclusion_regions.iter().zip(&grid.exclusion_regions) {
        assert!((a.z[0] - b.z[0]).abs() < 1e-15 && (a.z[1] - b.z[1]).abs() < 1e-15);
    }
}

#[test]
fn insertion_errors_name_the_field_and_the_rule() {
    let spec = GridSetSpec::ss20();
    let geometry = geogrid::build(&spec).unwrap();
    let mut model = Model::new(SimParams::default()).unwrap();
    let message = |r: Result<GridHandle, Error>| match r {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted"),
    };

    // Table 1's default κ_g* = 0 cannot make a bond (k̄_s = k̄_n / κ̄*).
    let bad = GridSetSpec {
        stiffness_ratio: 0.0,
        ..spec.clone()
    };
    let m = message(geogrid::insert(
        &mut model,
        &geometry,
        &bad,
        &InsertOptions::default(),
    ));
    assert!(
        m.starts_with("grid.stiffness_ratio = 0: must be > 0"),
        "{m}"
    );
    let bad = GridSetSpec {
        grid_grain_effective_modulus: 0.0,
        ..spec.clone()
    };
    let m = message(geogrid::insert(
        &mut model,
        &geometry,
        &bad,
        &InsertOptions::default(),
    ));
    assert!(
        m.starts_with("grid.grid_grain_effective_modulus = 0 Pa"),
        "{m}"
    );

    // A geometry from another spec.
    let other = geogrid::build(&GridSetSpec::ss20_c5q()).unwrap();
    let m = message(geogrid::insert(
        &mut model,
        &other,
        &spec,
        &InsertOptions::default(),
    ));
    assert!(m.starts_with("geometry = "), "{m}");

    // Options.
    let options = InsertOptions {
        vessel_effective_modulus: -1.0,
        ..InsertOptions::default()
    };
    let m = message(geogrid::insert(&mut model, &geometry, &spec, &options));
    assert_eq!(
        m,
        "insert.vessel_effective_modulus = -1 Pa: must be finite and > 0"
    );
    let options = InsertOptions {
        grain_groups: vec!["grid".into()],
        ..InsertOptions::default()
    };
    let m = message(geogrid::insert(&mut model, &geometry, &spec, &options));
    assert!(m.starts_with("insert.grain_groups[0] = \"grid\""), "{m}");
    assert_eq!(model.ball_count(), 0, "nothing inserted by a refused call");

    // A second grid set into the same group.
    geogrid::insert(&mut model, &geometry, &spec, &InsertOptions::default()).unwrap();
    let m = message(geogrid::insert(
        &mut model,
        &geometry,
        &spec,
        &InsertOptions::default(),
    ));
    assert!(
        m.starts_with("insert.group = \"grid\": already has 1143 balls"),
        "{m}"
    );
    // ... but into its own group it goes.
    let options = InsertOptions {
        group: "grid_b".into(),
        ..InsertOptions::default()
    };
    let second = geogrid::insert(&mut model, &geometry, &spec, &options).unwrap();
    assert_eq!(model.ball_count(), 2286);
    assert_eq!(second.intact_bonds(&model).unwrap(), 2388);
}
