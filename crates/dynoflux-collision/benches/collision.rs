//! Collision-query throughput on one core: a 10 m x 10 m scene of 10 static
//! and 10 moving obstacles (boxes, circles, polygons; rotate, waypoints loop and
//! pingpong, sine, linear), the unicycle footprint, random states and times.
//!
//! Besides criterion's wall-clock numbers, each query kind is also timed in
//! on-CPU time of this thread (Linux `/proc/thread-self/schedstat`, which
//! counts only the time the thread actually ran): on a shared, loaded machine
//! wall-clock time includes waiting for a core, on-CPU time does not. The
//! scheduler updates it at its tick, so each rate is taken over at least 0.5 s
//! of on-CPU time.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dynoflux_collision::{After, Motion, Obstacle, Shape, World};
use dynoflux_dynamics::random::uniform;
use dynoflux_dynamics::{Dynamics, RobotKind};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const QUERIES: usize = 4096;

/// Nanoseconds this thread has run on a CPU, if the kernel tells.
fn on_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

/// Prints how many items per on-CPU second `batch` (which handles `items`) runs at.
fn on_cpu_rate(name: &str, items: usize, mut batch: impl FnMut() -> f64) {
    let Some(start) = on_cpu_ns() else { return };
    let (mut rounds, mut sink) = (0u64, 0.0);
    let mut elapsed = 0;
    while elapsed < 500_000_000 {
        sink += batch();
        rounds += 1;
        elapsed = on_cpu_ns().unwrap_or(start) - start;
    }
    let per_item = elapsed as f64 / (rounds as f64 * items as f64);
    println!("on-CPU {name}: {:.3} M/s ({per_item:.1} ns each; checksum {sink:.3})", 1e3 / per_item);
}

fn shape(rng: &mut ChaCha8Rng, k: usize) -> Shape {
    match k % 3 {
        0 => Shape::new_box([uniform(rng, 0.3, 1.5), uniform(rng, 0.2, 1.0)]).unwrap(),
        1 => Shape::circle(uniform(rng, 0.2, 0.6)).unwrap(),
        _ => {
            let r = uniform(rng, 0.3, 0.7);
            Shape::polygon(
                (0..5)
                    .map(|i| [r * (2.0 * PI * i as f64 / 5.0).cos(), r * (2.0 * PI * i as f64 / 5.0).sin()])
                    .collect(),
            )
            .unwrap()
        }
    }
}

fn scene() -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut obstacles = Vec::new();
    for k in 0..10 {
        let pose = [uniform(&mut rng, 0.5, 9.5), uniform(&mut rng, 0.5, 9.5), uniform(&mut rng, -PI, PI)];
        obstacles.push(Obstacle::new(shape(&mut rng, k), Motion::Static { pose }).unwrap());
    }
    for k in 0..10 {
        let pose = [uniform(&mut rng, 1.0, 9.0), uniform(&mut rng, 1.0, 9.0), uniform(&mut rng, -PI, PI)];
        let motion = match k % 5 {
            0 => Motion::Rotate { pose, pivot: [pose[0], pose[1]], omega: 0.4 },
            1 => Motion::Waypoints {
                times: vec![0.0, 4.0, 8.0],
                poses: vec![pose, [pose[0] + 1.5, pose[1], pose[2]], pose],
                after: After::Loop,
            },
            2 => Motion::Sine { pose, axis: [0.0, 1.0], amplitude: 1.5, period: 6.0, phase: 0.0 },
            3 => Motion::Linear { pose, velocity: [0.2, -0.1], omega: 0.0 },
            _ => Motion::Waypoints {
                times: vec![0.0, 5.0],
                poses: vec![pose, [pose[0], pose[1] + 2.0, pose[2] + 1.0]],
                after: After::Pingpong,
            },
        };
        obstacles.push(Obstacle::new(shape(&mut rng, k), motion).unwrap());
    }
    World::new([0.0, 0.0], [10.0, 10.0], obstacles).unwrap()
}

fn bench(c: &mut Criterion) {
    let world = scene();
    let model = RobotKind::Unicycle1.model();
    let m: &dyn Dynamics = model.as_ref();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let queries: Vec<([f64; 3], f64)> = (0..QUERIES)
        .map(|_| {
            let mut x = [0.0; 3];
            m.sample_state(&mut rng, [0.0, 0.0], [10.0, 10.0], &mut x);
            (x, uniform(&mut rng, 0.0, 30.0))
        })
        .collect();
    let free = queries.iter().filter(|(x, t)| world.is_free(m, x, *t)).count();
    println!("scene: {free} of {QUERIES} random states free");

    on_cpu_rate("is_free", QUERIES, || {
        queries.iter().filter(|(x, t)| world.is_free(m, black_box(x), *t)).count() as f64
    });
    on_cpu_rate("signed_distance_cutoff_0.5", QUERIES, || {
        queries.iter().map(|(x, t)| world.signed_distance(m, black_box(x), *t, 0.5).gradient[2]).sum()
    });
    on_cpu_rate("signed_distance_unbounded", QUERIES, || {
        queries.iter().map(|(x, t)| world.signed_distance(m, black_box(x), *t, f64::INFINITY).gradient[2]).sum()
    });
    on_cpu_rate("penetration", QUERIES, || queries.iter().map(|(x, t)| world.penetration(m, black_box(x), *t)).sum());

    let mut g = c.benchmark_group("collision");
    g.measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    g.throughput(Throughput::Elements(QUERIES as u64));
    g.bench_function("is_free", |b| {
        b.iter(|| queries.iter().filter(|(x, t)| world.is_free(m, black_box(x), *t)).count())
    });
    g.bench_function("signed_distance_cutoff_0.5", |b| {
        b.iter(|| queries.iter().map(|(x, t)| world.signed_distance(m, black_box(x), *t, 0.5).gradient[2]).sum::<f64>())
    });
    g.bench_function("signed_distance_unbounded", |b| {
        b.iter(|| {
            queries
                .iter()
                .map(|(x, t)| world.signed_distance(m, black_box(x), *t, f64::INFINITY).gradient[2])
                .sum::<f64>()
        })
    });
    g.bench_function("penetration", |b| {
        b.iter(|| queries.iter().map(|(x, t)| world.penetration(m, black_box(x), *t)).sum::<f64>())
    });

    // 20-state primitives: constant random controls rolled out from random starts.
    let primitives: Vec<(Vec<f64>, f64)> = (0..256)
        .map(|_| {
            let mut x0 = [0.0; 3];
            m.sample_state(&mut rng, [1.0, 1.0], [9.0, 9.0], &mut x0);
            let u = [uniform(&mut rng, -0.5, 0.5), uniform(&mut rng, -0.5, 0.5)];
            let controls: Vec<f64> = (0..19).flat_map(|_| u).collect();
            (m.rollout(&x0, &controls), uniform(&mut rng, 0.0, 30.0))
        })
        .collect();
    let clear = primitives.iter().filter(|(s, t0)| world.first_collision(m, s, *t0, m.dt()).is_none()).count();
    println!("scene: {clear} of {} random 20-state primitives collision-free", primitives.len());
    on_cpu_rate("first_collision_20_states (primitives)", primitives.len(), || {
        primitives.iter().filter(|(s, t0)| world.first_collision(m, black_box(s), *t0, m.dt()).is_none()).count() as f64
    });
    on_cpu_rate("max_penetration_on_segment_8_substeps (segments)", primitives.len(), || {
        primitives.iter().map(|(s, t0)| world.max_penetration_on_segment(m, &s[..3], &s[3..6], *t0, m.dt(), 8)).sum()
    });
    g.throughput(Throughput::Elements(primitives.len() as u64));
    g.bench_function("first_collision_20_states", |b| {
        b.iter(|| {
            primitives.iter().filter(|(s, t0)| world.first_collision(m, black_box(s), *t0, m.dt()).is_none()).count()
        })
    });
    g.bench_function("max_penetration_on_segment_8_substeps", |b| {
        b.iter(|| {
            primitives
                .iter()
                .map(|(s, t0)| world.max_penetration_on_segment(m, &s[..3], &s[3..6], *t0, m.dt(), 8))
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
