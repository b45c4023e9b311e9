//! A forgiving reader of the scenarios' per-tick CSV logs (`log.csv`, format in
//! `mrqp_scenario::report::CsvLog`): one header line, one line per tick, numbers in Rust's round-trip form
//! (`NaN`, `inf` included), one text column (`status`).
//!
//! A replay must show what a run logged even when the run stopped early or the file is damaged, so nothing
//! here is fatal once the header is read: a last line without its line ending (a run killed while writing)
//! is dropped, a line with the wrong number of cells or an unreadable number is skipped, and each of these
//! is reported in [`Log::warnings`].

use std::collections::HashMap;

/// The columns of a log, read.
#[derive(Clone, Debug, Default)]
pub(crate) struct Log {
    /// Column names, in file order.
    pub header: Vec<String>,
    /// Numeric columns (NaN where a cell is not a number, e.g. the text column), column-major.
    pub columns: Vec<Vec<f64>>,
    /// The `status` column as text, if the log has one.
    pub status: Vec<String>,
    /// What was dropped or skipped, in words.
    pub warnings: Vec<String>,
    index: HashMap<String, usize>,
}

/// The text column of the scenario logs.
const STATUS: &str = "status";

/// Splits one CSV line into cells (quotes as the writer makes them: `"` around, `""` inside).
fn split(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', false) if cell.is_empty() => quoted = true,
            ('"', true) => {
                if chars.peek() == Some(&'"') {
                    cell.push('"');
                    chars.next();
                } else {
                    quoted = false;
                }
            }
            (',', false) => cells.push(std::mem::take(&mut cell)),
            (c, _) => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

fn number(cell: &str) -> Option<f64> {
    match cell {
        "NaN" | "nan" => Some(f64::NAN),
        "inf" | "+inf" => Some(f64::INFINITY),
        "-inf" => Some(f64::NEG_INFINITY),
        c => c.trim().parse().ok(),
    }
}

impl Log {
    /// Reads a log from its text. `None` when there is not even a header line; `name` labels the
    /// warnings.
    pub fn parse(text: &str, name: &str) -> Option<Log> {
        let mut lines = text.split('\n');
        let header_line = lines.next().filter(|h| !h.trim().is_empty())?;
        let header: Vec<String> = split(header_line.trim_end_matches('\r'))
            .into_iter()
            .map(|h| h.trim().to_string())
            .collect();
        let status_col = header.iter().position(|h| h == STATUS);
        let mut log = Log {
            columns: vec![Vec::new(); header.len()],
            index: header.iter().enumerate().map(|(i, h)| (h.clone(), i)).collect(),
            header,
            ..Log::default()
        };
        // Every complete line ends with '\n'; what follows the last one is a partial line.
        let complete = text.ends_with('\n');
        let body: Vec<&str> = lines.collect();
        let n = body.len();
        let (mut skipped, mut first_bad): (usize, Option<String>) = (0, None);
        for (k, line) in body.iter().enumerate() {
            let line = line.trim_end_matches('\r');
            let last = k + 1 == n;
            if last && line.is_empty() {
                break;
            }
            if last && !complete {
                log.warnings.push(format!(
                    "{name}: its last line (line {}) is incomplete (the run was stopped while writing?); it \
                     is left out",
                    k + 2
                ));
                break;
            }
            let cells = split(line);
            let bad = if cells.len() != log.header.len() {
                Some(format!(
                    "line {} has {} cells, the header {}",
                    k + 2,
                    cells.len(),
                    log.header.len()
                ))
            } else {
                let values: Vec<Option<f64>> = cells
                    .iter()
                    .enumerate()
                    .map(|(i, c)| {
                        if Some(i) == status_col {
                            Some(f64::NAN)
                        } else {
                            number(c)
                        }
                    })
                    .collect();
                match values.iter().position(Option::is_none) {
                    Some(i) => Some(format!(
                        "line {}: column {} is not a number ({:?})",
                        k + 2,
                        log.header[i],
                        cells[i].chars().take(24).collect::<String>()
                    )),
                    None => {
                        for (col, v) in log.columns.iter_mut().zip(values) {
                            col.push(v.unwrap_or(f64::NAN));
                        }
                        if let Some(s) = status_col {
                            log.status.push(cells[s].clone());
                        }
                        None
                    }
                }
            };
            if let Some(b) = bad {
                skipped += 1;
                first_bad.get_or_insert(b);
            }
        }
        if let Some(b) = first_bad {
            log.warnings
                .push(format!("{name}: {skipped} damaged line(s) skipped (first: {b})"));
        }
        Some(log)
    }

    /// Number of rows read.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index.get(name).map(|&i| self.columns[i].as_slice())
    }

    /// The columns `{prefix}0 .. {prefix}{n-1}`, if all are present.
    pub fn columns_numbered(&self, prefix: &str, n: usize) -> Option<Vec<&[f64]>> {
        (0..n).map(|i| self.column(&format!("{prefix}{i}"))).collect()
    }

    /// The columns named `names`, in that order, if all are present.
    pub fn columns_named(&self, names: &[String]) -> Option<Vec<&[f64]>> {
        names.iter().map(|n| self.column(n)).collect()
    }

    /// The columns `{prefix}_{suffix}` for each suffix, if all are present.
    pub fn columns_suffixed(&self, prefix: &str, suffixes: &[&str]) -> Option<Vec<&[f64]>> {
        suffixes
            .iter()
            .map(|s| self.column(&format!("{prefix}_{s}")))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_numbers_nan_inf_and_the_status_text() {
        let log = Log::parse(
            "time_s,status,x\n0,Solved,1.5\n0.005,\"Max, Iter\",NaN\n0.01,Solved,-inf\n",
            "log",
        )
        .unwrap();
        assert_eq!(log.rows(), 3);
        assert_eq!(log.column("time_s").unwrap(), &[0.0, 0.005, 0.01]);
        let x = log.column("x").unwrap();
        assert_eq!(x[0], 1.5);
        assert!(x[1].is_nan());
        assert_eq!(x[2], f64::NEG_INFINITY);
        assert_eq!(log.status, ["Solved", "Max, Iter", "Solved"]);
        assert!(log.warnings.is_empty());
    }

    #[test]
    fn a_partial_last_line_is_dropped_and_said() {
        let log = Log::parse("time_s,x\n0,1\n0.005,2\n0.01,3.1", "log.csv").unwrap();
        assert_eq!(log.rows(), 2);
        assert_eq!(log.warnings.len(), 1);
        assert!(log.warnings[0].contains("incomplete"), "{:?}", log.warnings);
    }

    #[test]
    fn damaged_lines_are_skipped_and_counted() {
        let log = Log::parse("t,x\n0,1\n0.1,zz\n0.2\n0.3,4\n", "log.csv").unwrap();
        assert_eq!(log.column("x").unwrap(), &[1.0, 4.0]);
        assert_eq!(log.warnings.len(), 1);
        assert!(
            log.warnings[0].contains("2 damaged line(s)"),
            "{:?}",
            log.warnings
        );
        assert!(log.warnings[0].contains("line 3"), "{:?}", log.warnings);
    }

    #[test]
    fn no_header_is_none_and_a_header_alone_is_an_empty_log() {
        assert!(Log::parse("", "log").is_none());
        assert!(Log::parse("\n", "log").is_none());
        let log = Log::parse("t,x\n", "log").unwrap();
        assert_eq!(log.rows(), 0);
        assert!(log.warnings.is_empty());
        assert!(log.columns_numbered("q", 2).is_none());
    }
}
