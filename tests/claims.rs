//! The paper's headline claims (its §IV–V) on simulated walks: bmi085 preset at 2 kHz, harsh heel
//! strikes (harshness 1), the estimator's own SHOE detector, 16 paired trials with fixed seeds
//! (deterministic: the same numbers on every run). Where a claim holds with significance
//! (Wilcoxon p < 0.05) it is asserted; where it does not in our simulation, the test asserts what
//! we measured and says so. Nothing here is tuned to make a claim come out.

use zupt::montecarlo::{paired, run_experiment, stats, wilcoxon, Experiment};
use zupt_gait_sim::scenario::ScenarioParams;

fn rows() -> &'static [zupt::montecarlo::TrialRow] {
    static ROWS: std::sync::OnceLock<Vec<zupt::montecarlo::TrialRow>> = std::sync::OnceLock::new();
    ROWS.get_or_init(|| {
        let e = Experiment {
            trials: 16,
            harshness: vec![1.0],
            seed: 2022,
            // The paper's fixed detector, as these claims were measured with.
            stance: zupt::montecarlo::McStance::Shoe,
            scenario_params: ScenarioParams {
                strides: 8,
                ..Default::default()
            },
            ..Default::default()
        };
        run_experiment(&e).unwrap()
    })
}

fn diff(a: u8, b: u8, m: &str) -> (f64, f64, f64, f64) {
    let d = paired(rows(), a, b, m.parse().expect("a metric name"));
    let s = stats(&d);
    let p = wilcoxon(&d);
    eprintln!(
        "{a} -> {b} {m}: mean {:+.4} [{:+.4}, {:+.4}] p {p:.4}",
        s.mean, s.ci_low, s.ci_high
    );
    (s.mean, s.ci_low, s.ci_high, p)
}

/// Paper: omitting the biases (No. 1) beats adding them with Euler (No. 2).
/// Measured here: no significant difference in the eq. 20 position error (the gyro turn-on bias
/// of the bmi085 preset drives both filters' heading drift alike); No. 2's height is better.
/// The claim does not reproduce.
#[test]
fn claim_2_worse_than_1() {
    let (_, _, _, p) = diff(1, 2, "pos_rms_m");
    assert!(
        p > 0.05,
        "a significant position difference between 1 and 2 appeared (p = {p})"
    );
    let (m, _, hi, p) = diff(1, 2, "height_rms_m");
    assert!(
        m < 0.0 && hi < 0.0 && p < 0.05,
        "height: No. 2 no longer better than No. 1"
    );
}

/// Paper: RK4 (No. 3) and the total state (No. 4) recover from No. 2.
/// Measured here: neither is better than No. 2 in position. The differences are millimetres
/// and go the other way where they are significant: on these 16 trials 2 → 3 is +0.3 mm
/// (p = 0.86) and 2 → 4 +6.1 mm (p = 0.002); over the 200 trials of docs/RESULTS.md ("Monte
/// Carlo (SHOE at OpenShoe's γ)") 2 → 3 is +8.4 mm (p < 0.001). Both
/// are slightly better in height. No recovery, because No. 2 lost nothing. (With the
/// simulator's earlier noise draws, `rand_distr`'s, these 16 trials too had No. 3 and 4
/// significantly worse by millimetres.)
#[test]
fn claim_3_and_4_better_than_2() {
    for b in [3, 4] {
        let (m, _, hi, p) = diff(2, b, "pos_rms_m");
        assert!(
            !(hi < 0.0 && p < 0.05),
            "No. {b} is now significantly better than No. 2 in position: the claim reproduces"
        );
        assert!(
            m.abs() < 0.05,
            "No. {b} differs from No. 2 by {m} m, more than millimetres"
        );
        let (m, _, hi, _) = diff(2, b, "height_rms_m");
        assert!(
            m < 0.0 && hi < 0.0,
            "No. {b}'s height no longer better than No. 2's"
        );
    }
}

/// Paper: No. 4's height error is below No. 1's. Reproduces, significantly.
#[test]
fn claim_4_height_below_1() {
    let (m, _, hi, p) = diff(1, 4, "height_rms_m");
    assert!(
        m < 0.0 && hi < 0.0 && p < 0.05,
        "No. 4's height is not below No. 1's: {m} (p = {p})"
    );
}

/// Paper: ZARU (5), Gauss-Markov (6) and RK6 (7) bring no consistent gain.
/// Measured here: ZARU brings a large, significant gain in position and yaw (the bmi085 preset's
/// 1 °/s turn-on gyro bias is what ZARU observes), so for No. 5 the claim does not reproduce;
/// Gauss-Markov and RK6 change the mean position error by less than a centimetre, with no gain
/// that is both significant and larger than 1 cm: the claim reproduces for Nos. 6 and 7.
#[test]
fn claim_5_6_7_no_consistent_gain() {
    let (m, _, hi, p) = diff(4, 5, "pos_rms_m");
    assert!(
        m < -0.1 && hi < 0.0 && p < 0.05,
        "ZARU no longer gives a large gain: {m} (p = {p})"
    );
    let (m, _, hi, p) = diff(4, 5, "yaw_rms_deg");
    assert!(
        m < 0.0 && hi < 0.0 && p < 0.05,
        "ZARU no longer reduces the yaw error: {m} (p = {p})"
    );
    for (a, b) in [(5, 6), (6, 7)] {
        // "no consistent gain": not a gain that is both significant and larger than 1 cm
        let (m, _, _, p) = diff(a, b, "pos_rms_m");
        assert!(
            !(p < 0.05 && m < -0.01),
            "No. {b} gains {m} m against No. {a} (p = {p})"
        );
        assert!(
            m.abs() < 0.01,
            "No. {b} changes the mean position error by {m} m against No. {a}"
        );
    }
}
