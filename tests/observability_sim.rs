//! The Appendix's observability claims, checked empirically: the core filter runs on simulated
//! straight walks (level stance, heading north, so body and navigation axes coincide in stance)
//! with the truth stance, for the `ideal` and `bmi085` IMUs, and the covariance is read at the
//! start and end of every foot-flat phase.

use zupt::simulate::{run_spec, SimSpec};
use zupt_core::state::{ATT, BA, BG, POS, VEL};
use zupt_core::{Config, Navigator};
use zupt_gait_sim::gait::{GaitParams, GRAVITY};
use zupt_gait_sim::imu_model::ImuModel;
use zupt_gait_sim::scenario::ScenarioParams;

struct Phase {
    /// Before the first ZUPT of the phase.
    start: nalgebra::SMatrix<f64, 15, 15>,
    /// At the end of the phase.
    end: nalgebra::SMatrix<f64, 15, 15>,
}

fn stance_covariances(imu: &str, variant: u8) -> Vec<Phase> {
    let mut model = ImuModel::preset(imu).unwrap();
    if imu == "ideal" {
        model.output_rate_hz = 500.0;
        model.internal_rate_hz = 500.0;
    } else {
        model.output_rate_hz = 500.0;
        model.internal_rate_hz = 8000.0;
    }
    let spec = SimSpec {
        scenario: zupt_gait_sim::scenario::Scenario::Straight,
        seed: 3,
        imu_seed: 4,
        gravity_m_s2: GRAVITY,
        gait: GaitParams::default(),
        scenario_params: ScenarioParams {
            strides: 8,
            ..Default::default()
        },
        imu: model,
        stats: None,
    };
    let run = run_spec(&spec).unwrap();
    let mut cfg = Config::variant(variant).unwrap();
    cfg.gravity_m_s2 = GRAVITY;
    cfg.sample_period_s = 1.0 / spec.imu.output_rate_hz;
    cfg.detector.kind = zupt_core::detector::DetectorKind::External;
    // ZARU as a measurement that can inform at all: the default σ (0.1 rad/s, for real feet)
    // is 20× the prior σ of the gyro bias; on these stances 0.002 rad/s is honest.
    cfg.zaru_sigma_rad_s = 0.002;
    let mut nav = Navigator::new(&cfg).unwrap();
    let mut phases = Vec::new();
    let mut cur: Option<(
        nalgebra::SMatrix<f64, 15, 15>,
        usize,
        Option<nalgebra::SMatrix<f64, 15, 15>>,
    )> = None;
    let mut prev: Option<nalgebra::SMatrix<f64, 15, 15>> = None;
    let settle = (0.05 * spec.imu.output_rate_hz) as usize;
    for (k, s) in run.imu.iter().enumerate() {
        nav.push(*s, Some(run.stance[k]), |_| {}).unwrap();
        let Some(f) = nav.filter() else { continue };
        let p = f.covariance15();
        match (run.stance[k], cur.as_mut()) {
            (true, None) => cur = Some((prev.unwrap_or(p), 1, None)),
            (true, Some(c)) => {
                c.1 += 1;
                if c.1 == settle {
                    c.2 = Some(p);
                }
            }
            (false, Some(c)) => {
                if let Some(settled) = c.2 {
                    let _ = settled;
                    phases.push(Phase {
                        start: c.0,
                        end: prev.unwrap(),
                    });
                }
                cur = None;
            }
            _ => {}
        }
        prev = Some(p);
    }
    // drop the initial rest (not preceded by a swing)
    phases.remove(0);
    assert!(phases.len() >= 6, "{} stance phases", phases.len());
    phases
}

fn sd(p: &nalgebra::SMatrix<f64, 15, 15>, i: usize) -> f64 {
    p[(i, i)].sqrt()
}

fn corr(p: &nalgebra::SMatrix<f64, 15, 15>, i: usize, j: usize) -> f64 {
    p[(i, j)] / (sd(p, i) * sd(p, j))
}

/// Thresholds, and why:
/// - velocity is measured directly at every stance sample: at the end of a stance its σ is below
///   half the ZUPT σ (0.01 m/s; repeated measurements average the noise down) and at least 4×
///   below its value at the end of the swing (measured ~0.025 m/s at 500 Hz);
/// - b_a,z, b_ω,x, b_ω,y are observable but only through the slow coupling of eq. (24): their σ
///   must shrink from their initial σ (end of the last stance below 70 % of it);
/// - position and yaw are unobservable: a stance removes only the part of their error that is
///   correlated with the swing's velocity error (measured: position σ falls by up to ~67 % in a
///   stance, and keeps falling by a few % after the first 50 ms while the velocity converges),
///   but no information accumulates across stance phases: at the end of every stance their σ
///   is at least what it was at the end of the previous one;
/// - b_ω,z: with ZARU its σ ends below 20 % of the initial σ, at least 3× lower than without. Without ZARU it still shrinks somewhat
///   (measured: by 4–6 % within a stance and to 0.81–0.88 over 8 strides), a finding against the
///   letter of the Appendix: in swing the pitched foot tips body z away from the vertical, so
///   b_ω,z correlates with the velocity error, which each stance then measures. The level-stance
///   analysis does not cover that;
/// - roll/b_a,y and pitch/b_a,x stay strongly correlated, the crossed pairs roll/b_a,x and
///   pitch/b_a,y do not: at the end of every stance |ρ| of each indistinguishable pair exceeds
///   0.5 plus |ρ| of both crossed pairs. (The limit |ρ| = 1 belongs to an IMU that never moves;
///   swings at other attitudes separate the pairs. Measured: 0.85–0.88 with ZUPT, 0.79 with
///   ZUPT + ZARU; an absolute bound of 0.9, set before measuring, failed, so the criterion is the
///   contrast with the crossed pairs, which are near zero.)
fn check(imu: &str) {
    let mut no_zaru_gz = f64::NAN;
    for (variant, zaru) in [(4u8, false), (5, true)] {
        let ph = stance_covariances(imu, variant);
        let (first, last) = (&ph[0], ph.last().unwrap());
        // The measured values the doc comment quotes (`cargo test --release --test observability_sim -- --nocapture`).
        let rho = |a, b| {
            ph.iter()
                .map(|p| corr(&p.end, a, b).abs())
                .fold((1.0f64, 0.0f64), |m, r| (m.0.min(r), m.1.max(r)))
        };
        let pos_fall = ph
            .iter()
            .map(|p| 1.0 - sd(&p.end, POS) / sd(&p.start, POS))
            .fold(0.0f64, f64::max);
        let gz_stance = ph
            .iter()
            .map(|p| 1.0 - sd(&p.end, BG + 2) / sd(&p.start, BG + 2))
            .fold(0.0f64, f64::max);
        eprintln!(
            "{imu} v{variant}: |ρ(roll,b_ay)| {:?}, |ρ(pitch,b_ax)| {:?}, largest in-stance fall of σ(r_n) {pos_fall:.3}, of σ(b_gz) {gz_stance:.3}, σ(b_gz) end/prior {:.3}",
            rho(ATT, BA + 1),
            rho(ATT + 1, BA),
            sd(&last.end, BG + 2) / Config::default().initial_sigma.gyro_bias_rad_s
        );
        for p in &ph {
            for i in 0..3 {
                assert!(
                    sd(&p.end, VEL + i) < 0.25 * sd(&p.start, VEL + i)
                        && sd(&p.end, VEL + i) < 0.005,
                    "{imu} v{variant}: velocity σ {} → {}",
                    sd(&p.start, VEL + i),
                    sd(&p.end, VEL + i)
                );
            }
            let crossed = corr(&p.end, ATT, BA)
                .abs()
                .max(corr(&p.end, ATT + 1, BA + 1).abs());
            for (a, b, n) in [(ATT, BA + 1, "roll/b_ay"), (ATT + 1, BA, "pitch/b_ax")] {
                let r = corr(&p.end, a, b).abs();
                assert!(
                    r > crossed + 0.5,
                    "{imu} v{variant}: |ρ({n})| = {r} against crossed {crossed}"
                );
            }
        }
        for w in ph.windows(2) {
            for i in [POS, POS + 1, POS + 2, ATT + 2] {
                assert!(
                    sd(&w[1].end, i) >= sd(&w[0].end, i),
                    "{imu} v{variant}: state {i} σ fell across stance phases: {} → {}",
                    sd(&w[0].end, i),
                    sd(&w[1].end, i)
                );
            }
        }
        for i in [BA + 2, BG, BG + 1] {
            let prior = if i == BA + 2 {
                Config::default().initial_sigma.acc_bias_m_s2
            } else {
                Config::default().initial_sigma.gyro_bias_rad_s
            };
            assert!(
                sd(&last.end, i) < 0.7 * prior,
                "{imu} v{variant}: state {i} σ {prior} → {}",
                sd(&last.end, i)
            );
        }
        for i in 0..3 {
            assert!(
                sd(&last.end, POS + i) > sd(&first.end, POS + i),
                "{imu} v{variant}: position σ did not grow"
            );
        }
        assert!(
            sd(&last.end, ATT + 2) > sd(&first.end, ATT + 2),
            "{imu} v{variant}: yaw σ did not grow"
        );
        let gz = sd(&last.end, BG + 2) / Config::default().initial_sigma.gyro_bias_rad_s;
        if zaru {
            assert!(gz < 0.2, "{imu}: b_gz σ ratio with ZARU {gz}");
            assert!(
                gz < no_zaru_gz / 3.0,
                "{imu}: b_gz σ ratio {gz} with ZARU against {no_zaru_gz} without"
            );
        } else {
            assert!(gz > 0.5, "{imu}: b_gz σ ratio without ZARU {gz}");
            no_zaru_gz = gz;
        }
    }
}

#[test]
fn observability_claims_ideal_imu() {
    check("ideal");
}

#[test]
fn observability_claims_bmi085() {
    check("bmi085");
}
