//! Result files that appear only when complete: written to `FILE.tmp` beside the target and
//! renamed into place at the end, so a failed or interrupted run never leaves a partial file and
//! never destroys an earlier result.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::{CliError, Result};

/// A file being written; dropped without [`AtomicFile::commit`], the temporary file is removed.
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

/// `FILE.csv` -> `FILE.csv.tmp`.
pub fn temp_path(target: &Path) -> PathBuf {
    let mut name = target.as_os_str().to_owned();
    name.push(".tmp");
    PathBuf::from(name)
}

impl AtomicFile {
    /// Creates `<target>.tmp` (truncating a stale one).
    pub fn create(target: &Path) -> Result<Self> {
        if target.is_dir() {
            return Err(CliError::io("cannot write the output file", target)(
                std::io::Error::new(std::io::ErrorKind::IsADirectory, "it is a directory"),
            ));
        }
        let temp = temp_path(target);
        let file = File::create(&temp).map_err(CliError::io("cannot create", &temp))?;
        Ok(Self {
            target: target.to_owned(),
            temp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The writer (for the `write!` calls of a CSV writer).
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer
            .as_mut()
            .expect("the writer lives until commit or drop")
    }

    /// Wraps an I/O error of writing the temporary file.
    pub fn write_error(&self, e: std::io::Error) -> CliError {
        CliError::io("cannot write", &self.temp)(e)
    }

    /// Flushes, syncs and renames the temporary file onto the target.
    pub fn commit(mut self) -> Result<PathBuf> {
        let writer = self
            .writer
            .take()
            .expect("the writer lives until commit or drop");
        let file = writer
            .into_inner()
            .map_err(|e| CliError::io("cannot write", &self.temp)(e.into_error()))?;
        file.sync_all()
            .map_err(CliError::io("cannot write", &self.temp))?;
        drop(file);
        std::fs::rename(&self.temp, &self.target).map_err(CliError::io(
            "cannot move the result into place at",
            &self.target,
        ))?;
        // Nothing left to clean up.
        self.temp = PathBuf::new();
        Ok(self.target.clone())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        drop(self.writer.take());
        if !self.temp.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Writes a whole file through a temporary file with `fill`.
pub fn write_atomically(
    target: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<PathBuf> {
    let mut file = AtomicFile::create(target)?;
    fill(file.writer()).map_err(|e| file.write_error(e))?;
    file.commit()
}
