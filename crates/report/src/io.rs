//! Output files are written whole or not at all: a temporary file in the same
//! directory is written, flushed, synced and renamed over the target.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically (temp file + rename in the same directory).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes).map_err(Into::into))
}

/// Writes through `fill` into a temporary file and renames it to `path` only when
/// `fill` succeeded; on any error the temporary file is removed and `path` is untouched.
///
/// A missing parent directory is created first, as the commands that write a whole
/// output directory do; messages name `path`, not the temporary file.
pub fn write_atomic_with(path: &Path, fill: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}: its directory", path.display()))?;
    }
    if path.is_dir() {
        anyhow::bail!("cannot write {}: it is a directory", path.display());
    }
    let tmp = temp_path_for(path);
    let result = (|| -> Result<()> {
        let file = std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", path.display()))?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {}", path.display(), e.error()))?;
        file.sync_all()
            .with_context(|| format!("cannot write {}", path.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The temporary sibling used by [`write_atomic`]: `.NAME.tmp-PID` in the same directory.
pub fn temp_path_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Fails, naming it, when one of `paths` is a directory. A command that writes several
/// files checks them all before it writes the first, so that a target it cannot replace
/// does not leave the set half new and half old (each file is whole either way).
pub fn check_targets<P: AsRef<Path>>(paths: &[P]) -> Result<()> {
    for p in paths {
        let p = p.as_ref();
        if p.is_dir() {
            anyhow::bail!("cannot write {}: it is a directory", p.display());
        }
    }
    Ok(())
}

/// Creates `dir` (and parents) with a message naming it on failure.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create output directory {}", dir.display()))
}

/// Serialises `value` as pretty JSON into `path` atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Writes CSV rows atomically: `header` then every row of `rows`.
pub fn write_csv(path: &Path, header: &[&str], rows: impl IntoIterator<Item = Vec<f64>>) -> Result<()> {
    write_atomic_with(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(header)?;
        for row in rows {
            csv.write_record(row.iter().map(|v| format_number(*v)))?;
        }
        csv.flush()?;
        Ok(())
    })
}

/// Shortest round-trip text of a number (`NaN`/`inf` as `nan`/`inf`): the simulator's
/// CSV numbers, one spelling for every file.
pub use haptic_iss_sim::study::csv_number as format_number;

/// Markdown links to written files, relative to `out`: PNGs as images, everything
/// else as code spans.
pub fn markdown_links(files: &[PathBuf], out: &Path) -> String {
    let link = |f: &PathBuf| {
        let r = f.strip_prefix(out).unwrap_or(f).display().to_string();
        if r.ends_with(".png") {
            format!("![{r}]({r})")
        } else {
            format!("`{r}`")
        }
    };
    files.iter().map(link).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_old_file() {
        let dir = std::env::temp_dir().join(format!("hiss-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, b"old").unwrap();
        let r = write_atomic_with(&p, |w| {
            w.write_all(b"half")?;
            anyhow::bail!("interrupted")
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert!(!temp_path_for(&p).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
