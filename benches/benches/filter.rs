//! Filter steps per variant, detectors, and block-structured against dense covariance products.
//!
//! Input: the OpenShoe walk (`../shared/data/openshoe-100521-44`) with its SHOE stance flags, so
//! that the share of measurement updates is that of a real walk (26 %).

#![allow(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use nalgebra::SMatrix;
use zupt_core::config::Config;
use zupt_core::detector::{self, DetectorKind};
use zupt_core::filter::Filter;
use zupt_core::integrator::{self, Method};
use zupt_core::io::{self, Format};
use zupt_core::jacobian::{Linearization, NoiseVariances};
use zupt_core::mechanization::BiasRates;
use zupt_core::{ImuSample, NavState};

fn walk() -> (Vec<ImuSample>, Vec<bool>) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data/openshoe-100521-44/data_inert.txt");
    let rec = io::read(&p, Format::Openshoe).expect("OpenShoe data in ../shared/data");
    let cfg = Config::default();
    let (stance, _) = detector::detect(
        &rec.samples,
        &cfg.detector,
        cfg.gravity_m_s2,
        cfg.sample_period_s,
    );
    (rec.samples, stance)
}

const BATCH: usize = 2000;

fn filter_steps(c: &mut Criterion) {
    let (samples, stance) = walk();
    let start = 3000; // mid-walk
    let mut g = c.benchmark_group("filter_step");
    g.throughput(Throughput::Elements(BATCH as u64));
    for v in 1..=7u8 {
        let cfg = Config::variant(v).unwrap();
        let x0 = NavState::default();
        let f0 = Filter::new(&cfg, x0, samples[start - 1]);
        g.bench_function(format!("variant_{v}"), |b| {
            b.iter_batched_ref(
                || f0.clone(),
                |f| {
                    for k in start..start + BATCH {
                        f.step(black_box(&samples[k]), stance[k]).unwrap();
                    }
                },
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

fn detectors(c: &mut Criterion) {
    let (samples, _) = walk();
    let mut g = c.benchmark_group("detector_window");
    g.throughput(Throughput::Elements(BATCH as u64));
    for kind in [
        DetectorKind::Shoe,
        DetectorKind::Are,
        DetectorKind::Mv,
        DetectorKind::Mag,
    ] {
        let cfg = zupt_core::config::DetectorConfig {
            kind,
            ..Default::default()
        };
        g.bench_function(format!("{kind:?}").to_lowercase(), |b| {
            b.iter(|| {
                let mut n = 0usize;
                for k in 0..BATCH {
                    if detector::statistic(kind, samples[k..k + cfg.window].iter(), &cfg, 9.81)
                        < cfg.threshold
                    {
                        n += 1;
                    }
                }
                n
            })
        });
    }
    g.finish();
}

/// The streaming detector per sample over the OpenShoe walk: the fixed SHOE (W = 3) against
/// the adaptive one (W = 5 at 250 Hz, the histogram split and the stride rule).
fn streaming_detectors(c: &mut Criterion) {
    let (samples, _) = walk();
    let mut g = c.benchmark_group("streaming_detector");
    g.throughput(Throughput::Elements(samples.len() as u64));
    for kind in [DetectorKind::Shoe, DetectorKind::Adaptive] {
        let cfg = zupt_core::config::DetectorConfig {
            kind,
            ..Default::default()
        };
        g.bench_function(format!("{kind:?}").to_lowercase(), |b| {
            b.iter(|| {
                let mut d = detector::StreamingDetector::new(&cfg, 9.81, 0.004);
                let mut n = 0usize;
                for s in &samples {
                    d.push(*s, None, |_, st| n += usize::from(st));
                }
                n
            })
        });
    }
    g.finish();
}

/// One RK4 step of the 15×15 Riccati equation (eq. 7): F applied by blocks against dense products.
fn riccati_block_vs_dense(c: &mut Criterion) {
    let lin = Linearization {
        r_nb: zupt_core::math::dcm_from_euler(0.1, -0.2, 0.7),
        f_n: nalgebra::Vector3::new(1.0, -2.0, -9.0),
        rates: BiasRates::default(),
    };
    let q = NoiseVariances {
        acc: 1e-3,
        acc_vertical: 1e-3,
        gyro: 1e-5,
        acc_bias: 1e-14,
        gyro_bias: 1e-14,
    };
    let gqg = lin.gqg::<15>(&q);
    let fd = lin.dense::<15>();
    let p0 = SMatrix::<f64, 15, 15>::identity() * 1e-3;
    let mut g = c.benchmark_group("riccati_rk4_15");
    g.bench_function("block", |b| {
        b.iter(|| {
            integrator::step(Method::Rk4, black_box(&p0), 0.004, |_, p| {
                let a = lin.apply(p);
                a + a.transpose() + gqg
            })
        })
    });
    g.bench_function("fused", |b| {
        let lins = [lin; 7];
        let mut ws = zupt_core::covariance::Workspace::default();
        b.iter(|| {
            let mut p = black_box(p0);
            zupt_core::covariance::step(Method::Rk4, &mut p, 0.004, &q, &lins, &mut ws);
            p
        })
    });
    g.bench_function("dense", |b| {
        b.iter(|| {
            integrator::step(Method::Rk4, black_box(&p0), 0.004, |_, p| {
                fd * p + p * fd.transpose() + gqg
            })
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    filter_steps,
    detectors,
    streaming_detectors,
    riccati_block_vs_dense
);
criterion_main!(benches);
