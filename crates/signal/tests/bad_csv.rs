//! The CSV part of the bad-input catalogue: every malformed demonstration
//! is a typed [`Error`] naming the source, row and column, every oddity a
//! tracker really writes (BOM, CRLF, gaps) is accepted and reported, and
//! random text never panics.
//!
//! | input | answer |
//! |---|---|
//! | empty file, blank lines only | [`Error::Empty`] |
//! | header only | [`Error::HeaderOnly`] |
//! | first column not `t` | [`Error::MissingTime`] with the found name |
//! | `t` and nothing else | [`Error::NoCoordinates`] |
//! | duplicate column names | [`Error::DuplicateColumn`] with name and column |
//! | non-numeric cell | [`Error::NonNumeric`] with row, column and cell |
//! | NaN, inf, -inf, 1e999 | [`Error::NonFinite`] with row and column |
//! | time backwards | [`Error::TimeNotIncreasing`] with the row |
//! | time repeating | [`Error::DuplicateTime`] with the row |
//! | huge gap | accepted, [`Trajectory::sampling`] reports it |
//! | one sample | [`Error::TooFewRows`] |
//! | ragged rows (short, long) | [`Error::RaggedRow`] with row and cell counts |
//! | BOM, CRLF, CR, spaces, blank lines | accepted, same values |
//! | invalid UTF-8 | [`Error::Io`] naming the source |
//! | 1 GB file | [`Error::TooLarge`] from the file size, before reading |
//! | stream over the limit | [`Error::TooLarge`], never a silently cut file |

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use cyclic_signal::{CsvOptions, Error, MIN_TRAJECTORY_SAMPLES, Trajectory};
use proptest::prelude::*;

const GOOD: &str = "t,x,y\n0,1,2\n0.01,1.5,2.5\n0.02,2,3\n0.03,2.5,3.5\n";

fn read(text: &str) -> Result<Trajectory, Error> {
    read_bytes(text.as_bytes())
}

fn read_bytes(bytes: &[u8]) -> Result<Trajectory, Error> {
    Trajectory::from_csv_reader(bytes, "demo.csv", &CsvOptions::default())
}

/// The error of `text`, which must name the source in its message.
fn error(text: &str) -> Error {
    let e = read(text).expect_err(text);
    assert!(e.to_string().starts_with("demo.csv: "), "{text:?}: `{e}`");
    e
}

/// A fresh directory under the system's temporary directory.
fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cyclic-bad-csv-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn empty_inputs() {
    for text in ["", "\n", "\n\n\r\n", "   \n"] {
        assert!(matches!(error(text), Error::Empty { .. }), "{text:?}");
    }
    for text in ["t,x\n", "t,x\n\n\n", "t,x\r\n  \r\n"] {
        assert!(matches!(error(text), Error::HeaderOnly { .. }), "{text:?}");
    }
}

#[test]
fn header_defects_name_the_column() {
    match error("time,x\n0,1\n") {
        Error::MissingTime { found, .. } => assert_eq!(found, "time"),
        e => panic!("{e}"),
    }
    match error("x,t\n0,1\n") {
        Error::MissingTime { found, .. } => assert_eq!(found, "x"),
        e => panic!("{e}"),
    }
    assert!(matches!(error("t\n0\n1\n"), Error::NoCoordinates { .. }));
    match error("t,x,y,x\n0,1,2,3\n") {
        Error::DuplicateColumn { name, column, .. } => {
            assert_eq!((name.as_str(), column), ("x", 4));
        }
        e => panic!("{e}"),
    }
    // `t` again as a coordinate is a duplicate too.
    assert!(matches!(
        error("t,x,t\n0,1,2\n"),
        Error::DuplicateColumn { column: 3, .. }
    ));
}

#[test]
fn bad_cells_name_row_and_column() {
    let cases = [
        ("t,x,y\n0,1,2\n0.01,1,abc\n", 3, "y", "abc"),
        ("t,x,y\n0,1,2\n0.01,1,2\n0.02,,2\n", 4, "x", ""),
        ("t,x\nzero,1\n", 2, "t", "zero"),
        ("t,x\n0,1\n0.01,0x10\n", 3, "x", "0x10"),
    ];
    for (text, row, column, cell) in cases {
        match error(text) {
            Error::NonNumeric {
                row: r,
                column: c,
                cell: s,
                ..
            } => assert_eq!((r, c.as_str(), s.as_str()), (row, column, cell), "{text:?}"),
            e => panic!("{text:?}: {e}"),
        }
    }
    // A long cell is cut in the message, so one line stays readable.
    let long = format!("t,x\n0,{}\n", "q".repeat(1000));
    match error(&long) {
        Error::NonNumeric { cell, .. } => assert_eq!(cell.len(), 40),
        e => panic!("{e}"),
    }
}

#[test]
fn non_finite_values_are_refused() {
    for (cell, column_of) in [
        ("NaN", "x"),
        ("nan", "x"),
        ("inf", "x"),
        ("-inf", "x"),
        ("infinity", "x"),
        ("1e999", "x"),
        ("-1e400", "x"),
    ] {
        let text = format!("t,x\n0,1\n0.01,{cell}\n0.02,1\n0.03,1\n");
        match error(&text) {
            Error::NonFinite { row, column, .. } => {
                assert_eq!((row, column.as_str()), (3, column_of), "{cell}");
            }
            e => panic!("{cell}: {e}"),
        }
    }
    match error("t,x\n0,1\nNaN,1\n") {
        Error::NonFinite { row: 3, column, .. } => assert_eq!(column, "t"),
        e => panic!("{e}"),
    }
}

#[test]
fn time_must_increase_strictly() {
    match error("t,x\n0,1\n0.02,1\n0.01,1\n0.03,1\n") {
        Error::TimeNotIncreasing {
            row,
            previous,
            current,
            ..
        } => {
            assert_eq!(row, 4);
            assert!((previous - 0.02).abs() < 1e-15 && (current - 0.01).abs() < 1e-15);
        }
        e => panic!("{e}"),
    }
    match error("t,x\n0,1\n0.01,1\n0.02,1\n0.02,1\n0.03,1\n") {
        Error::DuplicateTime { row, .. } => assert_eq!(row, 5),
        e => panic!("{e}"),
    }
    // Rows are file rows: blank lines before the defect are counted.
    match error("t,x\n0,1\n\n\n0.01,1\n0,1\n") {
        Error::TimeNotIncreasing { row, .. } => assert_eq!(row, 6),
        e => panic!("{e}"),
    }
    // Negative and large start times are fine.
    let tr = read("t,x\n-5,1\n-4.99,2\n-4.98,1\n-4.97,2\n").unwrap();
    assert!((tr.duration() - 0.03).abs() < 1e-12);
    let tr = read("t,x\n1e9,1\n1000000000.01,2\n1000000000.02,1\n1000000000.03,2\n").unwrap();
    assert_eq!(tr.len(), 4);
}

#[test]
fn huge_gaps_are_accepted_and_reported() {
    let mut text = String::from("t,x\n");
    for k in 0..100 {
        let t = if k < 50 {
            k as f64 * 0.01
        } else {
            3600.0 + k as f64 * 0.01
        };
        text.push_str(&format!("{t},{}\n", (k as f64).sin()));
    }
    let tr = read(&text).unwrap();
    assert_eq!(tr.len(), 100);
    let s = tr.sampling();
    assert_eq!(s.irregular_steps, 1);
    assert!((s.median_dt - 0.01).abs() < 1e-9, "{s:?}");
    assert!((s.max_dt - (3600.0 + 0.01)).abs() < 1e-6, "{s:?}");
}

#[test]
fn too_few_samples() {
    for (text, found) in [("t,x\n0,1\n", 1), ("t,x\n0,1\n1,2\n2,3\n", 3)] {
        match error(text) {
            Error::TooFewRows {
                found: f, required, ..
            } => assert_eq!((f, required), (found, MIN_TRAJECTORY_SAMPLES)),
            e => panic!("{e}"),
        }
    }
}

#[test]
fn ragged_rows_name_row_and_counts() {
    for (text, row, found) in [
        ("t,x,y\n0,1,2\n0.01,1\n", 3, 2),
        ("t,x,y\n0,1,2\n0.01,1,2,3\n", 3, 4),
        ("t,x,y\n0,1,2\n0.01,1,2\n0.02,1,2\n0.03\n", 5, 1),
    ] {
        match error(text) {
            Error::RaggedRow {
                row: r,
                expected,
                found: f,
                ..
            } => assert_eq!((r, expected, f), (row, 3, found), "{text:?}"),
            e => panic!("{text:?}: {e}"),
        }
    }
}

#[test]
fn tracker_oddities_read_the_same_values() {
    let good = read(GOOD).unwrap();
    let variants = [
        format!("\u{feff}{GOOD}"),
        GOOD.replace('\n', "\r\n"),
        format!("\u{feff}{}", GOOD.replace('\n', "\r\n")),
        GOOD.replace('\n', "\r"),
        GOOD.replace(',', " , "),
        GOOD.replace('\n', "\n\n"),
        format!("{GOOD}\n\n"),
        GOOD.trim_end().to_owned(), // no newline at the end
        GOOD.replace("0.01,", "1e-2,"),
        GOOD.replace("0,1,2", "+0.0,1.0,2.0"),
    ];
    for text in &variants {
        assert_eq!(read(text).unwrap(), good, "{text:?}");
    }
}

#[test]
fn invalid_utf8_is_an_error_naming_the_source() {
    let mut bytes = GOOD.as_bytes().to_vec();
    bytes[20] = 0xff;
    let e = read_bytes(&bytes).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
    assert!(e.to_string().starts_with("demo.csv: "), "{e}");
}

#[test]
fn a_1_gb_file_is_refused_by_its_size_before_reading() {
    let dir = temp_dir("big");
    let path = dir.join("huge.csv");
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(1 << 30).unwrap(); // sparse: costs no disk
    drop(file);
    let started = std::time::Instant::now();
    let e = Trajectory::from_csv_path(&path, &CsvOptions::default()).unwrap_err();
    match &e {
        Error::TooLarge {
            source_name,
            bytes,
            limit,
        } => {
            assert_eq!(*bytes, 1 << 30);
            assert_eq!(*limit, CsvOptions::default().max_bytes);
            assert!(source_name.ends_with("huge.csv"));
        }
        e => panic!("{e}"),
    }
    assert!(started.elapsed().as_secs_f64() < 1.0, "it was read");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_stream_over_the_limit_is_refused_not_cut() {
    // 200 rows, cut anywhere by a limit below the text's length: the rows
    // before the cut are valid, so a reader that stops silently would
    // return a shorter trajectory.
    let mut text = String::from("t,x\n");
    for k in 0..200 {
        text.push_str(&format!("{},{}\n", k as f64 * 0.01, k % 7));
    }
    let full =
        Trajectory::from_csv_reader(text.as_bytes(), "pipe", &CsvOptions::default()).unwrap();
    assert_eq!(full.len(), 200);
    for limit in [100, 1000, text.len() as u64 - 1] {
        let options = CsvOptions {
            max_bytes: limit,
            ..Default::default()
        };
        let e = Trajectory::from_csv_reader(text.as_bytes(), "pipe", &options).unwrap_err();
        assert!(
            matches!(e, Error::TooLarge { limit: l, .. } if l == limit),
            "limit {limit}: {e}"
        );
    }
    let options = CsvOptions {
        max_bytes: text.len() as u64,
        ..Default::default()
    };
    assert_eq!(
        Trajectory::from_csv_reader(text.as_bytes(), "pipe", &options).unwrap(),
        full
    );
}

/// What every accepted trajectory guarantees.
fn assert_invariants(tr: &Trajectory) -> Result<(), TestCaseError> {
    prop_assert!(tr.len() >= MIN_TRAJECTORY_SAMPLES);
    prop_assert!(tr.t().iter().all(|t| t.is_finite()));
    prop_assert!(tr.t().windows(2).all(|w| w[1] > w[0]));
    for i in 0..tr.n_coordinates() {
        let c = tr.column(i).unwrap();
        prop_assert_eq!(c.len(), tr.len());
        prop_assert!(c.iter().all(|v| v.is_finite()));
    }
    Ok(())
}

/// Characters a tracker's CSV is made of, and a few it should not hold.
const ALPHABET: &[u8] = b"t,xy0123456789.-+eE \n\r\n\n,,0.01NaNinf\xef\xbb\xbf\"";

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random text from a CSV-like alphabet: an error or a valid trajectory.
    #[test]
    fn random_csv_text_never_panics(bytes in proptest::collection::vec(proptest::sample::select(ALPHABET), 0..400)) {
        let mut text = b"t,x\n".to_vec();
        text.extend_from_slice(&bytes);
        for input in [&bytes[..], &text[..]] {
            if let Ok(tr) = read_bytes(input) {
                assert_invariants(&tr)?;
            }
        }
    }

    /// A good file with bytes replaced, inserted or removed.
    #[test]
    fn mutated_csv_never_panics(edits in proptest::collection::vec((any::<proptest::sample::Index>(), any::<u8>(), 0u8..3), 1..6)) {
        let mut bytes = GOOD.repeat(3).into_bytes();
        for (at, byte, kind) in edits {
            let i = at.index(bytes.len());
            match kind {
                0 => bytes[i] = byte,
                1 => bytes.insert(i, byte),
                _ => { bytes.remove(i); }
            }
        }
        if let Ok(tr) = read_bytes(&bytes) {
            assert_invariants(&tr)?;
        }
    }

    /// Any finite values written in Rust's shortest round-trip form are
    /// read back exactly: a good file loses nothing.
    #[test]
    fn written_values_read_back_bit_for_bit(
        steps in proptest::collection::vec(1e-6f64..10.0, 3..60),
        start in -1e6f64..1e6,
        values in proptest::collection::vec(-1e12f64..1e12, 120),
    ) {
        let mut t = vec![start];
        for s in &steps {
            let next = t[t.len() - 1] + s;
            prop_assume!(next > t[t.len() - 1]);
            t.push(next);
        }
        let x: Vec<f64> = values[..t.len()].to_vec();
        let y: Vec<f64> = values[values.len() - t.len()..].iter().map(|v| v * 1e-9).collect();
        let mut text = String::from("t,x,y\r\n");
        for k in 0..t.len() {
            text.push_str(&format!("{:?},{:?},{:?}\r\n", t[k], x[k], y[k]));
        }
        let tr = read(&text).unwrap();
        prop_assert_eq!(tr.t(), &t[..]);
        prop_assert_eq!(tr.column(0).unwrap(), &x[..]);
        prop_assert_eq!(tr.column(1).unwrap(), &y[..]);
    }
}
