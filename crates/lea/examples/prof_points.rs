//! Profiling helper (not a bench): evaluates one of the lea bench's point sets (`benches/common/lea_cases.rs`)
//! `reps` times on one thread and prints points/s and an FNV hash of every output bit (the same hash before
//! and after a change: the same results). `cargo run -p lea --release --example prof_points -- [reps] [single|dual|design] [dump]`;
//! with a third argument, every output value of the last rep is also written to that file (f64, little-endian,
//! 15 per point: stress, strain, displacement), to compare two versions value by value.
#[path = "../../../benches/common/lea_cases.rs"]
mod lea_cases;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let which = args.get(2).map(String::as_str).unwrap_or("dual");
    let s = lea_cases::structure();
    let (duals, single) = (lea_cases::duals(), lea_cases::single());
    let (random, design) = (lea_cases::random_points(), lea_cases::design_points());
    let (loads, pts) = match which {
        "single" => (&single, &random),
        "design" => (&duals, &design),
        _ => (&duals, &random),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let t0 = std::time::Instant::now();
    let mut sum = 0u64;
    let mut values: Vec<f64> = Vec::new();
    for _ in 0..reps {
        let r = pool.install(|| lea::responses(&s, loads, pts).unwrap());
        // FNV-1a over every output bit: the same hash before and after a refactor means the same results
        sum = 0xcbf29ce484222325;
        values.clear();
        for x in &r {
            for v in x
                .stress
                .to_array()
                .iter()
                .chain(&x.strain.to_array())
                .chain(&x.displacement)
            {
                sum = (sum ^ v.to_bits()).wrapping_mul(0x100000001b3);
                values.push(*v);
            }
        }
    }
    let dt = t0.elapsed().as_secs_f64();
    if let Some(path) = args.get(3) {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        std::fs::write(path, bytes).expect("write the dump");
    }
    println!(
        "{which}: {:.3e} points/s ({reps} × {} points, {dt:.3} s) [hash {sum:016x}]",
        (reps * pts.len()) as f64 / dt,
        pts.len()
    );
}
