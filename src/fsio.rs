//! Reading and writing files: the one reader of input text (a leading
//! byte-order mark dropped), and, natively, the one place the program
//! writes a file (JSON, CSV, PNG, maps, reports), without clobbering anything.
//!
//! A regular file, or a path where nothing exists yet (its folders made
//! if they are missing), is written to a
//! uniquely named temporary file in the same folder and renamed over the
//! target, so a reader sees the old file or the new one, never half of
//! either, and a failed write leaves the old file as it was. A symbolic link
//! to a regular file is followed: the file it points to is replaced, the link
//! stays. Any other target (a FIFO, a character device such as /dev/null or
//! /dev/stdout, a link to one) is written in place, as a shell redirection
//! would. A folder is refused.

#[cfg(not(target_arch = "wasm32"))]
use std::io::Write;
use std::path::Path;
#[cfg(not(target_arch = "wasm32"))]
use std::path::PathBuf;

/// Reads a text file, less a leading UTF-8 byte-order mark (which Windows
/// editors write and which no parser here expects).
pub fn read_text(path: impl AsRef<Path>) -> std::io::Result<String> {
    let text = std::fs::read_to_string(path)?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

#[cfg(not(target_arch = "wasm32"))]
/// Writes `bytes` to `path` as described in the module docs.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            return Err(std::io::Error::other(format!("{} is a folder", path.display())));
        }
        Ok(m) if !m.is_file() => {
            let mut f = std::fs::OpenOptions::new().write(true).truncate(true).open(path)?;
            return f.write_all(bytes);
        }
        _ => {}
    }
    let target = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let dir = parent_dir(&target);
    // `--out out/plan.json` into a folder that does not exist yet: make it, as `mkdir -p` would.
    std::fs::create_dir_all(&dir)?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".quadplan-")
        .suffix(".tmp")
        .tempfile_in(&dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().flush()?;
    // Keep an existing file's permissions; a new file gets the usual 0644, not tempfile's 0600.
    match std::fs::metadata(&target) {
        Ok(m) => tmp.as_file().set_permissions(m.permissions())?,
        Err(_) => default_permissions(tmp.as_file())?,
    }
    tmp.persist(&target).map_err(|e| e.error)?;
    Ok(())
}

#[cfg(not(target_arch = "wasm32"))]
/// The folder that holds `path` ("." for a bare file name).
pub fn parent_dir(path: &Path) -> PathBuf {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

#[cfg(all(unix, not(target_arch = "wasm32")))]
fn default_permissions(f: &std::fs::File) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    f.set_permissions(std::fs::Permissions::from_mode(0o644))
}

#[cfg(all(not(unix), not(target_arch = "wasm32")))]
fn default_permissions(_: &std::fs::File) -> std::io::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_a_file_and_leaves_no_temporary_behind() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.json");
        std::fs::write(&p, "old").unwrap();
        std::fs::write(dir.path().join("a.json.tmp"), "someone's file").unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(
            std::fs::read_to_string(dir.path().join("a.json.tmp")).unwrap(),
            "someone's file",
            "an existing PATH.tmp is not touched"
        );
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[cfg(unix)]
    #[test]
    fn follows_a_link_to_a_file_and_writes_devices_in_place() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.txt");
        std::fs::write(&real, "old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(),
            "the link stays"
        );
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        // A character device is written in place, never replaced by a file.
        write_atomic(Path::new("/dev/null"), b"discarded").unwrap();
        let m = std::fs::metadata("/dev/null").unwrap();
        assert!(!m.is_file(), "/dev/null is still a device");
        assert!(write_atomic(dir.path(), b"x").is_err(), "a folder is refused");
    }
}
