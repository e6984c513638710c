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
        scenario::Scenario::Straight,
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

/// The least a rapier step costs at 8 kHz, for comparison with the simulator's goal of 100×
/// real time (8 × 10⁵ steps per wall second, 1.25 µs per step): one dynamic ball in free fall
/// (no contact), and one resting on a fixed ground (one contact). Throughput in simulated ms.
fn rapier_floor(c: &mut Criterion) {
    use rapier3d::prelude::{ColliderBuilder, PhysicsWorld, RigidBodyBuilder};
    let world = |ground: bool| {
        let mut w = PhysicsWorld {
            gravity: rapier3d::math::Vector::new(0.0, 0.0, 9.81),
            ..Default::default()
        };
        w.integration_parameters.dt = 1.0 / 8000.0;
        w.integration_parameters.num_solver_iterations = 1;
        if ground {
            w.insert(
                RigidBodyBuilder::fixed().translation(rapier3d::math::Vector::new(0.0, 0.0, 0.5)),
                ColliderBuilder::cuboid(500.0, 500.0, 0.5),
            );
        }
        w.insert(
            RigidBodyBuilder::dynamic()
                .translation(rapier3d::math::Vector::new(0.0, 0.0, -0.02))
                .can_sleep(false),
            ColliderBuilder::ball(0.02),
        );
        w
    };
    let mut grp = c.benchmark_group("rapier_floor_8khz");
    grp.throughput(Throughput::Elements(100));
    for (name, ground) in [("free_ball_sim_ms", false), ("resting_ball_sim_ms", true)] {
        let mut w = world(ground);
        grp.bench_function(name, |b| {
            b.iter(|| {
                // 100 ms of simulated time.
                for _ in 0..800 {
                    w.step();
                }
            })
        });
    }
    grp.finish();
}

criterion_group!(benches, bench, rapier_floor);
criterion_main!(benches);
