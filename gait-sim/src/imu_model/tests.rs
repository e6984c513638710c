//! Tests of the IMU error model.

use super::*;

fn still(n: usize, fs: f64) -> Vec<TrueImu> {
    (0..n)
        .map(|k| TrueImu {
            t_s: k as f64 / fs,
            f_b: Vector3::new(0.0, 0.0, -G0),
            w_b: Vector3::zeros(),
        })
        .collect()
}

fn only(e: impl Fn(&mut Effects)) -> Effects {
    let mut x = ImuModel::preset("ideal").unwrap().effects;
    e(&mut x);
    x
}

fn model(tr: TriadErrors, effects: Effects, fs: f64) -> ImuModel {
    ImuModel {
        name: "test".into(),
        acc: tr,
        gyro: tr,
        g_sensitivity: PerAxis::all(0.0),
        internal_rate_hz: fs,
        output_rate_hz: fs,
        decimation: Decimation::Subsample,
        effects,
    }
}

/// White noise of density N has Allan deviation N/√τ: slope −½, value N at τ = 1 s (IEEE 952).
#[test]
fn allan_recovers_white_noise_density() {
    let fs = 100.0;
    let nd = 0.01;
    let m = model(
        TriadErrors {
            noise_density: PerAxis::all(nd),
            ..Default::default()
        },
        only(|e| e.white_noise = true),
        fs,
    );
    let out = m.apply(&still(720_000, fs), fs, 1).unwrap();
    let y: Vec<f64> = out.iter().map(|s| s.gyro_rad_s.x).collect();
    let a1 = allan_deviation(&y, fs, 100);
    let a10 = allan_deviation(&y, fs, 1000);
    assert!((a1 / nd - 1.0).abs() < 0.05, "N read {a1}, set {nd}");
    let slope = (a10 / a1).log10();
    assert!((slope + 0.5).abs() < 0.05, "slope {slope}");
}

/// A bias random walk of density K has Allan deviation K·√(τ/3): slope +½, value K at τ = 3 s.
/// K is read per axis; the slope from the three axes' mean Allan deviations, because at
/// τ = 30 s a 2-hour record holds only 240 clusters and one axis's slope spreads by ±0.02 (1σ,
/// 36 axis-seeds measured), which a ±0.05 bound on one axis catches now and then.
#[test]
fn allan_recovers_random_walk_density() {
    let fs = 100.0;
    let k = 1e-3;
    let m = model(
        TriadErrors {
            random_walk_density: PerAxis::all(k),
            ..Default::default()
        },
        only(|e| e.random_walk = true),
        fs,
    );
    let out = m.apply(&still(720_000, fs), fs, 2).unwrap();
    let (mut m3, mut m30) = (0.0, 0.0);
    for axis in 0..3 {
        let y: Vec<f64> = out.iter().map(|s| s.gyro_rad_s[axis]).collect();
        let a3 = allan_deviation(&y, fs, 300);
        assert!((a3 / k - 1.0).abs() < 0.05, "K read {a3}, set {k}");
        m3 += a3 / 3.0;
        m30 += allan_deviation(&y, fs, 3000) / 3.0;
    }
    let slope = (m30 / m3).log10();
    assert!((slope - 0.5).abs() < 0.05, "slope {slope}");
}

/// The Gauss-Markov correlation time is recovered from the autocorrelation (lag where it falls to 1/e).
#[test]
fn gauss_markov_correlation_time() {
    let fs = 50.0;
    let tau = 2.0;
    let m = model(
        TriadErrors {
            gm_sigma: PerAxis::all(1.0),
            gm_tau_s: PerAxis::all(tau),
            ..Default::default()
        },
        only(|e| e.gauss_markov = true),
        fs,
    );
    let out = m.apply(&still(500_000, fs), fs, 3).unwrap();
    let y: Vec<f64> = out.iter().map(|s| s.acc_m_s2.x + G0 * 0.0).collect();
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let yc: Vec<f64> = y.iter().map(|v| v - mean).collect();
    let c0: f64 = yc.iter().map(|v| v * v).sum::<f64>();
    // the sample still has the true −g on z only; x is pure GM
    let lag = (1..1000)
        .find(|&l| yc.iter().zip(&yc[l..]).map(|(a, b)| a * b).sum::<f64>() / c0 < (-1.0f64).exp())
        .unwrap();
    let est = lag as f64 / fs;
    assert!((est / tau - 1.0).abs() < 0.1, "τ read {est}, set {tau}");
    assert!(((c0 / y.len() as f64).sqrt() - 1.0).abs() < 0.1);
}

/// A sine sweep through the low-pass: the gain falls to 1/√2 at the configured bandwidth.
#[test]
fn low_pass_minus_3db_at_bandwidth() {
    let fs = 8000.0;
    let bw = 353.0;
    let m = model(
        TriadErrors {
            bandwidth_hz: bw,
            ..Default::default()
        },
        only(|e| e.low_pass = true),
        fs,
    );
    let gain = |f: f64| {
        let n = 16000;
        let tr: Vec<TrueImu> = (0..n)
            .map(|k| TrueImu {
                t_s: k as f64 / fs,
                f_b: Vector3::new(
                    (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin(),
                    0.0,
                    0.0,
                ),
                w_b: Vector3::zeros(),
            })
            .collect();
        let out = m.apply(&tr, fs, 4).unwrap();
        out[n / 2..]
            .iter()
            .map(|s| s.acc_m_s2.x.abs())
            .fold(0.0, f64::max)
    };
    // sweep: find where the gain crosses 1/√2
    let mut f3 = 0.0;
    let mut f = 50.0;
    while f < 2000.0 {
        if gain(f) < std::f64::consts::FRAC_1_SQRT_2 {
            f3 = f;
            break;
        }
        f *= 1.02;
    }
    assert!((f3 / bw - 1.0).abs() < 0.05, "−3 dB at {f3} Hz, set {bw}");
    assert!((gain(bw) - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.02);
}

#[test]
fn saturation_clamps_and_quantisation_steps() {
    let fs = 1000.0;
    let m = model(
        TriadErrors {
            range: 5.0,
            lsb: 0.25,
            ..Default::default()
        },
        only(|e| {
            e.saturation = true;
            e.quantization = true;
        }),
        fs,
    );
    let tr: Vec<TrueImu> = (0..1000)
        .map(|k| TrueImu {
            t_s: k as f64 / fs,
            f_b: Vector3::new(10.0 * (k as f64 * 0.01).sin(), 0.1234, 0.0),
            w_b: Vector3::new(-7.0, 0.0, 0.0),
        })
        .collect();
    let out = m.apply(&tr, fs, 5).unwrap();
    assert!(out.iter().all(|s| s.acc_m_s2.x.abs() <= 5.0));
    assert!(out.iter().any(|s| s.acc_m_s2.x == 5.0) && out.iter().any(|s| s.acc_m_s2.x == -5.0));
    assert!(out.iter().all(|s| s.gyro_rad_s.x == -5.0));
    assert!(
        out.iter().all(|s| (s.acc_m_s2.y - 0.0).abs() < 1e-12),
        "0.1234 rounds to 0 at LSB 0.25"
    );
    assert!(out
        .iter()
        .all(|s| ((s.acc_m_s2.x / 0.25).round() * 0.25 - s.acc_m_s2.x).abs() < 1e-12));
}

/// The samples saturation clipped are counted per triad, and the warning names both counts and
/// the fix; without saturation nothing is counted, whatever the values.
#[test]
fn clipped_samples_are_counted_and_named() {
    let fs = 1000.0;
    let tr: Vec<TrueImu> = (0..1000)
        .map(|k| TrueImu {
            t_s: k as f64 / fs,
            // |f_x| ≥ 5 where |sin| ≥ ½, about 2/3 of the samples; ω_x = −7 always
            f_b: Vector3::new(10.0 * (k as f64 * 0.01).sin(), 0.0, 0.0),
            w_b: Vector3::new(-7.0, 0.0, 0.0),
        })
        .collect();
    let triad = TriadErrors {
        range: 5.0,
        ..Default::default()
    };
    let m = model(triad, only(|e| e.saturation = true), fs);
    let out = m.apply(&tr, fs, 5).unwrap();
    let c = m.clipped(&out);
    let want_acc = tr.iter().filter(|t| t.f_b.x.abs() >= 5.0).count();
    assert_eq!((c.samples, c.acc, c.gyro), (1000, want_acc, 1000));
    assert!(want_acc > 600 && want_acc < 700, "{want_acc}");
    let w = m.clipped_warning(&c).expect("a warning");
    assert!(
        w.contains(&format!("{want_acc} samples"))
            && w.contains("1000 (100.00 %) at the gyro's ±5.00 rad/s"),
        "{w}"
    );
    assert!(w.contains("`range` under [acc] or [gyro]"), "{w}");
    let unclipped = model(triad, only(|_| {}), fs);
    let c = unclipped.clipped(&unclipped.apply(&tr, fs, 5).unwrap());
    assert_eq!((c.acc, c.gyro), (0, 0));
    assert!(unclipped.clipped_warning(&c).is_none());
}

/// A 130 Hz tone sampled internally at 1 kHz and output at 100 Hz aliases to 30 Hz under
/// plain subsampling (full amplitude) and is suppressed by averaging over each block.
#[test]
fn tone_above_nyquist_aliases_under_subsampling_not_averaging() {
    let fs = 1000.0;
    let tone = 130.0;
    let tr: Vec<TrueImu> = (0..20000)
        .map(|k| TrueImu {
            t_s: k as f64 / fs,
            f_b: Vector3::new(
                (2.0 * std::f64::consts::PI * tone * k as f64 / fs).sin(),
                0.0,
                0.0,
            ),
            w_b: Vector3::zeros(),
        })
        .collect();
    let mut m = model(TriadErrors::default(), only(|_| {}), fs);
    m.output_rate_hz = 100.0;
    let amp = |m: &ImuModel| {
        m.apply(&tr, fs, 6)
            .unwrap()
            .iter()
            .map(|s| s.acc_m_s2.x.abs())
            .fold(0.0, f64::max)
    };
    let sub = amp(&m);
    m.decimation = Decimation::Average;
    let avg = amp(&m);
    assert!(sub > 0.9, "subsampled alias amplitude {sub}");
    assert!(avg < 0.25, "averaged amplitude {avg}");
    // a FIR of ten equal taps is the averaging filter
    m.decimation = Decimation::Fir(vec![0.1; 10]);
    assert!((amp(&m) - avg).abs() < 1e-9);
}

#[test]
fn ideal_is_point_samples_and_seeds_are_deterministic() {
    let fs = 8000.0;
    let tr: Vec<TrueImu> = (0..800)
        .map(|k| TrueImu {
            t_s: k as f64 / fs,
            f_b: Vector3::new(k as f64, 1.0, 2.0),
            w_b: Vector3::new(0.1, k as f64 * 0.01, 0.3),
        })
        .collect();
    let m = ImuModel::preset("ideal").unwrap();
    let out = m.apply(&tr, fs, 0).unwrap();
    assert_eq!(out.len(), 200);
    assert_eq!(out[0].acc_m_s2, tr[0].f_b);
    assert_eq!(out[1].gyro_rad_s, tr[4].w_b);
    assert_eq!(out[1].t_s, tr[4].t_s);
    let b = ImuModel::preset("bmi085").unwrap();
    assert_eq!(b.apply(&tr, fs, 42).unwrap(), b.apply(&tr, fs, 42).unwrap());
    assert_ne!(b.apply(&tr, fs, 42).unwrap(), b.apply(&tr, fs, 43).unwrap());
    for p in PRESETS {
        ImuModel::preset(p).unwrap().validate().unwrap();
    }
}

#[test]
fn toml_override_and_errors() {
    let p = std::path::Path::new("imu.toml");
    let m = ImuModel::from_toml(
        "preset = \"bmi085\"\noutput_rate_hz = 1000.0\n[gyro]\nnoise_density = 1e-4\n",
        p,
    )
    .unwrap();
    assert_eq!(m.output_rate_hz, 1000.0);
    assert_eq!(m.gyro.noise_density, PerAxis::all(1e-4));
    assert_eq!(m.acc, ImuModel::preset("bmi085").unwrap().acc);
    let e = ImuModel::from_toml("preset = \"bmi085\"\n[gyro]\nnoise = 1e-4\n", p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("imu.toml:3") && e.contains("noise"), "{e}");
    let e = ImuModel::from_toml("preset = \"nope\"\n", p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("imu.toml:1") && e.contains("nope"), "{e}");
}

/// Per-axis values: one number for all three axes or an array of three; a wrong shape or
/// an out-of-range axis is an error naming the file, the line and the field.
#[test]
fn per_axis_values_from_toml() {
    let p = std::path::Path::new("imu.toml");
    let m = ImuModel::from_toml(
        "preset = \"bmi085\"\n[acc]\nnoise_density = [1e-3, 2e-3, 3e-3]\n[gyro]\nscale_factor = 0.01\n",
        p,
    )
    .unwrap();
    assert_eq!(m.acc.noise_density, PerAxis([1e-3, 2e-3, 3e-3]));
    assert_eq!(m.gyro.scale_factor, PerAxis::all(0.01));
    assert_eq!(
        m.gyro.noise_density,
        ImuModel::preset("bmi085").unwrap().gyro.noise_density
    );
    let text = "preset = \"bmi085\"\n[acc]\nrange = 50.0\n[gyro]\ngm_tau_s = [1.0, 2.0]\n";
    let e = ImuModel::from_toml(text, p).unwrap_err().to_string();
    assert!(
        e.contains("imu.toml:5") && e.contains("gyro.gm_tau_s"),
        "{e}"
    );
    let text = "[acc]\ngm_tau_s = 5.0\n[gyro]\ngm_tau_s = [1.0, -2.0, 3.0]\n";
    let e = ImuModel::from_toml(text, p).unwrap_err().to_string();
    assert!(
        e.contains("imu.toml:4") && e.contains("gyro.gm_tau_s") && e.contains("axis y"),
        "{e}"
    );
}

/// An FIR decimation with no taps, a non-finite tap or no DC gain is refused, naming the
/// file, line and field (it would write all-zero or all-NaN samples).
#[test]
fn bad_fir_taps_are_refused() {
    let p = std::path::Path::new("imu.toml");
    for (taps, what) in [
        ("[]", "0 taps"),
        ("[0.5, nan]", "not finite"),
        ("[1.0, -1.0]", "sum to 0"),
    ] {
        let text = format!("preset = \"bmi085\"\ndecimation = {{ fir = {taps} }}\n");
        let e = ImuModel::from_toml(&text, p).unwrap_err().to_string();
        assert!(
            e.contains("imu.toml:2: decimation.fir") && e.contains(what),
            "{taps}: {e}"
        );
    }
}

/// The bias instability is flicker noise: its Allan deviation is flat at 0.664·B across
/// the band (within 10 % at 0.5, 1, 2 and 5 s for τ_max = 100 s, from a 3000 s record;
/// a single Gauss-Markov process with τ = 100 s would rise as √t there, ×3.2 over the
/// decade).
#[test]
fn bias_instability_has_a_flat_allan_floor() {
    let (fs, b) = (100.0, 1e-3);
    let m = model(
        TriadErrors {
            bias_instability: PerAxis::all(b),
            bias_instability_tau_s: PerAxis::all(100.0),
            ..Default::default()
        },
        only(|e| e.bias_instability = true),
        fs,
    );
    let out = m.apply(&still(300_000, fs), fs, 11).unwrap();
    for axis in 0..3 {
        let y: Vec<f64> = out.iter().map(|s| s.gyro_rad_s[axis]).collect();
        for t in [0.5, 1.0, 2.0, 5.0] {
            let a = allan_deviation(&y, fs, (t * fs) as usize);
            assert!(
                (a / (0.664 * b) - 1.0).abs() < 0.10,
                "axis {axis}, τ = {t} s: {a:.3e} vs {:.3e}",
                0.664 * b
            );
        }
    }
}

/// Each axis takes its own white-noise density: the per-axis standard deviations of a
/// stationary record are the configured densities times √f_s (within 3 %, 40 000 samples).
#[test]
fn per_axis_noise_densities_apply_per_axis() {
    let fs = 1000.0;
    let nd = [1e-3, 4e-3, 2e-3];
    let m = model(
        TriadErrors {
            noise_density: PerAxis(nd),
            ..Default::default()
        },
        only(|e| e.white_noise = true),
        fs,
    );
    let out = m.apply(&still(40_000, fs), fs, 9).unwrap();
    for (i, want) in nd.iter().enumerate() {
        let y: Vec<f64> = out.iter().map(|s| s.gyro_rad_s[i]).collect();
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
        let want = want * fs.sqrt();
        assert!((sd / want - 1.0).abs() < 0.03, "axis {i}: {sd} vs {want}");
    }
}
