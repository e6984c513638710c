//! The stages of `zupt run --output` per sample, apart: reading a CSV row (both passes'
//! reads), formatting a trajectory row, and the writer to `/dev/null`. With the filter and
//! detector benchmarks (`filter.rs`) they add up to the CPU a sample costs end to end.
//!
//! Input: the OpenShoe walk written as `scripts/big_csv.py` writes it (time in s with three
//! decimals, the logger's own digits), so rows are as long as the throughput measurement's.

#![allow(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use zupt_core::config::Config;
use zupt_core::input::InputSpec;
use zupt_core::io::csv::CsvReader;
use zupt_core::io::{self, Format};
use zupt_core::navigator;

fn openshoe() -> (String, Vec<zupt_core::Output>) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data/openshoe-100521-44/data_inert.txt");
    let rows: Vec<String> = std::fs::read_to_string(&p)
        .expect("OpenShoe data in ../shared/data")
        .lines()
        .map(str::split_whitespace)
        .map(Iterator::collect::<Vec<_>>)
        .filter(|t| t.len() >= 17 && t[0].starts_with("0x"))
        .map(|t| t[1..7].join(","))
        .collect();
    let mut csv = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    for (k, r) in rows.iter().enumerate() {
        csv += &format!("{:.3},{r}\n", k as f64 * 0.004);
    }
    let rec = io::read(&p, Format::Openshoe).expect("OpenShoe data");
    let out = navigator::run(&Config::variant(1).unwrap(), &rec.samples, None).unwrap();
    (csv, out)
}

fn stages(c: &mut Criterion) {
    let (csv, out) = openshoe();
    let n = csv.lines().count() as u64 - 1;
    let spec = InputSpec::default();
    let mut g = c.benchmark_group("run_stage");
    g.throughput(Throughput::Elements(n));
    g.bench_function("read_row_all_columns", |b| {
        b.iter(|| {
            let mut r = CsvReader::new(Path::new("bench.csv"), csv.as_bytes(), false, &spec)
                .expect("header");
            let mut s = 0.0;
            while let Some(row) = r.next_row().expect("row") {
                s += row.sample.t_s;
            }
            black_box(s)
        })
    });
    g.bench_function("read_row_time_gyro", |b| {
        b.iter(|| {
            let mut r = CsvReader::new(Path::new("bench.csv"), csv.as_bytes(), false, &spec)
                .expect("header");
            let mut s = 0.0;
            while let Some(row) = r.next_row_time_gyro().expect("row") {
                s += row.sample.t_s;
            }
            black_box(s)
        })
    });
    g.throughput(Throughput::Elements(out.len() as u64));
    g.bench_function("write_row_dev_null", |b| {
        let mut w = zupt::trajectory::TrajectoryWriter::create(Path::new("/dev/null"), true)
            .expect("/dev/null");
        b.iter(|| {
            for o in &out {
                w.row(black_box(o)).expect("write");
            }
        })
    });
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
