//! Rig logs: a CSV file with a header row, one row per sample, uniformly sampled.
//!
//! The columns the identification reads (names chosen by [`Columns`]; the
//! defaults are those `driver-arm rig` writes):
//!
//! | column | unit | default name |
//! |---|---|---|
//! | time | s | `t` |
//! | the torque the rig's motor applies to the wheel (the excitation, spec §7) | N·m | `m_dist` |
//! | the wheel angle | rad | `theta` |
//! | the wheel's angular velocity | rad/s | `omega` |
//!
//! At least one of angle and velocity must be present. Every value must be a
//! finite number; time must increase by the same step on every row (within
//! [`STEP_TOLERANCE`] of the median step). Each error names the file, the row (its line in
//! the file) and the column.

use std::path::Path;

/// The relative deviation of a time step from the log's mean step that is still uniform.
pub const STEP_TOLERANCE: f64 = 1e-3;

/// Which columns hold what.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Columns {
    /// Time \[s\].
    pub time: String,
    /// The excitation torque [N·m].
    pub torque: String,
    /// The wheel angle \[rad\], if used.
    pub angle: Option<String>,
    /// The wheel's angular velocity [rad/s], if used.
    pub velocity: Option<String>,
}

impl Default for Columns {
    /// `t`, `m_dist`, `theta`, `omega`: the columns of `driver-arm rig`.
    fn default() -> Self {
        Columns { time: "t".into(), torque: "m_dist".into(), angle: Some("theta".into()), velocity: Some("omega".into()) }
    }
}

/// A uniformly sampled log.
#[derive(Clone, Debug, PartialEq)]
pub struct Log {
    /// Where it came from (for messages).
    pub source: String,
    /// The first time \[s\].
    pub t0: f64,
    /// The sampling step \[s\].
    pub dt: f64,
    /// The excitation torque [N·m].
    pub torque: Vec<f64>,
    /// The wheel angle \[rad\].
    pub angle: Option<Vec<f64>>,
    /// The angular velocity [rad/s].
    pub velocity: Option<Vec<f64>>,
}

impl Log {
    /// Samples.
    pub fn len(&self) -> usize {
        self.torque.len()
    }

    /// Whether it has no samples.
    pub fn is_empty(&self) -> bool {
        self.torque.is_empty()
    }

    /// The sampling frequency \[Hz\].
    pub fn fs(&self) -> f64 {
        1.0 / self.dt
    }

    /// The mean wheel angle \[deg\], if the log has the angle: the SWA the rig held.
    pub fn mean_angle_deg(&self) -> Option<f64> {
        self.angle.as_ref().map(|a| (a.iter().sum::<f64>() / a.len() as f64).to_degrees())
    }
}

/// What is wrong with a log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be read.
    #[error("cannot read `{source_name}`: {error}")]
    Io {
        /// The file.
        source_name: String,
        /// Why.
        error: std::io::Error,
    },
    /// A column the identification needs is not in the header.
    #[error("`{source_name}` has no column `{column}` ({what}); its columns are: {found}. Name the right one with --{option}")]
    MissingColumn {
        /// The file.
        source_name: String,
        /// The column asked for.
        column: String,
        /// What it should hold.
        what: &'static str,
        /// The option that names it.
        option: &'static str,
        /// The header's names.
        found: String,
    },
    /// The file has no header line at all.
    #[error(
        "`{0}` is empty: a log starts with a header line naming its columns (t,m_dist,m_driver,theta,omega as `driver-arm rig` writes)"
    )]
    Empty(String),
    /// The excitation torque is the same at every sample: nothing to identify from.
    #[error(
        "`{source_name}`: the excitation torque (column `{column}`) is {value} N·m at every sample, so there is no excitation to identify the arm from; is --torque the motor's excitation column?"
    )]
    NoExcitation {
        /// The file.
        source_name: String,
        /// The torque column.
        column: String,
        /// Its one value.
        value: f64,
    },
    /// Neither an angle nor a velocity column was asked for.
    #[error("`{0}`: the identification needs the wheel angle or its angular velocity; name at least one column")]
    NoResponse(String),
    /// A row is not numbers.
    #[error("`{source_name}` line {line}, column `{column}`: `{text}` is not a number")]
    BadNumber {
        /// The file.
        source_name: String,
        /// The line in the file (the header is line 1).
        line: u64,
        /// The column.
        column: String,
        /// What is there.
        text: String,
    },
    /// A value is NaN or infinite.
    #[error("`{source_name}` line {line}, column `{column}`: the value is {value}, not a finite number")]
    NonFinite {
        /// The file.
        source_name: String,
        /// The line.
        line: u64,
        /// The column.
        column: String,
        /// The value.
        value: f64,
    },
    /// A row has another number of fields than the header.
    #[error("`{source_name}` line {line}: {error}")]
    Csv {
        /// The file.
        source_name: String,
        /// The line.
        line: u64,
        /// The CSV reader's message.
        error: String,
    },
    /// Time does not increase.
    #[error("`{source_name}` line {line}: time goes from {previous} s to {t} s; it must increase on every row")]
    NotIncreasing {
        /// The file.
        source_name: String,
        /// The line.
        line: u64,
        /// The time on the row before.
        previous: f64,
        /// The time on this row.
        t: f64,
    },
    /// A time step differs from the others (a gap or jitter).
    #[error(
        "`{source_name}` line {line}: the time step is {step} s where the log's step is {dt} s; the identification needs \
         uniform sampling (a gap, a repeated or dropped sample?)"
    )]
    NonUniform {
        /// The file.
        source_name: String,
        /// The line.
        line: u64,
        /// This step.
        step: f64,
        /// The log's step.
        dt: f64,
    },
    /// Too few rows.
    #[error("`{source_name}` has {rows} samples; the identification needs at least {need} (one segment of the estimator)")]
    TooShort {
        /// The file.
        source_name: String,
        /// Its samples.
        rows: usize,
        /// The least.
        need: usize,
    },
}

/// Reads a log file.
pub fn read(path: &Path, columns: &Columns) -> Result<Log, LogError> {
    let source_name = path.display().to_string();
    let text = crate::output::read_input(path, crate::output::LOG_LIMIT)
        .map_err(|error| LogError::Io { source_name: source_name.clone(), error })?;
    parse(&source_name, &text, columns)
}

/// A cell or a name as an error shows it: at most 40 characters, `…` where
/// it is cut (a 40 MB cell is not echoed whole).
fn shown(text: &str) -> String {
    const MOST: usize = 40;
    if text.chars().count() <= MOST { text.to_owned() } else { text.chars().take(MOST).collect::<String>() + "…" }
}

/// Parses the text of a log named `source_name`.
pub fn parse(source_name: &str, text: &str, columns: &Columns) -> Result<Log, LogError> {
    if columns.angle.is_none() && columns.velocity.is_none() {
        return Err(LogError::NoResponse(source_name.into()));
    }
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| csv_error(source_name, &e))?.clone();
    if header.iter().all(str::is_empty) {
        return Err(LogError::Empty(source_name.into()));
    }
    let found = header.iter().map(shown).collect::<Vec<_>>().join(", ");
    let index = |name: &str, what: &'static str, option: &'static str| -> Result<usize, LogError> {
        header.iter().position(|h| h == name).ok_or_else(|| LogError::MissingColumn {
            source_name: source_name.into(),
            column: shown(name),
            what,
            option,
            found: found.clone(),
        })
    };
    let t_col = index(&columns.time, "time [s]", "time")?;
    let m_col = index(&columns.torque, "the excitation torque [N·m]", "torque")?;
    let a_col = columns.angle.as_deref().map(|n| index(n, "the wheel angle [rad]", "angle")).transpose()?;
    let w_col = columns.velocity.as_deref().map(|n| index(n, "the angular velocity [rad/s]", "velocity")).transpose()?;

    let (mut time, mut torque, mut angle, mut velocity) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for record in reader.records() {
        let record = record.map_err(|e| csv_error(source_name, &e))?;
        let line = record.position().map_or(0, |p| p.line());
        let value = |col: usize| -> Result<f64, LogError> {
            let text = record.get(col).unwrap_or("");
            let column = header.get(col).unwrap_or("").to_owned();
            let v: f64 = text.parse().map_err(|_| LogError::BadNumber {
                source_name: source_name.into(),
                line,
                column: shown(&column),
                text: shown(text),
            })?;
            if v.is_finite() { Ok(v) } else { Err(LogError::NonFinite { source_name: source_name.into(), line, column, value: v }) }
        };
        time.push((value(t_col)?, line));
        torque.push(value(m_col)?);
        if let Some(c) = a_col {
            angle.push(value(c)?);
        }
        if let Some(c) = w_col {
            velocity.push(value(c)?);
        }
    }
    if time.len() < 2 {
        return Err(LogError::TooShort { source_name: source_name.into(), rows: time.len(), need: 2 });
    }
    for w in time.windows(2) {
        if w[1].0 <= w[0].0 {
            return Err(LogError::NotIncreasing { source_name: source_name.into(), line: w[1].1, previous: w[0].0, t: w[1].0 });
        }
    }
    // The median step is the log's step (robust to the one gap being looked for).
    let mut steps: Vec<f64> = time.windows(2).map(|w| w[1].0 - w[0].0).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    for w in time.windows(2) {
        let step = w[1].0 - w[0].0;
        if (step - median).abs() > STEP_TOLERANCE * median {
            return Err(LogError::NonUniform { source_name: source_name.into(), line: w[1].1, step, dt: median });
        }
    }
    let n = time.len();
    let dt = (time[n - 1].0 - time[0].0) / (n - 1) as f64;
    if torque.iter().all(|&m| m == torque[0]) {
        return Err(LogError::NoExcitation { source_name: source_name.into(), column: shown(&columns.torque), value: torque[0] });
    }
    Ok(Log { source: source_name.into(), t0: time[0].0, dt, torque, angle: a_col.map(|_| angle), velocity: w_col.map(|_| velocity) })
}

fn csv_error(source_name: &str, e: &csv::Error) -> LogError {
    let line = e.position().map_or(0, |p| p.line());
    LogError::Csv { source_name: source_name.into(), line, error: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(rows: &[&str]) -> String {
        let mut s = "t,m_dist,m_driver,theta,omega\n".to_owned();
        for r in rows {
            s.push_str(r);
            s.push('\n');
        }
        s
    }

    #[test]
    fn reads_a_rig_log() {
        let text = log(&["0,0,0,0.1,0", "0.001,0.5,-0.1,0.1,0.01", "0.002,1,-0.2,0.11,0.02"]);
        let l = parse("a.csv", &text, &Columns::default()).unwrap();
        assert_eq!(l.len(), 3);
        assert!((l.dt - 0.001).abs() < 1e-15);
        assert_eq!(l.torque, vec![0.0, 0.5, 1.0]);
        assert_eq!(l.velocity.as_deref(), Some(&[0.0, 0.01, 0.02][..]));
        assert!((l.mean_angle_deg().unwrap() - (0.31f64 / 3.0).to_degrees()).abs() < 1e-12);
    }

    #[test]
    fn a_missing_column_names_the_columns_there_are() {
        let cols = Columns { torque: "m_motor".into(), ..Columns::default() };
        let e = parse("a.csv", &log(&["0,0,0,0,0", "0.001,0,0,0,0"]), &cols).unwrap_err().to_string();
        assert!(e.contains("no column `m_motor`") && e.contains("t, m_dist, m_driver, theta, omega") && e.contains("--torque"), "{e}");
    }

    #[test]
    fn bad_rows_are_named_by_their_line() {
        let e = parse("a.csv", &log(&["0,0,0,0,0", "0.001,NaN,0,0,0"]), &Columns::default()).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("`m_dist`") && e.contains("not a finite number"), "{e}");
        let e = parse("a.csv", &log(&["0,0,0,0,0", "0.001,x,0,0,0"]), &Columns::default()).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("`x` is not a number"), "{e}");
        let e = parse("a.csv", &log(&["0,0,0,0,0", "0.001,0,0,0"]), &Columns::default()).unwrap_err().to_string();
        assert!(e.contains("line 3"), "{e}");
    }

    #[test]
    fn time_must_be_uniform_and_increasing() {
        let e = parse("a.csv", &log(&["0,0,0,0,0", "0.001,0,0,0,0", "0.001,0,0,0,0"]), &Columns::default()).unwrap_err().to_string();
        assert!(e.contains("line 4") && e.contains("must increase"), "{e}");
        let e = parse("a.csv", &log(&["0,0,0,0,0", "0.001,0,0,0,0", "0.003,0,0,0,0", "0.004,0,0,0,0"]), &Columns::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 4") && e.contains("uniform sampling"), "{e}");
    }

    #[test]
    fn one_row_is_too_short_and_a_response_is_needed() {
        let e = parse("a.csv", &log(&["0,0,0,0,0"]), &Columns::default()).unwrap_err().to_string();
        assert!(e.contains("1 samples"), "{e}");
        let cols = Columns { angle: None, velocity: None, ..Columns::default() };
        assert!(matches!(parse("a.csv", &log(&["0,0,0,0,0"]), &cols), Err(LogError::NoResponse(_))));
        // The angle alone is enough.
        let cols = Columns { velocity: None, ..Columns::default() };
        assert!(parse("a.csv", &log(&["0,0,0,0,0", "0.001,1,0,0,0"]), &cols).unwrap().velocity.is_none());
        // A torque that never changes excites nothing.
        let e = parse("a.csv", &log(&["0,2,0,0,0", "0.001,2,0,0,0"]), &Columns::default()).unwrap_err();
        assert!(matches!(&e, LogError::NoExcitation { value, .. } if *value == 2.0), "{e}");
    }
}
