//! The trajectory type: time stamps plus `D` named coordinates.

use crate::error::{Error, Result};

/// Fewest samples a trajectory may hold (the analysis asks for more).
pub const MIN_TRAJECTORY_SAMPLES: usize = 4;

/// One demonstration: strictly increasing time stamps `t` (s) and `D` named
/// coordinates sampled at those instants (the demo's units, metres for a
/// tracker).
///
/// Sampling may be irregular (tracker drop-outs, logging jitter); every
/// consumer works on the actual time stamps. Constructing a trajectory
/// validates it, so a value of this type is always finite, ordered and
/// rectangular.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    source: String,
    t: Vec<f64>,
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

/// How evenly a trajectory is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplingReport {
    /// Median time step (s).
    pub median_dt: f64,
    /// Shortest time step (s).
    pub min_dt: f64,
    /// Longest time step (s).
    pub max_dt: f64,
    /// Steps longer than 1.5 x the median (drop-outs, jitter).
    pub irregular_steps: usize,
}

impl Trajectory {
    /// Builds a trajectory, validating lengths, finiteness and time order.
    ///
    /// `source` labels the data in error messages (a file name, `"demo 3"`).
    /// Errors name the 0-based sample index in their `row` field.
    pub fn new(
        source: impl Into<String>,
        t: Vec<f64>,
        names: Vec<String>,
        columns: Vec<Vec<f64>>,
    ) -> Result<Self> {
        let source = source.into();
        if names.is_empty() || names.len() != columns.len() {
            return Err(Error::NoCoordinates {
                source_name: source,
            });
        }
        check_unique_names(&source, &names, 1)?;
        for (name, column) in names.iter().zip(&columns) {
            if column.len() != t.len() {
                return Err(Error::LengthMismatch {
                    source_name: source,
                    column: name.clone(),
                    expected: t.len(),
                    found: column.len(),
                });
            }
        }
        if t.len() < MIN_TRAJECTORY_SAMPLES {
            return Err(Error::TooFewRows {
                source_name: source,
                found: t.len(),
                required: MIN_TRAJECTORY_SAMPLES,
            });
        }
        check_time(&source, &t, 0)?;
        for (name, column) in names.iter().zip(&columns) {
            if let Some((row, &value)) = column.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::NonFinite {
                    source_name: source,
                    row,
                    column: name.clone(),
                    value,
                });
            }
        }
        Ok(Self {
            source,
            t,
            names,
            columns,
        })
    }

    /// Builds a trajectory from borrowed slices, `columns` as `(name, values)`.
    pub fn from_slices(source: &str, t: &[f64], columns: &[(&str, &[f64])]) -> Result<Self> {
        Self::new(
            source,
            t.to_vec(),
            columns.iter().map(|(n, _)| (*n).to_owned()).collect(),
            columns.iter().map(|(_, c)| c.to_vec()).collect(),
        )
    }

    /// The label given at construction (file name for CSV input).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Time stamps (s), strictly increasing.
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// Coordinate names, in column order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Always false: a trajectory holds at least [`MIN_TRAJECTORY_SAMPLES`] samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Number of coordinates `D`.
    pub fn n_coordinates(&self) -> usize {
        self.names.len()
    }

    /// Last time stamp minus the first (s).
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }

    /// Coordinate `i`'s samples, or `None` past the last coordinate.
    pub fn column(&self, i: usize) -> Option<&[f64]> {
        self.columns.get(i).map(Vec::as_slice)
    }

    /// Index of the coordinate called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The coordinate called `name`, or a typed error listing the names.
    pub fn column_by_name(&self, name: &str) -> Result<&[f64]> {
        self.index_of(name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| self.unknown(name))
    }

    /// A trajectory with only the named coordinates, in the order given.
    pub fn select<S: AsRef<str>>(&self, names: &[S]) -> Result<Self> {
        let mut picked_names = Vec::with_capacity(names.len());
        let mut picked = Vec::with_capacity(names.len());
        for name in names {
            let name = name.as_ref();
            picked.push(self.column_by_name(name)?.to_vec());
            picked_names.push(name.to_owned());
        }
        check_unique_names(&self.source, &picked_names, 1)?;
        if picked.is_empty() {
            return Err(Error::NoCoordinates {
                source_name: self.source.clone(),
            });
        }
        Ok(Self {
            source: self.source.clone(),
            t: self.t.clone(),
            names: picked_names,
            columns: picked,
        })
    }

    /// Median, shortest and longest time step, and the count of irregular steps.
    pub fn sampling(&self) -> SamplingReport {
        let mut dt: Vec<f64> = self.t.windows(2).map(|w| w[1] - w[0]).collect();
        let min_dt = dt.iter().copied().fold(f64::INFINITY, f64::min);
        let max_dt = dt.iter().copied().fold(0.0, f64::max);
        dt.sort_by(f64::total_cmp);
        let median_dt = dt[dt.len() / 2];
        let irregular_steps = dt.iter().filter(|&&d| d > 1.5 * median_dt).count();
        SamplingReport {
            median_dt,
            min_dt,
            max_dt,
            irregular_steps,
        }
    }

    fn unknown(&self, name: &str) -> Error {
        Error::UnknownColumn {
            source_name: self.source.clone(),
            name: name.to_owned(),
            available: self.names.join(","),
        }
    }
}

/// Checks that every demonstration of a set carries the first one's
/// coordinates, in the same order.
pub fn check_same_coordinates(demos: &[Trajectory]) -> Result<()> {
    let first = demos.first().ok_or(Error::NoDemos)?;
    for (demo, d) in demos.iter().enumerate().skip(1) {
        if d.names != first.names {
            return Err(Error::MismatchedCoordinates {
                demo,
                source_name: d.source.clone(),
                expected: first.names.join(","),
                found: d.names.join(","),
            });
        }
    }
    Ok(())
}

/// `row_offset` converts a 0-based sample index into the row reported.
pub(crate) fn check_time(source: &str, t: &[f64], row_offset: usize) -> Result<()> {
    for (i, &ti) in t.iter().enumerate() {
        if !ti.is_finite() {
            return Err(Error::NonFinite {
                source_name: source.to_owned(),
                row: i + row_offset,
                column: "t".to_owned(),
                value: ti,
            });
        }
        if i > 0 {
            let previous = t[i - 1];
            // Exact equality is the defect being reported, not a tolerance test.
            #[allow(clippy::float_cmp)]
            let repeated = ti == previous;
            if repeated {
                return Err(Error::DuplicateTime {
                    source_name: source.to_owned(),
                    row: i + row_offset,
                    t: ti,
                });
            }
            if ti < previous {
                return Err(Error::TimeNotIncreasing {
                    source_name: source.to_owned(),
                    row: i + row_offset,
                    previous,
                    current: ti,
                });
            }
        }
    }
    Ok(())
}

/// `column_offset` converts a 0-based name index into the column reported.
pub(crate) fn check_unique_names(
    source: &str,
    names: &[String],
    column_offset: usize,
) -> Result<()> {
    for (i, name) in names.iter().enumerate() {
        if names[..i].contains(name) {
            return Err(Error::DuplicateColumn {
                source_name: source.to_owned(),
                name: name.clone(),
                column: i + column_offset,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize) -> Vec<f64> {
        (0..n).map(|i| i as f64 * 0.01).collect()
    }

    #[test]
    fn builds_and_selects() {
        let t = ramp(5);
        let x = vec![1.0; 5];
        let y = vec![2.0; 5];
        let tr = Trajectory::from_slices("demo", &t, &[("x", &x), ("y", &y)]).unwrap();
        assert_eq!(tr.len(), 5);
        assert_eq!(tr.n_coordinates(), 2);
        assert!((tr.duration() - 0.04).abs() < 1e-15);
        let s = tr.select(&["y"]).unwrap();
        assert_eq!(s.names(), ["y"]);
        assert_eq!(s.column(0).unwrap(), &y[..]);
        assert!(matches!(
            tr.select(&["q"]),
            Err(Error::UnknownColumn { ref name, .. }) if name == "q"
        ));
    }

    #[test]
    fn rejects_bad_slices() {
        let t = ramp(5);
        let short = vec![0.0; 4];
        assert!(matches!(
            Trajectory::from_slices("d", &t, &[("x", &short)]),
            Err(Error::LengthMismatch {
                found: 4,
                expected: 5,
                ..
            })
        ));
        let mut nan = vec![0.0; 5];
        nan[3] = f64::NAN;
        assert!(matches!(
            Trajectory::from_slices("d", &t, &[("x", &nan)]),
            Err(Error::NonFinite { row: 3, .. })
        ));
        let mut back = t.clone();
        back[2] = 0.0;
        assert!(matches!(
            Trajectory::from_slices("d", &back, &[("x", &[0.0; 5])]),
            Err(Error::TimeNotIncreasing { row: 2, .. })
        ));
        let mut dup = t.clone();
        dup[2] = dup[1];
        assert!(matches!(
            Trajectory::from_slices("d", &dup, &[("x", &[0.0; 5])]),
            Err(Error::DuplicateTime { row: 2, .. })
        ));
        assert!(matches!(
            Trajectory::from_slices("d", &t[..2], &[("x", &[0.0; 2])]),
            Err(Error::TooFewRows { found: 2, .. })
        ));
        assert!(matches!(
            Trajectory::from_slices("d", &t, &[("x", &[0.0; 5]), ("x", &[0.0; 5])]),
            Err(Error::DuplicateColumn { column: 2, .. })
        ));
        assert!(matches!(
            Trajectory::from_slices("d", &t, &[]),
            Err(Error::NoCoordinates { .. })
        ));
    }

    #[test]
    fn irregular_sampling_is_reported_not_rejected() {
        let t = vec![0.0, 0.01, 0.02, 0.05, 0.06, 0.07];
        let tr = Trajectory::from_slices("d", &t, &[("x", &[0.0; 6])]).unwrap();
        let s = tr.sampling();
        assert!((s.median_dt - 0.01).abs() < 1e-12);
        assert!((s.max_dt - 0.03).abs() < 1e-12);
        assert_eq!(s.irregular_steps, 1);
    }

    #[test]
    fn mismatched_sets_name_the_demo() {
        let t = ramp(4);
        let a = Trajectory::from_slices("a", &t, &[("x", &[0.0; 4])]).unwrap();
        let b = Trajectory::from_slices("b", &t, &[("y", &[0.0; 4])]).unwrap();
        assert!(check_same_coordinates(&[a.clone(), a.clone()]).is_ok());
        assert!(matches!(
            check_same_coordinates(&[a, b]),
            Err(Error::MismatchedCoordinates { demo: 1, .. })
        ));
        assert!(matches!(check_same_coordinates(&[]), Err(Error::NoDemos)));
    }
}
