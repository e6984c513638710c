//! The gait validation tool (`zupt::gait_validation`, `examples/gait_validation.rs`): what it
//! computes, and the goals the default walk meets against the real PyShoe walk.

use std::path::Path;

use zupt::gait_validation::{compare, profile, recorded, simulated, CHANNELS, GOAL_CORRELATION};
use zupt_gait_sim::gait::{FootMotion, GaitParams};

fn pyshoe_walk() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/pyshoe-vicon/2017-11-22-11-23-25.csv")
}

/// A walk compared with itself correlates 1 in every channel with peak ratios of 1, and with a
/// copy shifted in time (a later start) it is the same: strides are cut at stance onsets and
/// resampled over their own duration. A record without a stance onset has no profile.
#[test]
fn the_comparison_measures_shape_and_level() {
    let (s, st) = simulated(GaitParams::default()).unwrap();
    let p = profile(&s, &st).expect("strides");
    assert!(p.strides >= 5, "{}", p.strides);
    let c = compare(&p, &p);
    for k in 0..CHANNELS.len() {
        assert!((c.correlation[k] - 1.0).abs() < 1e-12, "{}", CHANNELS[k]);
        assert_eq!(c.peak_ratio[k], 1.0);
    }
    let shifted: Vec<_> = s
        .iter()
        .map(|x| zupt_core::ImuSample {
            t_s: x.t_s + 100.0,
            ..*x
        })
        .collect();
    let q = profile(&shifted, &st).unwrap();
    assert_eq!(q.strides, p.strides);
    for k in 0..CHANNELS.len() {
        for (a, b) in p.mean[k].iter().zip(&q.mean[k]) {
            assert!((a - b).abs() < 1e-6 * (1.0 + a.abs()), "{}", CHANNELS[k]);
        }
    }
    assert!(profile(&s, &vec![true; s.len()]).is_none());
}

/// Against the PyShoe walk the default walk meets its pitch-rate goal (correlation of the mean
/// strides ≥ 0.8; 0.92 measured): the sagittal motion is right. The out-of-plane channels and
/// |f| do not meet theirs (docs/RESULTS.md's table): the simulated foot moves in a plane.
#[test]
fn the_default_walk_pitches_like_a_real_one() {
    let (s, st) = simulated(GaitParams::default()).unwrap();
    let sim = profile(&s, &st).unwrap();
    let (r, rst) = recorded(&pyshoe_walk()).unwrap();
    let real = profile(&r, &rst).unwrap();
    assert!(real.strides >= 15, "{}", real.strides);
    let c = compare(&sim, &real);
    let pitch = 5;
    assert!(
        c.correlation[pitch] >= GOAL_CORRELATION[pitch],
        "pitch-rate correlation {}",
        c.correlation[pitch]
    );
}

/// The natural foot motion (`--foot-motion natural`: toe-out, inversion, sway, swing yaw and
/// stride variation at literature values, none fitted) brings the lateral specific force and
/// the yaw rate of the mean stride to the PyShoe walk's shape (correlations 0.74 and 0.75
/// measured, goal ≥ 0.5) where the planar foot has none (≈ 0), and keeps the pitch.
#[test]
fn natural_foot_motion_leaves_the_plane() {
    let (r, rst) = recorded(&pyshoe_walk()).unwrap();
    let real = profile(&r, &rst).unwrap();
    let (s, st) = simulated(GaitParams::default()).unwrap();
    let planar = compare(&profile(&s, &st).unwrap(), &real);
    let (s, st) = simulated(GaitParams::default().with_foot_motion(FootMotion::Natural)).unwrap();
    let natural = compare(&profile(&s, &st).unwrap(), &real);
    for k in [2, 6] {
        assert!(planar.correlation[k].abs() < 0.2, "{}", CHANNELS[k]);
        assert!(
            natural.correlation[k] >= GOAL_CORRELATION[k],
            "{}: {}",
            CHANNELS[k],
            natural.correlation[k]
        );
        assert!(natural.peak_ratio[k] > 5.0 * planar.peak_ratio[k]);
    }
    assert!(natural.correlation[5] >= GOAL_CORRELATION[5]);
}
