//! Output files. A regular file is written atomically: to a temporary file
//! beside it, then renamed over it, so a reader never sees half a file. A
//! symlink is written through: its target is replaced the same way. A device
//! or a FIFO is written directly (a rename would replace it with a file).
//! Every write error, ENOSPC included, is reported.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// An output being written; [`Output::commit`] makes it visible.
pub struct Output {
    target: PathBuf,
    temporary: Option<PathBuf>,
    file: BufWriter<File>,
}

impl Output {
    /// Starts writing `path`.
    ///
    /// # Errors
    /// The folder cannot be written, or the device or FIFO cannot be opened.
    pub fn create(path: &Path) -> std::io::Result<Output> {
        let special = std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir());
        if special {
            let file = OpenOptions::new().write(true).open(path)?;
            return Ok(Output {
                target: path.to_path_buf(),
                temporary: None,
                file: BufWriter::new(file),
            });
        }
        // A symlink (possibly dangling) is followed to the file it names.
        let target = match std::fs::read_link(path) {
            Ok(link) => match path.parent() {
                Some(dir) if link.is_relative() => dir.join(link),
                _ => link,
            },
            Err(_) => path.to_path_buf(),
        };
        let dir = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temporary = dir.join(format!(".{name}.{}.tmp", std::process::id()));
        let file = File::create(&temporary)?;
        Ok(Output {
            target,
            temporary: Some(temporary),
            file: BufWriter::new(file),
        })
    }

    /// Where to write.
    pub fn writer(&mut self) -> &mut impl Write {
        &mut self.file
    }

    /// Flushes and puts the file in place.
    ///
    /// # Errors
    /// A write, flush or rename failed; the temporary file is removed.
    pub fn commit(mut self) -> std::io::Result<()> {
        let temporary = self.temporary.take();
        let finished = self
            .file
            .flush()
            .and_then(|_| self.file.get_ref().sync_all().or(Ok(())));
        let Some(temporary) = temporary else {
            return finished;
        };
        finished
            .and_then(|_| std::fs::rename(&temporary, &self.target))
            .inspect_err(|_| {
                let _ = std::fs::remove_file(&temporary);
            })
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // Not committed: leave nothing behind.
        if let Some(t) = &self.temporary {
            let _ = std::fs::remove_file(t);
        }
    }
}

/// Writes `contents` to `path` as [`Output`] does.
///
/// # Errors
/// As [`Output::create`] and [`Output::commit`].
pub fn write_file(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let mut out = Output::create(path)?;
    out.writer().write_all(contents)?;
    out.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("chainsynth-io-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn regular_files_are_replaced_whole() {
        let d = dir("regular");
        let f = d.join("out.txt");
        std::fs::write(&f, "old").unwrap();
        write_file(&f, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            1,
            "no temporary left"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn symlinks_are_written_through() {
        let d = dir("symlink");
        let target = d.join("target.txt");
        let link = d.join("link.txt");
        std::fs::write(&target, "old").unwrap();
        std::os::unix::fs::symlink("target.txt", &link).unwrap();
        write_file(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_full_device_reports_the_error_and_stays_a_device() {
        let full = Path::new("/dev/full");
        if !full.exists() {
            return;
        }
        let e = write_file(full, &[b'x'; 10_000]).unwrap_err();
        assert_eq!(e.raw_os_error(), Some(28), "ENOSPC: {e}");
        assert!(!std::fs::metadata(full).unwrap().is_file());
    }
}
