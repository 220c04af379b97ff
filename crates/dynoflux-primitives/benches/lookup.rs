//! Lookup time per query and loading time of a set.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dynoflux_dynamics::RobotKind;
use dynoflux_primitives::generator::generate_random_set;
use dynoflux_primitives::{GeneratorKind, PrimitiveIndex, PrimitiveSet, RandomParams, default_count, set_path};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn lookup(c: &mut Criterion) {
    for robot in RobotKind::ALL {
        let model = robot.model();
        let m = model.as_ref();
        let set = generate_random_set(m, &RandomParams::for_robot(robot), 1, 1000).unwrap();
        let index = PrimitiveIndex::forward(&set, m).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let states: Vec<Vec<f64>> = (0..256)
            .map(|_| {
                let mut x = vec![0.0; m.nx()];
                m.sample_state(&mut rng, [-3.0, -3.0], [3.0, 3.0], &mut x);
                x
            })
            .collect();
        for delta in [0.15, 0.3] {
            let mut out = Vec::new();
            let mut k = 0;
            let mean_hits: f64 = states
                .iter()
                .map(|x| {
                    index.query(x, delta, &mut out);
                    out.len() as f64
                })
                .sum::<f64>()
                / states.len() as f64;
            c.bench_function(&format!("lookup/{robot}/1000/delta{delta} ({mean_hits:.0} hits)"), |b| {
                b.iter(|| {
                    k = (k + 1) % states.len();
                    index.query(black_box(&states[k]), delta, &mut out);
                    black_box(out.len())
                })
            });
        }
    }
}

fn load(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../primitives");
    for robot in RobotKind::ALL {
        let path = set_path(&root, robot, GeneratorKind::Random, default_count(robot));
        if !path.exists() {
            continue;
        }
        c.bench_function(&format!("load/{robot}/random_{}", default_count(robot)), |b| {
            b.iter(|| black_box(PrimitiveSet::load(&path).unwrap().len()))
        });
    }
}

criterion_group!(benches, lookup, load);
criterion_main!(benches);
