//! ns per `step` and per `step_jacobians` for each model (one core).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynoflux_dynamics::RobotKind;
use nalgebra::DMatrix;

fn bench(c: &mut Criterion) {
    for robot in RobotKind::ALL {
        let m = robot.model();
        let (nx, nu) = (m.nx(), m.nu());
        let x: Vec<f64> = (0..nx).map(|i| 0.1 * (i as f64 + 1.0)).collect();
        let u: Vec<f64> = (0..nu).map(|i| 0.5 * (m.control_lower()[i] + m.control_upper()[i]) + 0.01).collect();
        let mut out = vec![0.0; nx];
        c.bench_function(&format!("step/{robot}"), |b| {
            b.iter(|| {
                m.step(black_box(&x), black_box(&u), &mut out);
                black_box(&out);
            })
        });
        let mut fx = DMatrix::zeros(nx, nx);
        let mut fu = DMatrix::zeros(nx, nu);
        c.bench_function(&format!("jacobians/{robot}"), |b| {
            b.iter(|| {
                m.step_jacobians(black_box(&x), black_box(&u), &mut fx, &mut fu);
                black_box((&fx, &fu));
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
