//! Output files written all or nothing.
//!
//! A command that writes several files (a JSON document and an SVG, a PNG
//! and an SVG, a report and a JUnit file) first checks every path
//! ([`check_output_paths`]) before it computes anything, then writes each
//! file to a temporary name beside its final one and renames them all only
//! once every write has succeeded ([`write_all`]). A failure leaves no new
//! file behind and the old files untouched.
//!
//! Only regular files (and new paths) are replaced this way. A path that
//! names something else, such as `/dev/null`, a FIFO or a terminal, is
//! opened and written in place: renaming over it would replace the device
//! itself with a regular file (as root, `/dev/null` would stop discarding
//! for every program on the machine). A symbolic link to a regular file is
//! kept: the temporary goes beside the file it points to, which is the one
//! replaced.

use std::path::{Path, PathBuf};

/// Checks output paths before anything is written: each (other than `-`,
/// standard output) must not be a directory and must lie in an existing
/// directory, and no two may be the same. The message names the path.
pub fn check_output_paths(paths: &[&str]) -> Result<(), String> {
    let mut seen: Vec<PathBuf> = Vec::new();
    for &p in paths {
        if p == "-" {
            continue;
        }
        if p.is_empty() {
            return Err("an output path is empty".into());
        }
        let path = Path::new(p);
        if path.is_dir() {
            return Err(format!("{p}: is a directory, not a file to write"));
        }
        let parent = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !parent.is_dir() {
            return Err(format!(
                "{p}: cannot write: the directory {} does not exist",
                parent.display()
            ));
        }
        let key = parent
            .canonicalize()
            .unwrap_or(parent)
            .join(path.file_name().unwrap_or_default());
        if seen.contains(&key) && !is_special(path) {
            return Err(format!("{p}: given for two outputs"));
        }
        seen.push(key);
    }
    Ok(())
}

fn temporary(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".penumbra-{}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// How an output path is written.
#[derive(Debug, PartialEq, Eq)]
enum Target {
    /// A regular file or a new path: written to `tmp`, then renamed onto
    /// `path` (a symbolic link's target, the link itself kept).
    Replace { tmp: PathBuf, path: PathBuf },
    /// Anything else that exists (a device, a FIFO, a socket, a dangling
    /// link): opened and written as it is.
    InPlace,
}

fn target(path: &Path) -> Target {
    let replace = |path: PathBuf| Target::Replace {
        tmp: temporary(&path),
        path,
    };
    if std::fs::symlink_metadata(path).is_err() {
        return replace(path.to_path_buf());
    }
    match std::fs::metadata(path) {
        Ok(m) if m.file_type().is_file() => {
            replace(std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()))
        }
        _ => Target::InPlace,
    }
}

/// Whether `path` exists and is not a regular file (`/dev/null`, a FIFO):
/// such a path may be given for several outputs.
fn is_special(path: &Path) -> bool {
    target(path) == Target::InPlace
}

/// Writes every `(path, bytes)` (the path `-` is standard output, written
/// last), all or nothing: each file goes to a temporary name first, and the
/// temporary files are renamed only when all were written; on failure they
/// are removed. Paths that are not regular files (`/dev/null`) are written
/// in place after the renames. The message names the path at fault.
pub fn write_all(files: &[(&str, &[u8])]) -> Result<(), String> {
    let mut written: Vec<(PathBuf, PathBuf, &str)> = Vec::new();
    let mut in_place: Vec<(&str, &[u8])> = Vec::new();
    let cleanup = |written: &[(PathBuf, PathBuf, &str)]| {
        for (t, _, _) in written {
            let _ = std::fs::remove_file(t);
        }
    };
    for &(p, bytes) in files {
        if p == "-" {
            continue;
        }
        let Target::Replace { tmp, path } = target(Path::new(p)) else {
            in_place.push((p, bytes));
            continue;
        };
        if let Err(e) = std::fs::write(&tmp, bytes) {
            let _ = std::fs::remove_file(&tmp);
            cleanup(&written);
            return Err(format!("{p}: {e}"));
        }
        written.push((tmp, path, p));
    }
    for (i, (tmp, path, p)) in written.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            cleanup(&written[i..]);
            return Err(format!("{p}: {e}"));
        }
    }
    for (p, bytes) in in_place {
        std::fs::write(p, bytes).map_err(|e| format!("{p}: {e}"))?;
    }
    for &(p, bytes) in files {
        if p == "-" {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            out.write_all(bytes)
                .and_then(|()| out.flush())
                .map_err(|e| format!("standard output: {e}"))?;
        }
    }
    Ok(())
}

/// Writes one output as `write` produces it, without holding it in memory:
/// a file goes to a temporary name and is renamed only when `write`
/// succeeded (on failure it is removed, and the path is left as it was);
/// standard output (`-`) is written through a buffer as it comes, so a
/// failure part way leaves a truncated document there (the caller reports
/// it and exits non-zero). So does a path that is not a regular file
/// (`/dev/null`, a FIFO), which is written in place. `write`'s error passes through unchanged; an
/// error of the output itself names the path.
pub fn write_streamed<E: From<String>>(
    path: &str,
    write: impl FnOnce(&mut dyn std::io::Write) -> Result<(), E>,
) -> Result<(), E> {
    use std::io::Write;
    if path == "-" {
        let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
        write(&mut out)?;
        return out
            .flush()
            .map_err(|e| E::from(format!("standard output: {e}")));
    }
    let (tmp, target) = match target(Path::new(path)) {
        Target::Replace { tmp, path } => (tmp, path),
        Target::InPlace => {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .create(true)
                .truncate(true)
                .open(path)
                .map_err(|e| E::from(format!("{path}: {e}")))?;
            let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
            write(&mut out)?;
            return out.flush().map_err(|e| E::from(format!("{path}: {e}")));
        }
    };
    let result = (|| {
        let file = std::fs::File::create(&tmp).map_err(|e| E::from(format!("{path}: {e}")))?;
        let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
        write(&mut out)?;
        out.flush().map_err(|e| E::from(format!("{path}: {e}")))?;
        std::fs::rename(&tmp, &target).map_err(|e| E::from(format!("{path}: {e}")))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An empty directory of its own for a test, and the path of `a.json`
    /// in it.
    fn fresh_dir(name: &str) -> (PathBuf, String) {
        let dir = std::env::temp_dir().join(format!("penumbra-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.json").to_str().unwrap().to_string();
        (dir, a)
    }

    #[test]
    fn paths_are_checked_and_failures_leave_nothing() {
        let (dir, a) = fresh_dir("files");
        let a = a.as_str();
        let missing = dir.join("no/such/dir/b.svg");
        let missing = missing.to_str().unwrap();
        assert!(check_output_paths(&[a, "-"]).is_ok());
        let e = check_output_paths(&[a, missing]).unwrap_err();
        assert!(e.contains("does not exist") && e.contains("b.svg"), "{e}");
        assert!(check_output_paths(&[a, a])
            .unwrap_err()
            .contains("two outputs"));
        assert!(check_output_paths(&[dir.to_str().unwrap()])
            .unwrap_err()
            .contains("directory"));
        // A failing second write leaves neither file nor temporary behind.
        assert!(write_all(&[(a, b"1"), (missing, b"2")]).is_err());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        write_all(&[(a, b"1")]).unwrap();
        assert_eq!(std::fs::read(a).unwrap(), b"1");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A streamed file appears whole or not at all: a failing writer
    /// leaves the old file (and no temporary) behind.
    #[test]
    fn streamed_writes_are_all_or_nothing() {
        let (dir, a) = fresh_dir("stream");
        let a = a.as_str();
        write_streamed(a, |w| w.write_all(b"old").map_err(|e| e.to_string())).unwrap();
        let failed = write_streamed(a, |w| {
            w.write_all(b"partial").map_err(|e| e.to_string())?;
            Err::<(), String>("the writer failed".into())
        });
        assert_eq!(failed.unwrap_err(), "the writer failed");
        assert_eq!(std::fs::read(a).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        write_streamed(a, |w| w.write_all(b"new").map_err(|e| e.to_string())).unwrap();
        assert_eq!(std::fs::read(a).unwrap(), b"new");
        let missing = dir.join("no/such/b.json");
        let e = write_streamed(missing.to_str().unwrap(), |_| Ok::<(), String>(())).unwrap_err();
        assert!(e.contains("b.json"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// `/dev/null` is written in place, never renamed over: as root, the
    /// rename would replace the device with a regular file for the whole
    /// machine. The classification alone, so the test cannot harm it.
    #[cfg(unix)]
    #[test]
    fn devices_are_written_in_place() {
        assert_eq!(target(Path::new("/dev/null")), Target::InPlace);
        assert!(check_output_paths(&["/dev/null", "/dev/null"]).is_ok());
        let (dir, a) = fresh_dir("kinds");
        assert!(matches!(target(Path::new(&a)), Target::Replace { .. }));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Both writers write a FIFO in place (a reader sees the bytes, and the
    /// FIFO is still there afterwards) and keep a symbolic link, replacing
    /// the file it points to.
    #[cfg(unix)]
    #[test]
    fn fifos_and_links_are_kept() {
        use std::os::unix::fs::FileTypeExt;
        let (dir, _) = fresh_dir("fifo");
        let fifo = dir.join("pipe");
        let status = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("mkfifo runs");
        assert!(status.success());
        let fifo_str = fifo.to_str().unwrap().to_string();
        for streamed in [false, true] {
            let (send, receive) = std::sync::mpsc::channel();
            let reader = fifo.clone();
            std::thread::spawn(move || {
                let _ = send.send(std::fs::read(reader).map_err(|e| e.to_string()));
            });
            if streamed {
                write_streamed(&fifo_str, |w| {
                    w.write_all(b"streamed").map_err(|e| e.to_string())
                })
                .unwrap();
            } else {
                write_all(&[(fifo_str.as_str(), b"whole")]).unwrap();
            }
            let got = receive
                .recv_timeout(std::time::Duration::from_secs(20))
                .expect("the reader of the FIFO got the bytes")
                .unwrap();
            assert_eq!(
                got,
                if streamed {
                    &b"streamed"[..]
                } else {
                    &b"whole"[..]
                }
            );
            let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
            assert!(kind.is_fifo(), "the FIFO was replaced");
        }
        let real = dir.join("real.json");
        let link = dir.join("link.json");
        std::fs::write(&real, b"old").unwrap();
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let link_str = link.to_str().unwrap();
        write_all(&[(link_str, b"whole")]).unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"whole");
        write_streamed(link_str, |w| {
            w.write_all(b"streamed").map_err(|e| e.to_string())
        })
        .unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"streamed");
        // Nothing else was left in the directory (no temporaries).
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 3);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
