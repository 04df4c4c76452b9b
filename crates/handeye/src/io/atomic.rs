//! Writing the outputs of a command all together or not at all: [`OutputSet`].
//!
//! Every output is checked before the first is written: its folder exists (or is one the set
//! creates), it is not an input of the command, it is not given twice, and it does not replace
//! anything but a regular file (symbolic links, devices, FIFOs, sockets and folders are refused).
//! Then each file is written to a temporary file beside it and synced; only when all are written
//! are they renamed into place. A failure before the renames (a full disk, a read-only folder)
//! removes the temporaries and the folders the set created, leaving everything as it was.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, InputError};

/// The outputs of one command, committed together.
#[derive(Debug, Default)]
pub struct OutputSet {
    files: Vec<(PathBuf, Vec<u8>)>,
    folders: Vec<PathBuf>,
    inputs: Vec<PathBuf>,
}

/// A file that has been written to its temporary name.
struct Staged {
    tmp: PathBuf,
    target: PathBuf,
}

impl OutputSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a file to write with its whole content.
    pub fn add(&mut self, path: impl Into<PathBuf>, contents: impl Into<Vec<u8>>) {
        self.files.push((path.into(), contents.into()));
    }

    /// A folder (and its parents) that [`commit`](Self::commit) creates when missing, and
    /// removes again when the commit fails.
    pub fn folder(&mut self, dir: impl Into<PathBuf>) {
        self.folders.push(dir.into());
    }

    /// An input of the command: no output may be this file (compared by identity, so another
    /// name or a hard link of it is refused too).
    pub fn protect(&mut self, input: impl Into<PathBuf>) {
        self.inputs.push(input.into());
    }

    /// The paths of the files, in the order added.
    pub fn paths(&self) -> Vec<PathBuf> {
        self.files.iter().map(|(p, _)| p.clone()).collect()
    }

    /// Check every output without writing anything (what [`commit`](Self::commit) checks first).
    pub fn check(&self) -> Result<(), Error> {
        for (i, (path, _)) in self.files.iter().enumerate() {
            if self.files[..i].iter().any(|(p, _)| p == path) {
                return Err(InputError::new("this output is given twice")
                    .file(path)
                    .help("give each output its own path")
                    .into());
            }
            self.check_one(path)?;
        }
        Ok(())
    }

    fn check_one(&self, path: &Path) -> Result<(), Error> {
        let refuse = |message: String, help: &str| Err(Error::from(InputError::new(message).file(path).help(help)));
        if path.file_name().is_none() {
            return refuse("not a file path".into(), "give the path of a file to write");
        }
        match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => {
                return refuse(
                    "the output is a symbolic link; it is not replaced".into(),
                    "give the path of a regular file or a new file",
                );
            }
            Ok(m) if !m.is_file() => {
                return refuse(
                    format!("the output is {}; it is not replaced", super::document::file_kind(&m)),
                    "give the path of a regular file or a new file",
                );
            }
            Ok(_) if self.inputs.iter().any(|i| same_file(i, path)) => {
                return refuse(
                    "the output is an input of this command; it is not overwritten".into(),
                    "write the output to another path",
                );
            }
            _ => {}
        }
        let dir = parent_of(path);
        if dir.is_dir() || self.folders.iter().any(|f| dir.starts_with(f)) {
            Ok(())
        } else {
            refuse(
                "the output's folder does not exist".into(),
                "create the folder first, or give another path",
            )
        }
    }

    /// Check every output, write them all to temporaries, then rename them into place. On a
    /// failure before the renames nothing is left behind; the renames themselves (within one
    /// folder each, no new disk space) are the only step that is not undone. Returns the paths
    /// written.
    pub fn commit(self) -> Result<Vec<PathBuf>, Error> {
        self.check()?;
        let mut created = Vec::new();
        let staged = self.create_folders(&mut created).and_then(|()| self.stage_all());
        let staged = match staged {
            Ok(s) => s,
            Err(e) => {
                remove_folders(&created);
                return Err(e);
            }
        };
        let mut written = Vec::with_capacity(staged.len());
        for (k, s) in staged.iter().enumerate() {
            if let Err(e) = std::fs::rename(&s.tmp, &s.target) {
                for rest in &staged[k..] {
                    let _ = std::fs::remove_file(&rest.tmp);
                }
                return Err(io_error(&s.target, "move the output file into place", e));
            }
            written.push(s.target.clone());
        }
        Ok(written)
    }

    fn create_folders(&self, created: &mut Vec<PathBuf>) -> Result<(), Error> {
        for f in &self.folders {
            let mut missing: Vec<&Path> = f
                .ancestors()
                .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
                .collect();
            missing.reverse();
            for m in missing {
                std::fs::create_dir(m).map_err(|e| io_error(m, "create the output folder", e))?;
                created.push(m.to_path_buf());
            }
        }
        Ok(())
    }

    fn stage_all(&self) -> Result<Vec<Staged>, Error> {
        let mut staged = Vec::with_capacity(self.files.len());
        for (path, contents) in &self.files {
            match stage(path, contents) {
                Ok(s) => staged.push(s),
                Err(e) => {
                    for s in &staged {
                        let _ = std::fs::remove_file(&s.tmp);
                    }
                    return Err(e);
                }
            }
        }
        Ok(staged)
    }
}

/// Write `contents` to a new temporary file beside `path`, synced.
fn stage(path: &Path, contents: &[u8]) -> Result<Staged, Error> {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let dir = parent_of(path);
    for attempt in 0..100u32 {
        let tmp = dir.join(format!(".{name}.tmp-{}-{attempt}", std::process::id()));
        let mut f = match std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(io_error(path, "create the output file", e)),
        };
        let written = f.write_all(contents).and_then(|()| f.sync_all());
        drop(f);
        return match written {
            Ok(()) => Ok(Staged {
                tmp,
                target: path.to_path_buf(),
            }),
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(io_error(path, "write the output file", e))
            }
        };
    }
    Err(InputError::new("cannot find a free temporary name beside the output")
        .file(path)
        .into())
}

/// Remove the folders created by a failed commit, deepest first (only if empty).
fn remove_folders(created: &[PathBuf]) {
    for d in created.iter().rev() {
        let _ = std::fs::remove_dir(d);
    }
}

/// The folder of `path` (`.` for a bare file name).
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Whether `a` and `b` are the same existing file (same device and inode on Unix, same
/// canonical path elsewhere).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

fn io_error(path: &Path, what: &str, e: std::io::Error) -> Error {
    Error::from(
        InputError::new(format!("cannot {what}: {e}"))
            .file(path)
            .help("check that the folder exists, is writable and has free space"),
    )
}

/// Write `contents` to `path` so that `path` either keeps its old content or gets the whole new
/// content, never a partial file: an [`OutputSet`] of one file (so a symbolic link, device,
/// FIFO or folder at `path` is refused, not replaced).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), Error> {
    let mut set = OutputSet::new();
    set.add(path, contents);
    set.commit().map(|_| ())
}

/// [`write_atomic`], refusing to write over any of the command's `inputs` (compared by identity:
/// another name or a hard link of an input is refused too).
pub fn write_output(path: &Path, contents: &[u8], inputs: &[&Path]) -> Result<(), Error> {
    let mut set = OutputSet::new();
    set.add(path, contents);
    for input in inputs {
        set.protect(*input);
    }
    set.commit().map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        write_atomic(&p, b"{}\n").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "{}\n");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn missing_directory_is_an_input_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("no/such/dir/out.json");
        let e = write_atomic(&p, b"x").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(!p.exists());
    }

    #[test]
    fn one_bad_output_means_none_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("results");
        let mut set = OutputSet::new();
        set.folder(&out);
        set.add(out.join("results.json"), "{}");
        set.add(dir.path().join("missing/r.html"), "<html>");
        let e = set.commit().unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("folder does not exist"), "{e}");
        assert!(!out.exists(), "the folder is not created either");
    }

    #[test]
    fn an_input_is_not_overwritten() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("results.json");
        std::fs::write(&input, "{}").unwrap();
        let mut set = OutputSet::new();
        set.protect(&input);
        set.add(dir.path().join(".").join("results.json"), "<html>");
        let e = set.commit().unwrap_err();
        assert!(e.to_string().contains("an input of this command"), "{e}");
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "{}");
    }

    #[cfg(unix)]
    #[test]
    fn symlinks_fifos_and_devices_are_not_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.json");
        std::fs::write(&real, "old").unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let e = write_atomic(&link, b"new").unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "old");
        let fifo = dir.path().join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = write_atomic(&fifo, b"new").unwrap_err();
            assert!(e.to_string().contains("a FIFO"), "{e}");
        }
        let e = write_atomic(Path::new("/dev/null"), b"new").unwrap_err();
        assert!(e.to_string().contains("a device"), "{e}");
        let e = write_atomic(dir.path(), b"new").unwrap_err();
        assert!(e.to_string().contains("a folder"), "{e}");
    }

    #[test]
    fn the_same_output_twice_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut set = OutputSet::new();
        set.add(dir.path().join("a"), "1");
        set.add(dir.path().join("a"), "2");
        assert!(set.commit().unwrap_err().to_string().contains("given twice"));
        assert!(!dir.path().join("a").exists());
    }

    #[test]
    fn all_files_and_created_folders_appear_together() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a/b");
        let mut set = OutputSet::new();
        set.folder(&out);
        set.add(out.join("x"), "1");
        set.add(out.join("y"), "2");
        let written = set.commit().unwrap();
        assert_eq!(written.len(), 2);
        assert_eq!(std::fs::read_to_string(out.join("y")).unwrap(), "2");
        assert_eq!(std::fs::read_dir(&out).unwrap().count(), 2);
    }
}
