//! Tests of the configuration: presets, TOML, validation.

use super::*;
use std::path::Path;

#[test]
fn presets_validate_and_roundtrip() {
    for n in 1..=7 {
        let c = Config::variant(n).unwrap();
        c.validate().unwrap();
        let t = toml::to_string(&c).unwrap();
        let back = Config::from_toml_over(&Config::default(), &t, Path::new("x.toml")).unwrap();
        assert_eq!(back, c);
    }
    assert!(Config::variant(0).is_err());
    assert!(Config::variant(8).is_err());
}

/// `zaru_gate` reads as `"off"` or `{ nis = ν }`, round-trips, and refuses a limit that is
/// not positive, naming the field.
#[test]
fn the_zaru_gate_reads_from_toml() {
    let base = Config::variant(5).unwrap();
    let path = Path::new("g.toml");
    let c = Config::from_toml_over(&base, "zaru_gate = { nis = 14.16 }\n", path).unwrap();
    assert_eq!(c.zaru_gate, ZaruGate::Nis(14.16));
    let t = toml::to_string(&c).unwrap();
    assert_eq!(Config::from_toml_over(&base, &t, path).unwrap(), c);
    let off = Config::from_toml_over(&base, "zaru_gate = \"off\"\n", path).unwrap();
    assert_eq!(off, base);
    let e = Config::from_toml_over(&base, "zaru_gate = { nis = 0.0 }\n", path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("zaru_gate.nis"), "{e}");
}

#[test]
fn toml_errors_name_file_line_field() {
    let base = Config::default();
    let e = Config::from_toml_over(
        &base,
        "zupt = true\nsample_period_s = -1.0\n",
        Path::new("c.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("c.toml:2") && e.contains("sample_period_s"),
        "{e}"
    );
    let e = Config::from_toml_over(&base, "\n[detector]\nwindoww = 3\n", Path::new("c.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("c.toml:3") && e.contains("windoww"), "{e}");
    let e = Config::from_toml_over(
        &base,
        "alignment_samples = 2147483647\n",
        Path::new("c.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("c.toml:1") && e.contains("alignment_samples"),
        "{e}"
    );
    let e = Config::from_toml_over(&base, "variant = 9\n", Path::new("c.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("variant"), "{e}");
    let c = Config::from_toml_over(
        &base,
        "variant = 5\n[detector]\nthreshold = 1e4\n",
        Path::new("c.toml"),
    )
    .unwrap();
    assert!(c.zaru && c.detector.threshold == 1e4 && c.detector.window == 3);
}

/// A value of the wrong type under a table names the line that set it and its key, not
/// line 1 of the file.
#[test]
fn wrong_type_names_its_line_and_key() {
    let base = Config::default();
    let e = Config::from_toml_over(&base, "[detector]\nwindow = 3.5\n", Path::new("c.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("c.toml:2") && e.contains("detector.window"),
        "{e}"
    );
    let e = Config::from_toml_over(
        &base,
        "# comment\n\ndetector.threshold = \"high\"\n",
        Path::new("c.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("c.toml:3") && e.contains("detector.threshold"),
        "{e}"
    );
}

/// The vertical accelerometer noise: `None` for every variant, 0.5 m/s² in the recommended
/// estimate; a written configuration reads back to itself over either base (so `None` is
/// written, as `"acc_m_s2"`); a negative σ or another word is an error naming the key.
#[test]
fn the_vertical_acc_noise_reads_and_writes_back() {
    let rec = Config::recommended();
    assert_eq!(rec.process_noise.acc_vertical_m_s2, Some(0.5));
    let path = Path::new("v.toml");
    for n in 1..=7 {
        let c = Config::variant(n).unwrap();
        assert_eq!(c.process_noise.acc_vertical_m_s2, None);
        let t = toml::to_string(&c).unwrap();
        assert!(t.contains("acc_vertical_m_s2 = \"acc_m_s2\""), "{t}");
        assert_eq!(Config::from_toml_over(&rec, &t, path).unwrap(), c);
    }
    let t = toml::to_string(&rec).unwrap();
    assert_eq!(
        Config::from_toml_over(&Config::default(), &t, path).unwrap(),
        rec
    );
    let c = Config::from_toml_over(&rec, "[process_noise]\nacc_vertical_m_s2 = 1\n", path).unwrap();
    assert_eq!(c.process_noise.acc_vertical_m_s2, Some(1.0));
    for bad in ["-0.5", "\"same\""] {
        let text = format!("[process_noise]\nacc_vertical_m_s2 = {bad}\n");
        let e = Config::from_toml_over(&rec, &text, path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("acc_vertical_m_s2") && e.contains("v.toml:2"),
            "{bad}: {e}"
        );
    }
}
