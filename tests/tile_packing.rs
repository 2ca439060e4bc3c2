//! `benches/peers/tile_packing.py` (the 1,000,000-ball peer bench's packing): a tiny packing
//! tiled 2 × 3 × 2 gives every copy once, shifted by (i L, j L, k H), inside the box the title
//! line names, with its velocities. Runs python3 (standard library only); skipped with a note
//! where there is none.

use std::path::Path;
use std::process::Command;

const L: f64 = 0.1;

/// Three spheres in the cube [0, 0.1]³, the lowest and highest reaching z = -1e-5 and 0.08.
const SOURCE: &str = "LAMMPS data file via write_data, tiny test packing

3 atoms
2 atom types

-0.001 0.101 xlo xhi
-0.001 0.101 ylo yhi
-0.001 0.101 zlo zhi

Atoms

7 1 0.02 2650 0.01 0.01 0.00999 0 0 0
2 1 0.018 2650 0.05 0.05 0.071 0 0 0
5 1 0.016 2650 0.0900001 0.02 0.03 0 0 0

Velocities

2 0.5 -0.25 1e-3 10 20 30
7 0 0 -1 0 0 0
5 1.5e-1 0 0 0 0 -7.25
";

#[test]
fn tiles_every_copy_once_inside_the_box() {
    let dir = std::env::temp_dir().join(format!("pavegrid-tile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (src, out) = (dir.join("src.data"), dir.join("out.data"));
    std::fs::write(&src, SOURCE).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/peers/tile_packing.py");
    let run = Command::new("python3")
        .arg(&script)
        .arg(&src)
        .arg(&out)
        .args(["--length", &L.to_string(), "--tile", "2", "3", "2"])
        .output();
    let run = match run {
        Ok(r) => r,
        Err(e) => {
            eprintln!("tile_packing: no python3 ({e}); skipped");
            return;
        }
    };
    assert!(
        run.status.success(),
        "tile_packing.py failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let _ = std::fs::remove_dir_all(&dir);

    // The height H = max(z + r) − min(z − r) = 0.08 − (−1e-5).
    let h = (0.071 + 0.009) - (0.00999 - 0.01);
    let want = [2.0 * L, 3.0 * L, h + L];
    let title = text.lines().next().unwrap();
    let b: Vec<f64> = title
        .split_whitespace()
        .find_map(|w| w.strip_prefix("box="))
        .expect("box= in the title")
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    for k in 0..3 {
        assert!((b[k] - want[k]).abs() < 1e-12, "box {b:?}, want {want:?}");
    }
    assert!(text.lines().any(|l| l.trim() == "36 atoms"), "header count");
    let zhi = text.lines().find(|l| l.ends_with("zlo zhi")).unwrap();
    let zhi: f64 = zhi.split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!((zhi - (want[2] + 1e-3)).abs() < 1e-12);

    // The Atoms and Velocities sections.
    let mut sec = "";
    let mut atoms: Vec<(u64, [f64; 3], String)> = Vec::new();
    let mut vels: Vec<(u64, String)> = Vec::new();
    for line in text.lines().skip(1) {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.first() {
            None => continue,
            Some(&"Atoms") | Some(&"Velocities") => sec = w[0],
            Some(_) if sec == "Atoms" => {
                let x = [w[4], w[5], w[6]].map(|v| v.parse::<f64>().unwrap());
                atoms.push((w[0].parse().unwrap(), x, w[2].to_string()));
                assert_eq!(&w[7..], ["0", "0", "0"], "image flags kept");
            }
            Some(_) if sec == "Velocities" => vels.push((w[0].parse().unwrap(), w[1..].join(" "))),
            _ => {}
        }
    }
    assert_eq!(atoms.len(), 36);
    assert_eq!(vels.len(), 36);
    let mut ids: Vec<u64> = atoms.iter().map(|a| a.0).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), 36, "ids unique");
    for (id, x, _) in &atoms {
        assert!(
            (0..3).all(|k| (0.0..=want[k]).contains(&x[k])),
            "atom {id} at {x:?} outside the box {want:?}"
        );
    }
    // Copy c = i + 2 (j + 3 k) of source atom `id` is id + 7 c (7 = the largest id), shifted by
    // (i L, j L, k H), with the source's diameter and velocity text.
    let source = [
        (7u64, [0.01, 0.01, 0.00999], "0.02", "0 0 -1 0 0 0"),
        (2, [0.05, 0.05, 0.071], "0.018", "0.5 -0.25 1e-3 10 20 30"),
        (5, [0.0900001, 0.02, 0.03], "0.016", "1.5e-1 0 0 0 0 -7.25"),
    ];
    for k in 0..2 {
        for j in 0..3 {
            for i in 0..2 {
                let c = (i + 2 * (j + 3 * k)) as u64;
                let shift = [i as f64 * L, j as f64 * L, k as f64 * h];
                for (id, x, d, v) in source {
                    let a = atoms.iter().find(|a| a.0 == id + 7 * c).unwrap();
                    for q in 0..3 {
                        assert!((a.1[q] - (x[q] + shift[q])).abs() < 1e-15, "{a:?}");
                    }
                    assert_eq!(a.2, d);
                    let vel = &vels.iter().find(|u| u.0 == id + 7 * c).unwrap().1;
                    assert_eq!(vel, v);
                }
            }
        }
    }
}
