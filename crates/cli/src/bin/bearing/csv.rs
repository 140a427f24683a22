//! Writing a result as CSV (or, for a `.parquet` file, as Parquet: [`crate::parquet_out`]) while
//! it is computed: the size is stated on stderr before anything is written (measured on the first
//! rows), an absurd size is refused unless asked for, and SIGINT or SIGTERM stop the run at the
//! next row.
//!
//! The first [`SAMPLE_ROWS`] rows are kept in memory; their longest line times the number of
//! rows (plus the header) is the estimate. The rows of a run that starts at rest are shorter at
//! first (zeros), so the longest one, not the mean, is the honest figure.

use crate::error::{CliError, Result};
use crate::interrupt::Interrupt;
use crate::output::{free_space, OutSpec, Output};
use crate::parquet_out::ParquetStream;

/// Rows measured before the size is stated.
pub const SAMPLE_ROWS: usize = 100;

/// Larger file outputs need `--allow-large-output`.
pub const LIMIT_BYTES: u64 = 1_000_000_000;

/// A size for people: `4.9 MB`, `812 kB`, `46 GB` (decimal units).
pub fn size_text(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else if b >= 1e3 {
        format!("{:.1} kB", b / 1e3)
    } else {
        format!("{bytes} B")
    }
}

/// Quotes a CSV field when it contains a comma, a quote or a line break.
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

/// A CSV result being written.
pub struct CsvStream {
    spec: OutSpec,
    allow_large: bool,
    rows_total: usize,
    columns: usize,
    /// The header and the first rows, until the size is known.
    pending: Vec<u8>,
    header_len: usize,
    sampled: usize,
    longest: usize,
    out: Option<Output>,
    line: Vec<u8>,
    rows: usize,
    quiet: bool,
    interrupt: Interrupt,
    /// The column names (time first), for a Parquet schema.
    names: Vec<String>,
    /// The Parquet writer, once open (a `.parquet` file).
    parquet: Option<ParquetStream>,
}

impl CsvStream {
    /// A stream of `rows_total` rows with the header `time,<names>`.
    pub fn new(
        spec: OutSpec,
        allow_large: bool,
        rows_total: usize,
        names: &[String],
        quiet: bool,
        interrupt: Interrupt,
    ) -> Self {
        let mut header = String::from("time");
        for n in names {
            header.push(',');
            header.push_str(&csv_field(n));
        }
        header.push('\n');
        Self {
            spec,
            allow_large,
            rows_total,
            columns: names.len() + 1,
            header_len: header.len(),
            pending: header.into_bytes(),
            sampled: 0,
            longest: 0,
            out: None,
            line: Vec::new(),
            rows: 0,
            quiet,
            interrupt,
            names: std::iter::once("time".to_owned())
                .chain(names.iter().cloned())
                .collect(),
            parquet: None,
        }
    }

    /// Whether the result goes to a Parquet file (by its extension).
    pub fn is_parquet(&self) -> bool {
        self.spec.is_parquet()
    }

    /// Appends one row of numbers (time first): formatted as CSV, or into the Parquet columns.
    /// Integer and Boolean outputs are whole f64 values either way.
    pub fn values(&mut self, values: &[f64]) -> Result<()> {
        if !self.is_parquet() {
            return self.row(|line| {
                for (i, x) in values.iter().enumerate() {
                    if i > 0 {
                        line.push(b',');
                    }
                    push_number(line, *x);
                }
            });
        }
        self.check_interrupt()?;
        if self.parquet.is_none() {
            self.decide()?;
        }
        self.rows += 1;
        self.parquet
            .as_mut()
            .expect("decide opened the Parquet writer")
            .row(values)
    }

    fn check_interrupt(&self) -> Result<()> {
        match self.interrupt.received() {
            Some(signal) => Err(CliError::Interrupted {
                signal,
                target: self.spec.describe(),
                file: self.spec.is_file(),
                earlier: self.spec.replaces_a_file(),
            }),
            None => Ok(()),
        }
    }

    /// The output.
    pub fn spec(&self) -> &OutSpec {
        &self.spec
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Appends one row, formatted by `fill` (without the line break). Stops with
    /// [`CliError::Interrupted`] once SIGINT or SIGTERM has arrived.
    pub fn row(&mut self, fill: impl FnOnce(&mut Vec<u8>)) -> Result<()> {
        debug_assert!(!self.is_parquet(), "a Parquet result takes values()");
        self.check_interrupt()?;
        self.line.clear();
        fill(&mut self.line);
        self.line.push(b'\n');
        self.rows += 1;
        match &mut self.out {
            Some(out) => out.write_all(&self.line)?,
            None => {
                self.pending.extend_from_slice(&self.line);
                self.sampled += 1;
                self.longest = self.longest.max(self.line.len());
                if self.sampled >= SAMPLE_ROWS.min(self.rows_total) {
                    self.decide()?;
                }
            }
        }
        Ok(())
    }

    /// The estimated size in bytes.
    fn estimate(&self) -> u64 {
        if self.is_parquet() {
            // 8 bytes a value, plus the footer and page headers.
            return 8 * (self.columns * self.rows_total) as u64 + 4096;
        }
        if self.sampled >= self.rows_total {
            return self.pending.len() as u64;
        }
        self.header_len as u64 + self.longest as u64 * self.rows_total as u64
    }

    /// States the size, applies the limits and opens the output.
    fn decide(&mut self) -> Result<()> {
        let estimate = self.estimate();
        let exact = self.sampled >= self.rows_total && !self.is_parquet();
        if !self.quiet {
            let how = if exact {
                String::new()
            } else if self.is_parquet() {
                " (Parquet, 8 bytes a value)".to_owned()
            } else {
                format!(
                    " (up to {} bytes per row in the first {})",
                    self.longest, self.sampled
                )
            };
            note!(
                "bearing: writing {} rows x {} columns to {}: {}{}{how}",
                self.rows_total,
                self.columns,
                self.spec.describe(),
                if exact { "" } else { "about " },
                size_text(estimate),
            );
        }
        if self.spec.is_file() && !self.allow_large {
            if estimate > LIMIT_BYTES {
                return Err(CliError::TooLarge {
                    target: self.spec.describe(),
                    estimate: size_text(estimate),
                    reason: format!("more than {}", size_text(LIMIT_BYTES)),
                });
            }
            if let Some(dir) = self.spec.directory() {
                if let Some(free) = free_space(&dir) {
                    if estimate > free {
                        return Err(CliError::TooLarge {
                            target: self.spec.describe(),
                            estimate: size_text(estimate),
                            reason: format!(
                                "only {} free on the file system of {}",
                                size_text(free),
                                dir.display()
                            ),
                        });
                    }
                }
            }
        }
        let mut out = self.spec.open()?;
        if self.is_parquet() {
            self.parquet = Some(ParquetStream::new(out, &self.names, self.spec.describe())?);
            return Ok(());
        }
        out.write_all(&self.pending)?;
        self.pending = Vec::new();
        self.out = Some(out);
        Ok(())
    }

    /// Ends a run that failed: a stream (standard output, a device, a FIFO) gets the rows
    /// not written yet (those held back to measure the size) and is flushed, and the number of
    /// rows on it is returned; a file output is not written (`None`: its temporary file is
    /// removed, an earlier file stays as it was).
    pub fn abandon(mut self) -> Result<Option<usize>> {
        if self.spec.is_file() {
            return Ok(None);
        }
        let out = match self.out.take() {
            Some(out) => out,
            None => {
                let mut out = self.spec.open()?;
                out.write_all(&self.pending)?;
                out
            }
        };
        out.commit()?;
        Ok(Some(self.rows))
    }

    /// Writes what is left and moves the file into place; returns the name written.
    pub fn finish(mut self) -> Result<String> {
        if self.is_parquet() {
            if self.parquet.is_none() {
                self.decide()?;
            }
            let p = self
                .parquet
                .take()
                .expect("decide opened the Parquet writer");
            return p.finish()?.commit();
        }
        if self.out.is_none() {
            self.rows_total = self.sampled;
            self.decide()?;
        }
        self.out.take().expect("decide opened the output").commit()
    }
}

/// Writes a number as the CSV does: `{}` for Reals (the shortest text that reads back to the
/// same f64), integers for Integer and Boolean columns (their f64 values are whole numbers and
/// `{}` prints them without a fraction).
pub fn push_number(line: &mut Vec<u8>, x: f64) {
    use std::io::Write;
    let _ = write!(line, "{x}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_like_people_write_them() {
        assert_eq!(size_text(999), "999 B");
        assert_eq!(size_text(4_900_000), "4.9 MB");
        assert_eq!(size_text(46_000_000_000), "46.0 GB");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("ball[1].Q"), "ball[1].Q");
    }
}
