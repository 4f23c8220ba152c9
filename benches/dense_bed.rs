//! Criterion benchmark of the dense-bed step (docs/performance.md's speed target, at 5,000
//! particles so that it sets up in seconds): spheres r = 2 mm, ρ = 2500, linear law exactly as
//! the LIGGGHTS reference deck (k_n = 1e4, k_t = 2/7 k_n, absolute damping, clipped normal force,
//! μ = 0.5), dt = 4e-6 s, skin 0.1 d, in a box with a floor and four side walls. The bed is
//! inserted from a seed and settled before timing. Reported as particle-steps: one iteration is
//! one step of all particles.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use demx::case::Case;
use demx::engine::native::Simulation;

const N: usize = 5000;

fn case() -> Case {
    let side = 0.062;
    let walls: String = [
        ("x0", [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ("x1", [side, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ("y0", [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ("y1", [0.0, side, 0.0], [0.0, -1.0, 0.0]),
        ("floor", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
    ]
    .iter()
    .map(|(n, p, q)| {
        format!("[[wall]]\nname = \"{n}\"\nmaterial = \"box\"\nshape = {{ type = \"plane\", point = {p:?}, normal = {q:?} }}\n")
    })
    .collect();
    let toml = format!(
        r#"
version = 1
name = "dense_bed_bench"
[simulation]
duration = 1.0
dt = 4.0e-6
gravity = [0.0, 0.0, -9.81]
skin = 0.0004
[contact]
law = "linear"
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "box"
density = 2500.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
kt = 2857.142857
damping_n = 0.33040503
damping_t = 0.17660892
[[interaction]]
materials = ["glass", "box"]
friction = 0.5
kn = 1.0e4
kt = 2857.142857
damping_n = 0.33040503
damping_t = 0.17660892
[[particles]]
kind = "insert"
material = "glass"
count = {N}
seed = 12345
radius = {{ distribution = "constant", value = 0.002 }}
region = {{ shape = "box", min = [0.0, 0.0, 0.0], max = [{side}, {side}, 0.2] }}
{walls}
"#
    );
    Case::from_str(std::path::Path::new("dense_bed_bench.toml"), &toml).expect("bench case")
}

fn bench(c: &mut Criterion) {
    let case = case();
    let mut group = c.benchmark_group("dense_bed");
    group.throughput(Throughput::Elements(N as u64));
    group.sample_size(20);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        let mut sim = pool.install(|| {
            let mut sim = Simulation::new(&case);
            sim.prepare();
            // Settle: 0.2 s of fall and rest.
            for _ in 0..50_000 {
                sim.step();
            }
            sim
        });
        group.bench_function(format!("step_{N}_particles_{threads}_threads"), |b| {
            b.iter(|| pool.install(|| sim.step()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
