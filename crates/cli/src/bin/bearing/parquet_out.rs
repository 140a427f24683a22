//! The result as Parquet: one REQUIRED DOUBLE column per output (time first), row groups of
//! [`ROW_GROUP`] rows, uncompressed, PLAIN-encoded without dictionaries (the samples of a
//! vibration signal hardly repeat). No text formatting: the rows go from the simulation to the
//! file as the f64 they are, so a long run at a high output rate is not bound by printing numbers
//! as CSV is. Readers: pyarrow (`pandas.read_parquet`), polars, Dask, DuckDB.

use std::io::Write;
use std::sync::Arc;

use parquet::basic::{Encoding, Repetition, Type as PhysicalType};
use parquet::data_type::DoubleType;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::error::{CliError, Result};
use crate::output::Output;

/// Rows per row group: 65536 rows of 45 columns buffer 24 MB.
pub const ROW_GROUP: usize = 65_536;

/// The CLI's output as the `Write` the Parquet writer needs (its errors carried as text).
struct OutputWrite(Output);

impl Write for OutputWrite {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0
            .write_all(buf)
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A Parquet result being written.
pub struct ParquetStream {
    writer: SerializedFileWriter<OutputWrite>,
    /// The rows of the current row group, column by column.
    columns: Vec<Vec<f64>>,
    target: String,
}

impl ParquetStream {
    /// Opens the stream on `out` with the columns `names` (time first).
    pub fn new(out: Output, names: &[String], target: String) -> Result<Self> {
        let fields = names
            .iter()
            .map(|n| {
                Type::primitive_type_builder(n, PhysicalType::DOUBLE)
                    .with_repetition(Repetition::REQUIRED)
                    .build()
                    .map(Arc::new)
            })
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| failed(&target, e))?;
        let schema = Type::group_type_builder("bearing_fmu_result")
            .with_fields(fields)
            .build()
            .map_err(|e| failed(&target, e))?;
        let props = WriterProperties::builder()
            .set_writer_version(WriterVersion::PARQUET_1_0)
            .set_dictionary_enabled(false)
            .set_encoding(Encoding::PLAIN)
            // Column statistics cost more than the encoding here; readers do not need them.
            .set_statistics_enabled(EnabledStatistics::None)
            .set_created_by(format!("bearing-fmu {}", env!("CARGO_PKG_VERSION")))
            .build();
        let writer = SerializedFileWriter::new(OutputWrite(out), Arc::new(schema), Arc::new(props))
            .map_err(|e| failed(&target, e))?;
        Ok(Self {
            writer,
            columns: vec![Vec::with_capacity(ROW_GROUP); names.len()],
            target,
        })
    }

    /// Appends one row (one value per column).
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        debug_assert_eq!(values.len(), self.columns.len());
        for (c, v) in self.columns.iter_mut().zip(values) {
            c.push(*v);
        }
        if self.columns[0].len() >= ROW_GROUP {
            self.flush_group()?;
        }
        Ok(())
    }

    fn flush_group(&mut self) -> Result<()> {
        if self.columns.first().is_none_or(Vec::is_empty) {
            return Ok(());
        }
        let target = self.target.clone();
        let mut group = self
            .writer
            .next_row_group()
            .map_err(|e| failed(&target, e))?;
        for values in &mut self.columns {
            let mut col = group
                .next_column()
                .map_err(|e| failed(&target, e))?
                .expect("one column writer per schema column");
            col.typed::<DoubleType>()
                .write_batch(values, None, None)
                .map_err(|e| failed(&target, e))?;
            col.close().map_err(|e| failed(&target, e))?;
            values.clear();
        }
        group.close().map_err(|e| failed(&target, e))?;
        Ok(())
    }

    /// Writes the last row group and the footer; returns the output to commit.
    pub fn finish(mut self) -> Result<Output> {
        self.flush_group()?;
        let target = self.target.clone();
        let inner = self.writer.into_inner().map_err(|e| failed(&target, e))?;
        Ok(inner.0)
    }
}

fn failed(target: &str, e: impl std::fmt::Display) -> CliError {
    CliError::Parquet {
        target: target.to_owned(),
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::OutSpec;
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;

    /// What is written reads back with the parquet crate's own reader: the schema, the row
    /// count over several row groups, and every value bit for bit.
    #[test]
    fn a_written_file_reads_back_exactly() {
        let dir = std::env::temp_dir().join(format!("bearing-parquet-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("r.parquet");
        let spec = OutSpec::parse(&path).unwrap();
        let names = vec![
            "time".to_owned(),
            "housing.ax".to_owned(),
            "ball[1].Q".to_owned(),
        ];
        let mut p = ParquetStream::new(spec.open().unwrap(), &names, spec.describe()).unwrap();
        let n = ROW_GROUP + 123;
        let value = |i: usize, c: usize| (i as f64).sin() * 10f64.powi(c as i32 - 5) + c as f64;
        for i in 0..n {
            p.row(&[i as f64 * 1e-4, value(i, 1), value(i, 2)]).unwrap();
        }
        p.finish().unwrap().commit().unwrap();
        let reader = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
        let meta = reader.metadata();
        assert_eq!(meta.file_metadata().num_rows() as usize, n);
        assert_eq!(meta.num_row_groups(), 2);
        let schema = meta.file_metadata().schema_descr();
        let cols: Vec<String> = (0..3).map(|i| schema.column(i).name().to_owned()).collect();
        assert_eq!(cols, names);
        for (i, row) in reader.get_row_iter(None).unwrap().enumerate() {
            let row = row.unwrap();
            assert_eq!(row.get_double(0).unwrap(), i as f64 * 1e-4);
            assert_eq!(row.get_double(1).unwrap().to_bits(), value(i, 1).to_bits());
            assert_eq!(row.get_double(2).unwrap().to_bits(), value(i, 2).to_bits());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
