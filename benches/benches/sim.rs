//! Simulated walking seconds per wall second: the rapier3d foot at 8 kHz physics plus the
//! bmi085 IMU model, one core (a 2-stride straight walk, 6.2 s of simulated time).

#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use zupt_gait_sim::gait::{self, GaitParams};
use zupt_gait_sim::imu_model::ImuModel;
use zupt_gait_sim::scenario::{self, ScenarioParams};

fn bench(c: &mut Criterion) {
    let g = GaitParams {
        rest_s: 1.0,
        ..Default::default()
    };
    let fp = scenario::footprints(
        "straight",
        &ScenarioParams {
            strides: 2,
            ..Default::default()
        },
        &g,
        1,
    )
    .unwrap();
    let w = gait::simulate(&fp, &g, 1).unwrap();
    let sim_s = w.truth.last().unwrap().t_s;
    let imu = ImuModel::preset("bmi085").unwrap();
    let truth = w.true_imu();
    let mut grp = c.benchmark_group("simulator");
    grp.sample_size(10);
    // Throughput in simulated milliseconds, so that "elem/s" reads as simulated ms per wall second.
    grp.throughput(Throughput::Elements((sim_s * 1000.0) as u64));
    grp.bench_function("physics_8khz_plus_bmi085_sim_ms", |b| {
        b.iter(|| {
            let w = gait::simulate(&fp, &g, 1).unwrap();
            imu.apply(&w.true_imu(), w.rate_hz, 2).unwrap()
        })
    });
    grp.bench_function("imu_model_only_bmi085_sim_ms", |b| {
        b.iter(|| imu.apply(&truth, w.rate_hz, 2).unwrap())
    });
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
