//! FK of hand and screwdriver plus the three fingertip Jacobians (target: under 5 us a call).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use hand_sim::HandScrewdriverModel;

fn fk_and_jacobians(c: &mut Criterion) {
    let Ok(model) = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()) else {
        panic!("assets/ must hold the URDFs");
    };
    let q = HandScrewdriverModel::default_task_q();
    c.bench_function("fk_plus_fingertip_jacobians", |b| {
        b.iter(|| {
            let kin = model.kinematics(black_box(&q)).ok();
            kin.map(|k| model.fingertip_jacobians(&k).ok())
        })
    });
    c.bench_function("fk_only", |b| {
        b.iter(|| model.kinematics(black_box(&q)).ok())
    });
}

criterion_group!(benches, fk_and_jacobians);
criterion_main!(benches);
