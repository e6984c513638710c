//! The Appendix's eight conclusions (BRIEF §5), checked by the null-space analysis of B (eq. 6),
//! on the paper's own matrices (eqs. 22–23) and on the filter's Jacobians at level, yawed and
//! tilted stances.

use zupt_core::observability::{paper_model, stance_model, Analysis, Class};
use zupt_core::state::{ATT, BA, BG};

fn names(a: &Analysis, class: Class) -> Vec<&'static str> {
    zupt_core::state::STATE_NAMES
        .iter()
        .zip(&a.states)
        .filter(|(_, s)| s.class == class)
        .map(|(n, _)| *n)
        .collect()
}

/// Conclusions 1–8 at a level stance: position and yaw unobservable, velocity observable, roll
/// paired with b_ay and pitch with b_ax, b_az, b_gx, b_gy observable, b_gz observable only with ZARU.
fn check_level(a: &Analysis, zaru: bool) {
    for s in ["r_n", "r_e", "r_d", "yaw"] {
        assert_eq!(a.class_of(s).class, Class::Unobservable, "{s}");
    }
    for s in ["v_n", "v_e", "v_d", "b_az", "b_gx", "b_gy"] {
        assert_eq!(a.class_of(s).class, Class::Observable, "{s}");
    }
    assert_eq!(a.class_of("roll").class, Class::Indistinguishable);
    assert_eq!(a.class_of("roll").with, vec!["b_ay"]);
    assert_eq!(a.class_of("b_ay").with, vec!["roll"]);
    assert_eq!(a.class_of("pitch").with, vec!["b_ax"]);
    assert_eq!(a.class_of("b_ax").with, vec!["pitch"]);
    let gz = if zaru {
        Class::Observable
    } else {
        Class::Unobservable
    };
    assert_eq!(a.class_of("b_gz").class, gz);
    // rank: 15 minus 3 (position) minus 1 (yaw) minus 2 (tilt/bias pairs) minus 1 without ZARU.
    assert_eq!(a.rank, if zaru { 9 } else { 8 });
}

#[test]
fn paper_matrices_level_stance() {
    for zaru in [false, true] {
        let (f, h) = paper_model(9.81, zaru);
        check_level(&Analysis::new(&f, &h), zaru);
    }
}

#[test]
fn filter_jacobians_level_stance() {
    for zaru in [false, true] {
        let (f, h) = stance_model(0.0, 0.0, 0.0, 9.81, zaru);
        check_level(&Analysis::new(&f, &h), zaru);
    }
}

/// At a yawed (level) stance the horizontal tilt errors pair with rotated combinations of b_ax
/// and b_ay: the null vector `g ε_n + (R δb_a)_e`… is unobservable, so roll and pitch are each
/// indistinguishable from both horizontal accelerometer biases; the rest is as at yaw 0.
#[test]
fn yawed_stance() {
    for yaw_deg in [30.0f64, 90.0, -135.0] {
        for zaru in [false, true] {
            let (f, h) = stance_model(0.0, 0.0, yaw_deg.to_radians(), 9.81, zaru);
            let a = Analysis::new(&f, &h);
            for s in ["r_n", "r_e", "r_d", "yaw"] {
                assert_eq!(a.class_of(s).class, Class::Unobservable);
            }
            for s in ["v_n", "v_e", "v_d", "b_az", "b_gx", "b_gy"] {
                assert_eq!(
                    a.class_of(s).class,
                    Class::Observable,
                    "{s} at yaw {yaw_deg}"
                );
            }
            if yaw_deg != 90.0 {
                for t in ["roll", "pitch"] {
                    let w = &a.class_of(t).with;
                    assert!(
                        w.contains(&"b_ax") && w.contains(&"b_ay"),
                        "{t} at yaw {yaw_deg}: {w:?}"
                    );
                }
            }
            // The exact null directions: ε = e_n with b_a = Rᵀ(…) — checked as directions.
            let y = yaw_deg.to_radians();
            let g = 9.81;
            // δv̇ = [f_n×] ε − R δb_a with f_n = (0,0,−g): (g ε_e − (Rδb_a)_n, −g ε_n − (Rδb_a)_e).
            // ε_n = 1 is cancelled by R δb_a = (0, −g, 0), i.e. δb_a = Rᵀ (0, −g, 0).
            let mut v = [0.0; 15];
            v[ATT] = 1.0;
            v[BA] = -g * y.sin();
            v[BA + 1] = -g * y.cos();
            assert!(a.is_unobservable_direction(&v), "yaw {yaw_deg}");
            let gz = if zaru {
                Class::Observable
            } else {
                Class::Unobservable
            };
            assert_eq!(a.class_of("b_gz").class, gz);
        }
    }
}

/// At a tilted stance the body-frame biases mix through R_nb. The generalised statements hold:
/// position and yaw unobservable, velocity observable, each horizontal tilt error
/// indistinguishable from an accelerometer-bias direction, and the gyro bias along the vertical
/// (`R_nbᵀ e_d` in the body frame) unobservable without ZARU and observable with it.
#[test]
fn tilted_stance_generalised() {
    let (roll, pitch, yaw) = (12f64.to_radians(), -8f64.to_radians(), 40f64.to_radians());
    let r = zupt_core::math::dcm_from_euler(roll, pitch, yaw);
    let g = 9.81;
    for zaru in [false, true] {
        let (f, h) = stance_model(roll, pitch, yaw, g, zaru);
        let a = Analysis::new(&f, &h);
        for s in ["r_n", "r_e", "r_d", "yaw"] {
            assert_eq!(a.class_of(s).class, Class::Unobservable, "{s}");
        }
        for s in ["v_n", "v_e", "v_d"] {
            assert_eq!(a.class_of(s).class, Class::Observable, "{s}");
        }
        for (k, t) in [(0usize, "roll"), (1, "pitch")] {
            let c = a.class_of(t);
            assert_eq!(c.class, Class::Indistinguishable, "{t}");
            assert!(
                c.with.iter().any(|w| w.starts_with("b_a")),
                "{t}: {:?}",
                c.with
            );
            // ε_k together with δb_a = Rᵀ (±g e_⊥) is a null direction.
            let fix = if k == 0 {
                nalgebra::Vector3::new(0.0, -g, 0.0)
            } else {
                nalgebra::Vector3::new(g, 0.0, 0.0)
            };
            let ba = r.transpose() * fix;
            let mut v = [0.0; 15];
            v[ATT + k] = 1.0;
            v[BA..BA + 3].copy_from_slice(ba.as_slice());
            assert!(a.is_unobservable_direction(&v), "{t}");
        }
        let vert = r.transpose() * nalgebra::Vector3::new(0.0, 0.0, 1.0);
        let mut v = [0.0; 15];
        v[BG..BG + 3].copy_from_slice(vert.as_slice());
        assert_eq!(
            a.is_unobservable_direction(&v),
            !zaru,
            "vertical gyro bias, zaru = {zaru}"
        );
        // A horizontal gyro-bias direction is observable either way.
        let horiz = r.transpose() * nalgebra::Vector3::new(1.0, 0.0, 0.0);
        v[BG..BG + 3].copy_from_slice(horiz.as_slice());
        assert!(!a.is_unobservable_direction(&v));
        assert_eq!(a.rank, if zaru { 9 } else { 8 });
        let _ = names(&a, Class::Observable);
    }
}
