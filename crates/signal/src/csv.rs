//! Reading demonstrations from CSV.
//!
//! The format: a header `t,<name>,<name>,...`, then one row per sample, `t`
//! in seconds. A UTF-8 byte-order mark and CRLF line ends are accepted;
//! surrounding whitespace in cells is ignored. Rows are streamed, and files
//! over [`CsvOptions::max_bytes`] are refused before reading, so a huge file
//! never exhausts memory.

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};
use crate::trajectory::{Trajectory, check_time, check_unique_names};

/// Options for reading a demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvOptions {
    /// Coordinates to keep, by name and in this order; `None` keeps all.
    pub columns: Option<Vec<String>>,
    /// Largest file accepted, in bytes. Default 256 MiB (about 4 million
    /// rows of 3 coordinates; a demonstration is a few hundred KB).
    pub max_bytes: u64,
}

impl Default for CsvOptions {
    fn default() -> Self {
        Self {
            columns: None,
            max_bytes: 256 * 1024 * 1024,
        }
    }
}

impl Trajectory {
    /// Reads a demonstration from a CSV file; the file name labels errors.
    pub fn from_csv_path(path: impl AsRef<Path>, options: &CsvOptions) -> Result<Self> {
        let path = path.as_ref();
        let source_name = path.display().to_string();
        let io = |e: std::io::Error| Error::Io {
            source_name: source_name.clone(),
            message: e.to_string(),
        };
        let bytes = std::fs::metadata(path).map_err(io)?.len();
        if bytes > options.max_bytes {
            return Err(Error::TooLarge {
                source_name,
                bytes,
                limit: options.max_bytes,
            });
        }
        let file = std::fs::File::open(path).map_err(io)?;
        Self::from_csv_reader(std::io::BufReader::new(file), &source_name, options)
    }

    /// Reads a demonstration from CSV text; `source_name` labels errors.
    ///
    /// A stream longer than [`CsvOptions::max_bytes`] is refused with
    /// [`Error::TooLarge`] (its `bytes` then counts what was read before
    /// stopping, one past the limit), never returned cut short.
    pub fn from_csv_reader<R: Read>(
        reader: R,
        source_name: &str,
        options: &CsvOptions,
    ) -> Result<Self> {
        let limit = options.max_bytes;
        let mut csv = ::csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(reader.take(limit.saturating_add(1)));
        let result = read_records(&mut csv, source_name, options);
        // `take` stops one byte past the limit: if it got there, the text
        // was cut, and whatever was parsed is not the whole file.
        if csv.get_ref().limit() == 0 {
            return Err(Error::TooLarge {
                source_name: source_name.to_owned(),
                bytes: limit.saturating_add(1),
                limit,
            });
        }
        result
    }
}

/// Parses the header and rows of a CSV demonstration.
fn read_records<R: Read>(
    csv: &mut ::csv::Reader<R>,
    source_name: &str,
    options: &CsvOptions,
) -> Result<Trajectory> {
    let mut record = ::csv::StringRecord::new();
    let io = |e: ::csv::Error| Error::Io {
        source_name: source_name.to_owned(),
        message: e.to_string(),
    };
    if !csv.read_record(&mut record).map_err(io)? {
        return Err(Error::Empty {
            source_name: source_name.to_owned(),
        });
    }
    let header: Vec<String> = record
        .iter()
        .enumerate()
        .map(|(i, cell)| {
            let cell = if i == 0 {
                cell.trim_start_matches('\u{feff}')
            } else {
                cell
            };
            cell.trim().to_owned()
        })
        .collect();
    if header.len() == 1 && header[0].is_empty() {
        return Err(Error::Empty {
            source_name: source_name.to_owned(),
        });
    }
    if header[0] != "t" {
        return Err(Error::MissingTime {
            source_name: source_name.to_owned(),
            found: header[0].clone(),
        });
    }
    check_unique_names(source_name, &header, 1)?;
    let all_names = &header[1..];
    if all_names.is_empty() {
        return Err(Error::NoCoordinates {
            source_name: source_name.to_owned(),
        });
    }
    // Which CSV cell feeds each kept coordinate.
    let picked: Vec<usize> = match &options.columns {
        None => (1..header.len()).collect(),
        Some(wanted) => wanted
            .iter()
            .map(|name| {
                all_names
                    .iter()
                    .position(|n| n == name)
                    .map(|i| i + 1)
                    .ok_or_else(|| Error::UnknownColumn {
                        source_name: source_name.to_owned(),
                        name: name.clone(),
                        available: all_names.join(","),
                    })
            })
            .collect::<Result<_>>()?,
    };
    let names: Vec<String> = picked.iter().map(|&c| header[c].clone()).collect();
    check_unique_names(source_name, &names, 1)?;
    if names.is_empty() {
        return Err(Error::NoCoordinates {
            source_name: source_name.to_owned(),
        });
    }

    let mut t = Vec::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut rows = Vec::new(); // file row of each sample, for time errors
    // Rows are read as bytes and each cell trimmed where it is parsed: the
    // reader's own trimming rebuilds every record, a third of the reading.
    let mut bytes = ::csv::ByteRecord::new();
    while csv.read_byte_record(&mut bytes).map_err(io)? {
        let row = bytes.position().map_or(0, |p| p.line() as usize);
        // Text first: a cell cut by a stray byte is an encoding error, not
        // a short row.
        if let Err(e) = std::str::from_utf8(bytes.as_slice()) {
            return Err(Error::Io {
                source_name: source_name.to_owned(),
                message: format!("row {row}: {e}"),
            });
        }
        if bytes.len() == 1 && bytes[0].trim_ascii().is_empty() {
            continue; // blank line
        }
        if bytes.len() != header.len() {
            return Err(Error::RaggedRow {
                source_name: source_name.to_owned(),
                row,
                expected: header.len(),
                found: bytes.len(),
            });
        }
        let cell = |c: usize| -> Result<f64> {
            // Checked above: every cell of the record is text.
            let text = std::str::from_utf8(&bytes[c]).unwrap_or_default();
            parse_cell(source_name, row, &header[c], text.trim())
        };
        t.push(cell(0)?);
        for (column, &c) in columns.iter_mut().zip(&picked) {
            column.push(cell(c)?);
        }
        rows.push(row);
    }
    if t.is_empty() {
        return Err(Error::HeaderOnly {
            source_name: source_name.to_owned(),
        });
    }
    if let Err(e) = check_time(source_name, &t, 0) {
        return Err(renumber(e, &rows));
    }
    Trajectory::new(source_name, t, names, columns)
}

fn parse_cell(source_name: &str, row: usize, column: &str, cell: &str) -> Result<f64> {
    let value: f64 = cell.parse().map_err(|_| Error::NonNumeric {
        source_name: source_name.to_owned(),
        row,
        column: column.to_owned(),
        cell: cell.chars().take(40).collect(),
    })?;
    if !value.is_finite() {
        return Err(Error::NonFinite {
            source_name: source_name.to_owned(),
            row,
            column: column.to_owned(),
            value,
        });
    }
    Ok(value)
}

/// Maps the sample index of a time error to the file row it came from.
fn renumber(e: Error, rows: &[usize]) -> Error {
    match e {
        Error::DuplicateTime {
            source_name,
            row,
            t,
        } => Error::DuplicateTime {
            source_name,
            row: rows[row],
            t,
        },
        Error::TimeNotIncreasing {
            source_name,
            row,
            previous,
            current,
        } => Error::TimeNotIncreasing {
            source_name,
            row: rows[row],
            previous,
            current,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Trajectory> {
        Trajectory::from_csv_reader(text.as_bytes(), "demo.csv", &CsvOptions::default())
    }

    const GOOD: &str = "t,x,y\n0,1,2\n0.01,1.5,2.5\n0.02,2,3\n0.03,2.5,3.5\n";

    #[test]
    fn reads_a_good_file() {
        let tr = read(GOOD).unwrap();
        assert_eq!(tr.names(), ["x", "y"]);
        assert_eq!(tr.t(), [0.0, 0.01, 0.02, 0.03]);
        assert_eq!(tr.column(1).unwrap(), [2.0, 2.5, 3.0, 3.5]);
    }

    #[test]
    fn bom_crlf_and_spaces_are_accepted() {
        let text = "\u{feff}t, x ,y\r\n0,1,2\r\n0.01,1.5,2.5\r\n0.02,2,3\r\n0.03,2.5,3.5\r\n";
        let tr = read(text).unwrap();
        assert_eq!(tr, read(GOOD).unwrap());
    }

    #[test]
    fn selects_columns_in_the_order_asked() {
        let options = CsvOptions {
            columns: Some(vec!["y".into(), "x".into()]),
            ..Default::default()
        };
        let tr = Trajectory::from_csv_reader(GOOD.as_bytes(), "d", &options).unwrap();
        assert_eq!(tr.names(), ["y", "x"]);
        let options = CsvOptions {
            columns: Some(vec!["q".into()]),
            ..Default::default()
        };
        let e = Trajectory::from_csv_reader(GOOD.as_bytes(), "d", &options).unwrap_err();
        assert!(
            e.to_string().contains("no column `q` (available: x,y)"),
            "{e}"
        );
    }

    #[test]
    fn every_bad_input_names_where() {
        let cases: &[(&str, &str)] = &[
            ("", "demo.csv: the file is empty"),
            ("t,x,y\n", "demo.csv: only a header, no data rows"),
            ("time,x\n0,1\n", "row 1: the first column must be `t`"),
            ("t\n0\n1\n", "no coordinate columns"),
            (
                "t,x,x\n0,1,1\n",
                "row 1, column 3: duplicate column name `x`",
            ),
            (
                "t,x\n0,1\n0.01,abc\n",
                "row 3, column `x`: `abc` is not a number",
            ),
            (
                "t,x\n0,1\n0.01,NaN\n",
                "row 3, column `x`: value NaN is not finite",
            ),
            (
                "t,x\n0,1\n0.01,inf\n",
                "row 3, column `x`: value inf is not finite",
            ),
            ("t,x\n0,1\n0.01,1,2\n", "row 3: 3 cells, the header has 2"),
            (
                "t,x\n0,1\n0.02,1\n0.01,1\n0.03,1\n",
                "row 4: time 0.01 s is before",
            ),
            (
                "t,x\n0,1\n0.01,1\n0.01,1\n0.03,1\n",
                "row 4: duplicate time stamp 0.01",
            ),
            ("t,x\n0,1\n", "demo.csv: 1 samples, need at least 4"),
        ];
        for (text, want) in cases {
            let e = read(text).expect_err(text);
            assert!(
                e.to_string().contains(want),
                "{text:?}: got `{e}`, want `{want}`"
            );
        }
    }

    #[test]
    fn oversized_files_are_refused_before_reading() {
        let dir = std::env::temp_dir().join(format!("cyclic-signal-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("big.csv");
        std::fs::write(&path, GOOD).unwrap();
        let options = CsvOptions {
            max_bytes: 10,
            ..Default::default()
        };
        let e = Trajectory::from_csv_path(&path, &options).unwrap_err();
        assert!(matches!(e, Error::TooLarge { limit: 10, .. }), "{e}");
        let e = Trajectory::from_csv_path(dir.join("missing.csv"), &options).unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
