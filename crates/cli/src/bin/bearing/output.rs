//! Where result files go, without ever destroying something by accident.
//!
//! An output is named on the command line as `-` (standard output) or a path:
//! - `-`: written to standard output as it is produced.
//! - a regular file (or a new name): written to `FILE.tmp` beside it and renamed into place at
//!   the end, so a failed or interrupted run never leaves a partial file and never destroys an
//!   earlier result. An existing file keeps its permission mode; a read-only one is refused
//!   (nothing is written); a directory is refused.
//! - a symbolic link: written through to the file it points at (the link stays a link), by the
//!   rule above for that file.
//! - anything that is not a regular file (a character device such as `/dev/null` or
//!   `/dev/stdout` on a terminal, a FIFO, a socket), and the process's own descriptors
//!   `/dev/stdout`, `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N` whatever they point at:
//!   written directly, never replaced.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Stdout, Write};
use std::path::{Path, PathBuf};

use crate::error::{CliError, Result};

/// `FILE.csv` -> `FILE.csv.tmp`.
pub fn temp_path(target: &Path) -> PathBuf {
    let mut name = target.as_os_str().to_owned();
    name.push(".tmp");
    PathBuf::from(name)
}

/// How an output will be written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// Standard output.
    Stdout,
    /// Written in place, as it is produced (devices, FIFOs, the process's descriptors).
    Direct(PathBuf),
    /// Written to `<file>.tmp` and renamed onto `file` (the resolved file, after symbolic links)
    /// at the end; `mode` is the permission mode of the file it replaces, `existed` whether
    /// there is one.
    Replace {
        file: PathBuf,
        mode: Option<u32>,
        existed: bool,
    },
}

/// An output as named on the command line, with the name it was given (for messages).
#[derive(Debug, Clone)]
pub struct OutSpec {
    pub given: String,
    pub target: Target,
}

/// Is this one of the process's own descriptors (`/dev/stdout`, `/dev/fd/1`, ...)? Those are
/// written to in place whatever they point at: replacing the file behind the descriptor would
/// detach it from the shell's redirection.
fn is_descriptor_path(path: &Path) -> bool {
    let text = path.to_string_lossy();
    ["/dev/stdout", "/dev/stderr", "/dev/stdin"].contains(&text.as_ref())
        || text.starts_with("/dev/fd/")
        || text.starts_with("/proc/self/fd/")
        || text.starts_with("/proc/thread-self/fd/")
}

/// Follows symbolic links to the file they name (which need not exist yet), at most 40 levels.
fn resolve_links(path: &Path) -> Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let link = std::fs::read_link(&current)
                    .map_err(CliError::io("cannot read the symbolic link", &current))?;
                current = match current.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(current),
        }
    }
    Err(CliError::io("cannot follow the symbolic links of", path)(
        std::io::Error::other("too many levels of symbolic links"),
    ))
}

#[cfg(unix)]
fn mode_of(meta: &std::fs::Metadata) -> Option<u32> {
    use std::os::unix::fs::PermissionsExt;
    Some(meta.permissions().mode() & 0o7777)
}

#[cfg(not(unix))]
fn mode_of(_: &std::fs::Metadata) -> Option<u32> {
    None
}

impl OutSpec {
    /// Classifies an output name; refuses a directory and a read-only file before anything is
    /// computed or written.
    pub fn parse(given: &Path) -> Result<OutSpec> {
        let text = given.to_string_lossy().into_owned();
        if text == "-" {
            return Ok(OutSpec {
                given: text,
                target: Target::Stdout,
            });
        }
        if is_descriptor_path(given) {
            return Ok(OutSpec {
                given: text,
                target: Target::Direct(given.to_path_buf()),
            });
        }
        let file = resolve_links(given)?;
        if is_descriptor_path(&file) {
            return Ok(OutSpec {
                given: text,
                target: Target::Direct(given.to_path_buf()),
            });
        }
        let target = match std::fs::metadata(&file) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                // Fail now, not after the run, when the directory is missing.
                let dir = match file.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                if !dir.is_dir() {
                    return Err(CliError::io("cannot create", temp_path(&file))(
                        std::io::Error::new(
                            std::io::ErrorKind::NotFound,
                            format!("no directory {}", dir.display()),
                        ),
                    ));
                }
                Target::Replace {
                    file,
                    mode: None,
                    existed: false,
                }
            }
            Err(e) => return Err(CliError::io("cannot inspect", &file)(e)),
            Ok(meta) if meta.is_dir() => {
                return Err(CliError::io("cannot write the output file", given)(
                    std::io::Error::new(std::io::ErrorKind::IsADirectory, "it is a directory"),
                ))
            }
            Ok(meta) if !meta.is_file() => Target::Direct(given.to_path_buf()),
            Ok(meta) => {
                let mode = mode_of(&meta);
                // No write bit at all, or not writable by this user (the rename would replace
                // it all the same: only the directory's permissions count for that).
                let denied = meta.permissions().readonly()
                    || matches!(
                        OpenOptions::new().write(true).open(&file),
                        Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied
                    );
                if denied {
                    return Err(CliError::ReadOnly {
                        path: file,
                        mode: mode.unwrap_or(0),
                    });
                }
                Target::Replace {
                    file,
                    mode,
                    existed: true,
                }
            }
        };
        Ok(OutSpec {
            given: text,
            target,
        })
    }

    /// Is the output a file that will hold the whole result (and so subject to the size
    /// checks)?
    pub fn is_file(&self) -> bool {
        matches!(self.target, Target::Replace { .. })
    }

    /// Is there an earlier file that the output will replace?
    pub fn replaces_a_file(&self) -> bool {
        matches!(self.target, Target::Replace { existed: true, .. })
    }

    /// Standard output?
    pub fn is_stdout(&self) -> bool {
        self.target == Target::Stdout
    }

    /// The directory whose file system receives a file output.
    pub fn directory(&self) -> Option<PathBuf> {
        match &self.target {
            Target::Replace { file, .. } => Some(match file.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            }),
            _ => None,
        }
    }

    /// Whether the result is a Parquet file: a file (not standard output, a device or a FIFO)
    /// whose name ends in `.parquet`.
    pub fn is_parquet(&self) -> bool {
        self.is_file() && self.given.to_ascii_lowercase().ends_with(".parquet")
    }

    /// The name for messages: `standard output` or the path as given.
    pub fn describe(&self) -> String {
        match self.target {
            Target::Stdout => "standard output".to_owned(),
            _ => self.given.clone(),
        }
    }

    /// Opens the output for writing: creates `<file>.tmp` (truncating a stale one), or opens
    /// the device or FIFO, or takes standard output.
    pub fn open(&self) -> Result<Output> {
        let sink = match &self.target {
            Target::Stdout => Sink::Stdout(BufWriter::with_capacity(1 << 16, std::io::stdout())),
            Target::Direct(path) => {
                let file = OpenOptions::new()
                    .append(true)
                    .open(path)
                    .map_err(CliError::io("cannot open", path))?;
                Sink::Direct {
                    path: path.clone(),
                    writer: BufWriter::with_capacity(1 << 16, file),
                }
            }
            Target::Replace { file, mode, .. } => {
                let temp = temp_path(file);
                let f = File::create(&temp).map_err(CliError::io("cannot create", &temp))?;
                Sink::Replace {
                    file: file.clone(),
                    temp: Some(temp),
                    mode: *mode,
                    writer: Some(BufWriter::with_capacity(1 << 16, f)),
                }
            }
        };
        Ok(Output {
            sink,
            given: self.given.clone(),
        })
    }
}

enum Sink {
    Stdout(BufWriter<Stdout>),
    Direct {
        path: PathBuf,
        writer: BufWriter<File>,
    },
    Replace {
        file: PathBuf,
        /// `None` once committed (nothing left to clean up).
        temp: Option<PathBuf>,
        mode: Option<u32>,
        writer: Option<BufWriter<File>>,
    },
}

/// An open output; dropped without [`Output::commit`], a temporary file is removed.
pub struct Output {
    sink: Sink,
    given: String,
}

impl Output {
    /// Writes bytes; a closed pipe or FIFO reader is [`CliError::Closed`].
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        let result = match &mut self.sink {
            Sink::Stdout(w) => w.write_all(bytes),
            Sink::Direct { writer, .. } => writer.write_all(bytes),
            Sink::Replace { writer, .. } => writer
                .as_mut()
                .expect("the writer lives until commit or drop")
                .write_all(bytes),
        };
        result.map_err(|e| self.error(e))
    }

    fn error(&self, e: std::io::Error) -> CliError {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            return CliError::Closed;
        }
        match &self.sink {
            Sink::Stdout(_) => CliError::io("cannot write to", "standard output")(e),
            Sink::Direct { path, .. } => CliError::io("cannot write", path)(e),
            Sink::Replace { temp, file, .. } => {
                CliError::io("cannot write", temp.as_ref().unwrap_or(file))(e)
            }
        }
    }

    /// Flushes and, for a file, syncs the temporary file, gives it the mode of the file it
    /// replaces and renames it into place. Returns the path written (the resolved file) or the
    /// name given.
    pub fn commit(mut self) -> Result<String> {
        match &mut self.sink {
            Sink::Stdout(w) => {
                let r = w.flush();
                r.map_err(|e| self.error(e))?;
                Ok(self.given.clone())
            }
            Sink::Direct { writer, .. } => {
                let r = writer.flush();
                r.map_err(|e| self.error(e))?;
                Ok(self.given.clone())
            }
            Sink::Replace {
                file,
                temp,
                mode,
                writer,
            } => {
                let temp_name = temp.clone().expect("not committed yet");
                let w = writer
                    .take()
                    .expect("the writer lives until commit or drop");
                let f = w
                    .into_inner()
                    .map_err(|e| CliError::io("cannot write", &temp_name)(e.into_error()))?;
                f.sync_all()
                    .map_err(CliError::io("cannot write", &temp_name))?;
                drop(f);
                if let Some(mode) = *mode {
                    set_mode(&temp_name, mode)?;
                }
                std::fs::rename(&temp_name, &*file)
                    .map_err(CliError::io("cannot move the result into place at", &*file))?;
                *temp = None;
                if Path::new(&self.given) == file.as_path() {
                    Ok(self.given.clone())
                } else {
                    Ok(format!(
                        "{} (through the link to {})",
                        self.given,
                        file.display()
                    ))
                }
            }
        }
    }
}

#[cfg(unix)]
fn set_mode(path: &Path, mode: u32) -> Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode))
        .map_err(CliError::io("cannot set the permissions of", path))
}

#[cfg(not(unix))]
fn set_mode(_: &Path, _: u32) -> Result<()> {
    Ok(())
}

impl Drop for Output {
    fn drop(&mut self) {
        if let Sink::Replace { temp, writer, .. } = &mut self.sink {
            drop(writer.take());
            if let Some(t) = temp.take() {
                let _ = std::fs::remove_file(t);
            }
        }
    }
}

/// Prints text to standard output; a closed pipe is [`CliError::Closed`] (stop quietly).
pub fn print_stdout(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                CliError::Closed
            } else {
                CliError::io("cannot write to", "standard output")(e)
            }
        })
}

/// The free space for an unprivileged writer on the file system of `dir`, bytes.
#[cfg(unix)]
pub fn free_space(dir: &Path) -> Option<u64> {
    let s = rustix::fs::statvfs(dir).ok()?;
    Some(s.f_bavail.saturating_mul(s.f_frsize))
}

#[cfg(not(unix))]
pub fn free_space(_: &Path) -> Option<u64> {
    None
}
