use std::io::Read;

use super::*;

fn open<'a>(text: &'a str, spec: &InputSpec) -> Result<CsvReader<&'a [u8]>> {
    CsvReader::new(Path::new("t.csv"), text.as_bytes(), false, spec)
}

/// One column named for two inputs is an error naming both (it was a panic when a later
/// message named the input left without a column).
#[test]
fn a_column_named_for_two_inputs_is_an_error() {
    let spec = InputSpec {
        columns: Some("t=t_s,ax=ax,ay=ax,az=az,gx=gx,gy=gy,gz=gz".parse().unwrap()),
        ..InputSpec::default()
    };
    let e = open("t_s,ax,ay,az,gx,gy,gz\n0,1,2,3,4,5,6\n", &spec)
        .unwrap_err()
        .to_string();
    assert!(e.contains("t.csv:1") && e.contains("both input"), "{e}");
}

/// A skipped preamble line longer than [`MAX_LINE_BYTES`] is skipped whole, a bounded piece at
/// a time: the header and the rows after it read as they are (its remainder was once taken
/// for the header).
#[test]
fn a_long_skipped_line_is_skipped_whole() {
    let spec = InputSpec {
        skip_rows: 1,
        ..InputSpec::default()
    };
    let text = format!(
        "{}\nt_s,ax,ay,az,gx,gy,gz\n0,1,2,3,4,5,6\n",
        "x".repeat(3 * MAX_LINE_BYTES)
    );
    let mut r = open(&text, &spec).unwrap();
    let row = r.next_row().unwrap().unwrap();
    assert_eq!((row.line, row.sample.acc_m_s2.x), (3, 1.0));
    assert!(r.next_row().unwrap().is_none());
}

/// A line of 64 MiB without a line break (a file of zeros, a binary) is an error naming
/// line 1, after at most [`MAX_LINE_BYTES`] of it were read (it used to be read whole, at
/// 5–6 times its size in memory).
#[test]
fn an_endless_line_is_refused() {
    let zeros = std::io::repeat(0).take(64 << 20);
    let e = CsvReader::new(
        Path::new("z.csv"),
        std::io::BufReader::new(zeros),
        false,
        &InputSpec::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("z.csv:1") && e.contains("longer than"), "{e}");
    assert!(e.len() < 300, "the line is not echoed: {e}");
}

/// A header of a million names (7 MB) or of more than [`MAX_COLUMNS`] is refused at once
/// (the duplicate check was quadratic: 10⁵ names took 15 s), and 10⁴ names are checked
/// for duplicates in linear time.
#[test]
fn a_huge_header_is_refused_and_a_wide_one_is_fast() {
    let names = |n: usize| {
        (0..n)
            .map(|i| format!("c{i}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    // 7 MB: longer than a line may be
    let huge = names(1_000_000) + "\n";
    let e = open(&huge, &InputSpec::default()).unwrap_err().to_string();
    assert!(e.contains("t.csv:1: line: longer than"), "{e}");
    let many = names(MAX_COLUMNS + 1) + "\n";
    let e = open(&many, &InputSpec::default()).unwrap_err().to_string();
    assert!(e.contains("more than 10000"), "{e}");
    let wide = names(MAX_COLUMNS) + ",c5\n";
    assert!(open(&wide, &InputSpec::default()).is_err());
    let dup = names(MAX_COLUMNS - 1) + ",c7\n";
    let dup = open(&dup, &InputSpec::default()).unwrap_err().to_string();
    assert!(dup.contains("`c7` appears twice"), "{dup}");
}
