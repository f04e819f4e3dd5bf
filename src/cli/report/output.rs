//! Writing the report: each file atomically, and the finished folder
//! renamed into place.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// Renames the finished report folder to `target`, replacing an old one
/// (moved aside first, removed after).
pub fn move_into_place(staging: tempfile::TempDir, target: &Path) -> Result<()> {
    let built = staging.keep();
    let old = target.exists().then(|| {
        let mut name = target.as_os_str().to_owned();
        name.push(format!(".old-{}", std::process::id()));
        PathBuf::from(name)
    });
    if let Some(old) = &old {
        std::fs::rename(target, old).with_context(|| format!("cannot move the old {} aside", target.display()))?;
    }
    if let Err(e) = std::fs::rename(&built, target) {
        if let Some(old) = &old {
            let _ = std::fs::rename(old, target);
        }
        let _ = std::fs::remove_dir_all(&built);
        return Err(e).with_context(|| format!("cannot move the report to {}", target.display()));
    }
    if let Some(old) = old {
        let _ = std::fs::remove_dir_all(old);
    }
    Ok(())
}

pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    quadplan::fsio::write_atomic(path, text.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

/// A temporary folder beside `target` to build a report in, after checking
/// that `target` may be replaced (it does not exist, or `force`).
pub fn staging_for(target: &Path, force: bool) -> Result<tempfile::TempDir> {
    if target.exists() && !force {
        anyhow::bail!(
            "--out {}: it exists; pass --force to replace it (nothing was written)",
            target.display()
        );
    }
    let parent = quadplan::fsio::parent_dir(target);
    std::fs::create_dir_all(&parent).with_context(|| format!("cannot create {}", parent.display()))?;
    tempfile::Builder::new()
        .prefix(".quadplan-report-")
        .tempdir_in(&parent)
        .with_context(|| format!("cannot create a temporary folder in {}", parent.display()))
}
