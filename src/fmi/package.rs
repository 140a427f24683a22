//! Packaging: the `.fmu` archive.
//!
//! An FMU is a zip file with `modelDescription.xml` at its root, the shared library under
//! `binaries/<platform>/<modelIdentifier>.<ext>` and, optionally, `documentation/index.html`.
//! [`package_fmu`] writes `<out_dir>/DeepGrooveBallBearing.fmu` from a built cdylib; the archive
//! is first written to a temporary file in `out_dir` and renamed into place only when complete,
//! so a failed run never leaves a half-written `.fmu` and never destroys the previous one.
//!
//! The entries carry a fixed time stamp (1980-01-01, the zip epoch), so packaging the same
//! library twice gives byte-identical archives.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use thiserror::Error;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use super::{documentation, model_description, MODEL_IDENTIFIER};

/// The platform directory under `binaries/` (FMI 2.0 platform name for 64-bit Linux).
pub const PLATFORM: &str = "linux64";

/// The file name cargo gives this crate's cdylib on Linux.
pub const CDYLIB_FILE_NAME: &str = "libbearing_fmu.so";

/// The archive entry of `modelDescription.xml`.
pub const MODEL_DESCRIPTION_ENTRY: &str = "modelDescription.xml";

/// The archive entry of the documentation.
pub const DOCUMENTATION_ENTRY: &str = "documentation/index.html";

/// `DeepGrooveBallBearing.fmu`: the FMU's file name (the `modelIdentifier` plus `.fmu`).
pub fn fmu_file_name() -> String {
    format!("{MODEL_IDENTIFIER}.fmu")
}

/// `binaries/linux64/DeepGrooveBallBearing.so`: the archive entry of the shared library, whose
/// name the standard requires to be the `modelIdentifier`.
pub fn binary_entry() -> String {
    format!("binaries/{PLATFORM}/{MODEL_IDENTIFIER}.so")
}

/// What can go wrong while packaging.
#[derive(Debug, Error)]
pub enum PackageError {
    /// No cdylib where cargo puts it.
    #[error(
        "{CDYLIB_FILE_NAME} not found in {}; build it first (`cargo build --release --lib`) \
         (looked at: {})",
        profile_dir.display(),
        searched.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    CdylibNotFound {
        /// The profile directory that was searched.
        profile_dir: PathBuf,
        /// Every path that was tried.
        searched: Vec<PathBuf>,
    },
    /// A file could not be read, written, renamed or inspected.
    #[error("{action} {}: {source}", path.display())]
    Io {
        /// What was being done ("reading", "creating", ...).
        action: &'static str,
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The zip writer failed.
    #[error("writing the zip archive {}: {source}", path.display())]
    Zip {
        /// The temporary archive being written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: zip::result::ZipError,
    },
}

fn io_err(action: &'static str, path: &Path) -> impl FnOnce(io::Error) -> PackageError {
    let path = path.to_owned();
    move |source| PackageError::Io {
        action,
        path,
        source,
    }
}

/// Locates the cdylib in a cargo profile directory (e.g. `target/release`): the copy cargo
/// places in the profile directory itself, or the one in `deps/` (where `cargo test` leaves it);
/// if both exist, the more recently modified.
pub fn find_cdylib(profile_dir: &Path) -> Result<PathBuf, PackageError> {
    let searched = vec![
        profile_dir.join(CDYLIB_FILE_NAME),
        profile_dir.join("deps").join(CDYLIB_FILE_NAME),
    ];
    let mut best: Option<(SystemTime, &PathBuf)> = None;
    for path in &searched {
        let Ok(meta) = fs::metadata(path) else {
            continue;
        };
        if !meta.is_file() {
            continue;
        }
        let modified = meta.modified().unwrap_or(UNIX_EPOCH);
        if best.is_none_or(|(t, _)| modified > t) {
            best = Some((modified, path));
        }
    }
    match best {
        Some((_, path)) => Ok(path.clone()),
        None => Err(PackageError::CdylibNotFound {
            profile_dir: profile_dir.to_owned(),
            searched,
        }),
    }
}

/// Writes `<out_dir>/DeepGrooveBallBearing.fmu` with `modelDescription.xml`, the cdylib as
/// `binaries/linux64/DeepGrooveBallBearing.so` and `documentation/index.html`, and returns its
/// path. `out_dir` is created if missing. On error the previous `.fmu`, if any, is untouched and
/// no temporary file is left behind.
pub fn package_fmu(cdylib: &Path, out_dir: &Path) -> Result<PathBuf, PackageError> {
    let library = fs::read(cdylib).map_err(io_err("reading the cdylib", cdylib))?;
    fs::create_dir_all(out_dir).map_err(io_err("creating the output directory", out_dir))?;
    let target = out_dir.join(fmu_file_name());

    let (file, temp) = create_temp_file(out_dir)?;
    let mut guard = RemoveOnDrop(Some(temp.clone()));
    write_archive(file, &temp, &library)?;
    fs::rename(&temp, &target).map_err(io_err("moving the archive into place at", &target))?;
    guard.0 = None;
    Ok(target)
}

/// Deletes a file when dropped, unless disarmed (set to `None`).
struct RemoveOnDrop(Option<PathBuf>);

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        if let Some(path) = self.0.take() {
            let _ = fs::remove_file(path);
        }
    }
}

/// A new, uniquely named file in `dir` (same directory as the target, so the final rename is
/// atomic on one file system).
fn create_temp_file(dir: &Path) -> Result<(File, PathBuf), PackageError> {
    let stamp = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let mut last_error = None;
    for attempt in 0..100u32 {
        let path = dir.join(format!(
            ".{}.{}-{stamp}-{attempt}.tmp",
            fmu_file_name(),
            std::process::id()
        ));
        match OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(f) => return Ok((f, path)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last_error = Some(e),
            Err(e) => return Err(io_err("creating a temporary file", &path)(e)),
        }
    }
    Err(io_err("creating a temporary file in", dir)(
        last_error.unwrap_or_else(|| io::Error::other("no free name")),
    ))
}

fn write_archive(file: File, path: &Path, library: &[u8]) -> Result<(), PackageError> {
    let zip_err = |source| PackageError::Zip {
        path: path.to_owned(),
        source,
    };
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default());
    let mut zip = ZipWriter::new(file);
    let xml = model_description::model_description_xml();
    let html = documentation::index_html();
    let binary = binary_entry();
    let entries: [(&str, &[u8], u32); 3] = [
        (MODEL_DESCRIPTION_ENTRY, xml.as_bytes(), 0o644),
        (&binary, library, 0o755),
        (DOCUMENTATION_ENTRY, html.as_bytes(), 0o644),
    ];
    for (name, bytes, mode) in entries {
        zip.start_file(name, options.unix_permissions(mode))
            .map_err(zip_err)?;
        zip.write_all(bytes)
            .map_err(io_err("writing the zip archive", path))?;
    }
    let file = zip.finish().map_err(zip_err)?;
    file.sync_all()
        .map_err(io_err("flushing the zip archive", path))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    /// A fresh directory under the system temp dir, removed when dropped.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(tag: &str) -> Self {
            let stamp = SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .unwrap()
                .as_nanos();
            let p = std::env::temp_dir().join(format!(
                "bearing-fmu-package-{tag}-{}-{stamp}",
                std::process::id()
            ));
            fs::create_dir_all(&p).unwrap();
            TempDir(p)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn entries(fmu: &Path) -> Vec<(String, Vec<u8>)> {
        let mut archive = zip::ZipArchive::new(File::open(fmu).unwrap()).unwrap();
        (0..archive.len())
            .map(|i| {
                let mut f = archive.by_index(i).unwrap();
                let name = f.name().unwrap().into_owned();
                assert_eq!(f.compression(), CompressionMethod::Deflated, "{name}");
                let mut bytes = Vec::new();
                f.read_to_end(&mut bytes).unwrap();
                (name, bytes)
            })
            .collect()
    }

    #[test]
    fn packages_the_three_entries_with_their_contents() {
        let dir = TempDir::new("entries");
        let lib = dir.0.join("libdummy.so");
        let payload: Vec<u8> = (0..5000u32).map(|i| (i * 7 % 251) as u8).collect();
        fs::write(&lib, &payload).unwrap();
        let out = dir.0.join("fmu-out");
        let fmu = package_fmu(&lib, &out).unwrap();
        assert_eq!(fmu, out.join("DeepGrooveBallBearing.fmu"));

        let e = entries(&fmu);
        let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                "binaries/linux64/DeepGrooveBallBearing.so",
                "documentation/index.html"
            ]
        );
        assert_eq!(
            e[0].1,
            model_description::model_description_xml().into_bytes()
        );
        assert_eq!(e[1].1, payload);
        assert_eq!(e[2].1, documentation::index_html().into_bytes());

        // Nothing but the .fmu is left in the output directory.
        let left: Vec<_> = fs::read_dir(&out)
            .unwrap()
            .map(|d| d.unwrap().file_name())
            .collect();
        assert_eq!(left, ["DeepGrooveBallBearing.fmu"]);
    }

    #[test]
    fn packaging_is_reproducible_and_replaces_the_old_fmu() {
        let dir = TempDir::new("repro");
        let lib = dir.0.join("lib.so");
        fs::write(&lib, b"first").unwrap();
        let fmu = package_fmu(&lib, &dir.0).unwrap();
        let first = fs::read(&fmu).unwrap();
        assert_eq!(package_fmu(&lib, &dir.0).unwrap(), fmu);
        assert_eq!(fs::read(&fmu).unwrap(), first, "same input, same bytes");
        fs::write(&lib, b"second").unwrap();
        package_fmu(&lib, &dir.0).unwrap();
        assert_eq!(entries(&fmu)[1].1, b"second");
    }

    #[test]
    fn a_failure_keeps_the_previous_fmu_and_leaves_no_temporary_file() {
        let dir = TempDir::new("failure");
        let lib = dir.0.join("lib.so");
        fs::write(&lib, b"good").unwrap();
        let fmu = package_fmu(&lib, &dir.0).unwrap();
        let before = fs::read(&fmu).unwrap();

        let err = package_fmu(&dir.0.join("missing.so"), &dir.0).unwrap_err();
        assert!(
            matches!(
                err,
                PackageError::Io {
                    action: "reading the cdylib",
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("missing.so"), "{err}");

        // The target name is taken by a non-empty directory: the rename fails after the archive
        // was written, and the temporary file must go.
        let blocked = dir.0.join("blocked");
        fs::create_dir_all(blocked.join(fmu_file_name()).join("x")).unwrap();
        let err = package_fmu(&lib, &blocked).unwrap_err();
        assert!(err.to_string().contains("moving the archive"), "{err}");
        let left: Vec<_> = fs::read_dir(&blocked)
            .unwrap()
            .map(|d| d.unwrap().file_name())
            .collect();
        assert_eq!(left, [fmu_file_name().as_str()]);

        assert_eq!(fs::read(&fmu).unwrap(), before);
        let stray: Vec<_> = fs::read_dir(&dir.0)
            .unwrap()
            .map(|d| d.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(stray.is_empty(), "{stray:?}");
    }

    #[test]
    fn find_cdylib_prefers_the_newest_and_reports_where_it_looked() {
        let dir = TempDir::new("find");
        let err = find_cdylib(&dir.0).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("libbearing_fmu.so not found"), "{msg}");
        assert!(msg.contains("deps"), "{msg}");

        fs::create_dir_all(dir.0.join("deps")).unwrap();
        let in_deps = dir.0.join("deps").join(CDYLIB_FILE_NAME);
        fs::write(&in_deps, b"deps").unwrap();
        assert_eq!(find_cdylib(&dir.0).unwrap(), in_deps);

        let top = dir.0.join(CDYLIB_FILE_NAME);
        fs::write(&top, b"top").unwrap();
        let later = SystemTime::now() + std::time::Duration::from_secs(10);
        File::options()
            .write(true)
            .open(&top)
            .unwrap()
            .set_modified(later)
            .unwrap();
        assert_eq!(find_cdylib(&dir.0).unwrap(), top);

        // A directory with the library's name is not a library.
        let odd = TempDir::new("find-dir");
        fs::create_dir_all(odd.0.join(CDYLIB_FILE_NAME)).unwrap();
        assert!(find_cdylib(&odd.0).is_err());
    }
}
