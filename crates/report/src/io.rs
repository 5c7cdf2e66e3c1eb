//! Output files are written whole or not at all: a temporary file in the same
//! directory is written, flushed, synced and renamed over the target. Inside
//! [`all_or_none`] the renames wait until every file of the set is written, so a set of
//! files (a command's output directory) is also new as a whole or left as it was.

use anyhow::{Context, Result};
use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

thread_local! {
    /// The `(temporary, target)` pairs written inside [`all_or_none`] on this thread and
    /// not yet renamed; `None` outside it.
    static STAGED: RefCell<Option<Vec<(PathBuf, PathBuf)>>> = const { RefCell::new(None) };
}

/// Runs `write` with every file it writes through this module staged: each is written
/// whole to its temporary sibling as usual, but renamed over its target only when
/// `write` has returned `Ok`, all in the order written. When `write` fails part-way (a
/// full disk, a figure that cannot be drawn, a target that cannot be created) the
/// temporary files are removed and every target keeps its old content, so a reader
/// never sees half of a new set beside half of an old one. A device, FIFO or socket
/// among the targets is a stream and is written at once ([`write_atomic_with`]).
///
/// The renames themselves are the one step left between the two states: a rename within
/// a directory needs no space and fails only when the target cannot be replaced, which
/// [`check_targets`] tests before any file is written. A nested call is a part of the
/// outer set: its files are renamed with the outer set's when both succeed, and removed
/// when the nested call fails, so a caller that carries on past a failed part (a report
/// section it leaves out) keeps none of that part's new files. Files are staged per
/// thread, and every writer of this crate runs on the caller's.
pub fn all_or_none<T>(write: impl FnOnce() -> Result<T>) -> Result<T> {
    if let Some(mark) = STAGED.with(|s| s.borrow().as_ref().map(Vec::len)) {
        let result = write();
        if result.is_err() {
            let dropped = STAGED.with(|s| s.borrow_mut().as_mut().map(|l| l.split_off(mark.min(l.len()))));
            for (tmp, _) in dropped.unwrap_or_default() {
                remove_temp(&tmp);
            }
        }
        return result;
    }
    /// Removes what is still staged when `write` fails or panics.
    struct Discard;
    impl Drop for Discard {
        fn drop(&mut self) {
            for (tmp, _) in STAGED.with(|s| s.borrow_mut().take()).unwrap_or_default() {
                remove_temp(&tmp);
            }
        }
    }
    STAGED.with(|s| *s.borrow_mut() = Some(Vec::new()));
    let discard = Discard;
    let value = write()?;
    let staged = STAGED.with(|s| s.borrow_mut().take()).unwrap_or_default();
    drop(discard);
    // The renames hold the list of temporary files: an interrupt waits until the set is
    // all renamed (or all removed), so it never leaves half a new set.
    let mut temps = TEMPS.lock().unwrap_or_else(PoisonError::into_inner);
    let mut pending = staged.into_iter();
    while let Some((tmp, path)) = pending.next() {
        let renamed = std::fs::rename(&tmp, &path);
        temps.retain(|t| *t != tmp);
        if let Err(e) = renamed {
            let _ = std::fs::remove_file(&tmp);
            for (tmp, _) in pending {
                let _ = std::fs::remove_file(&tmp);
                temps.retain(|t| *t != tmp);
            }
            return Err(e).with_context(|| format!("cannot write {}", path.display()));
        }
    }
    Ok(value)
}

/// `path` with its directory resolved (`.`, `..`, symlinks), to tell two spellings of
/// one target apart from two targets; `None` when the directory cannot be resolved.
fn resolved(path: &Path) -> Option<PathBuf> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Some(dir.canonicalize().ok()?.join(path.file_name()?))
}

/// Renames `tmp` over `path` now, or stages the pair when inside [`all_or_none`].
fn commit(tmp: &Path, path: &Path) -> std::io::Result<()> {
    let staged = STAGED.with(|s| {
        let mut s = s.borrow_mut();
        let list = s.as_mut()?;
        // A target written twice in one set (however it is spelt: `a`, `./a`, `d/../a`):
        // its temporary file already holds the newer content.
        let key = resolved(path);
        if !list.iter().any(|(_, p)| p == path || resolved(p) == key) {
            list.push((tmp.to_path_buf(), path.to_path_buf()));
        }
        Some(())
    });
    match staged {
        Some(()) => Ok(()),
        None => {
            let mut temps = TEMPS.lock().unwrap_or_else(PoisonError::into_inner);
            let renamed = std::fs::rename(tmp, path);
            temps.retain(|t| t != tmp);
            renamed
        }
    }
}

/// Writes `bytes` to `path` atomically (temp file + rename in the same directory).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes).map_err(Into::into))
}

/// Writes through `fill` into a temporary file and renames it to `path` only when
/// `fill` succeeded; on any error the temporary file is removed and `path` is untouched.
///
/// A missing parent directory is created first, as the commands that write a whole
/// output directory do; messages name `path`, not the temporary file.
///
/// A target that is a device, FIFO or socket (`/dev/stdout`, `/dev/null`) is a stream,
/// written in place: a rename would replace the device with a file (run as root, a
/// chirp written to `/dev/full` replaced it), at once even inside [`all_or_none`]. A
/// symbolic link keeps pointing where it did: the file it names is replaced (or made,
/// for a dangling link), not the link.
pub fn write_atomic_with(path: &Path, fill: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}: its directory", path.display()))?;
    }
    if path.is_dir() {
        anyhow::bail!("cannot write {}: it is a directory", path.display());
    }
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        return w.flush().with_context(|| format!("cannot write {}", path.display()));
    }
    // A link to a file that does not exist yet names where the file is to be.
    let linked = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).ok().or_else(|| {
            let to = std::fs::read_link(path).ok()?;
            Some(path.parent().map_or(to.clone(), |dir| dir.join(&to)))
        }),
        _ => None,
    };
    let target = linked.as_deref().unwrap_or(path);
    remove_abandoned_temps(target);
    let tmp = temp_path_for(target);
    track_temp(&tmp);
    let result = (|| -> Result<()> {
        let file = std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", path.display()))?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {}", path.display(), e.error()))?;
        file.sync_all()
            .with_context(|| format!("cannot write {}", path.display()))?;
        commit(&tmp, target).with_context(|| format!("cannot write {}", path.display()))
    })();
    if result.is_err() {
        remove_temp(&tmp);
    }
    result
}

/// The temporary files this process has begun and not yet renamed or removed, for
/// [`remove_temps_on_interrupt`].
static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn track_temp(tmp: &Path) {
    let mut temps = TEMPS.lock().unwrap_or_else(PoisonError::into_inner);
    if !temps.iter().any(|t| t == tmp) {
        temps.push(tmp.to_path_buf());
    }
}

/// Removes a temporary file this module began, and forgets it.
fn remove_temp(tmp: &Path) {
    let mut temps = TEMPS.lock().unwrap_or_else(PoisonError::into_inner);
    let _ = std::fs::remove_file(tmp);
    temps.retain(|t| t != tmp);
}

/// On SIGINT or SIGTERM, removes this process's unfinished temporary files and exits
/// with `128 + signal` (130 for Ctrl-C): an interrupted command leaves its old outputs
/// and nothing else. A command that installs its own handlers afterwards (the real-time
/// `run`, which must first stop its loop) replaces these. Unix; elsewhere the default
/// handling stays and [`remove_abandoned_temps`] clears the files at the next run.
///
/// The signal handler only writes the signal's number to a pipe (async-signal-safe); a
/// thread blocked on the pipe removes the files and exits.
pub fn remove_temps_on_interrupt() {
    #[cfg(unix)]
    {
        use std::sync::atomic::{AtomicI32, Ordering};
        static PIPE_WRITE: AtomicI32 = AtomicI32::new(-1);
        extern "C" fn on_signal(signal: libc::c_int) {
            let byte = signal as u8;
            // SAFETY: write(2) is async-signal-safe; the fd is the pipe's write end. The
            // interrupted code's errno is kept (write may change it).
            unsafe {
                #[cfg(target_os = "linux")]
                let errno = *libc::__errno_location();
                libc::write(PIPE_WRITE.load(Ordering::Relaxed), (&byte as *const u8).cast(), 1);
                #[cfg(target_os = "linux")]
                {
                    *libc::__errno_location() = errno;
                }
            }
        }
        let mut fds = [0 as libc::c_int; 2];
        // SAFETY: `fds` has room for the two descriptors pipe(2) writes; fcntl on them.
        unsafe {
            if libc::pipe(fds.as_mut_ptr()) != 0 {
                return;
            }
            // Not inherited by a program this one starts.
            for fd in fds {
                libc::fcntl(fd, libc::F_SETFD, libc::FD_CLOEXEC);
            }
        }
        let [read_end, write_end] = fds;
        PIPE_WRITE.store(write_end, Ordering::SeqCst);
        std::thread::spawn(move || {
            let mut signal = 0u8;
            // SAFETY: reads one byte into `signal` from the pipe's read end.
            if unsafe { libc::read(read_end, (&mut signal as *mut u8).cast(), 1) } == 1 {
                // Held to the exit: a set being renamed finishes first, no new one begins.
                let temps = TEMPS.lock().unwrap_or_else(PoisonError::into_inner);
                let removed = temps.iter().filter(|t| std::fs::remove_file(t).is_ok()).count();
                if removed > 0 {
                    eprintln!("interrupted: removed {removed} unfinished output file(s); the old outputs are kept");
                }
                std::process::exit(128 + i32::from(signal));
            }
        });
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        // SAFETY: the handler only calls write(2) on a descriptor that stays open.
        unsafe {
            libc::signal(libc::SIGINT, handler);
            libc::signal(libc::SIGTERM, handler);
        }
    }
}

/// Removes the temporary siblings of `path` that a killed process left behind
/// (`.NAME.tmp-PID` of a PID that no longer exists): a command killed inside
/// [`all_or_none`] cannot remove the files it staged, and a new run's PID differs.
/// Those of live processes (another run writing the same target now) are kept.
fn remove_abandoned_temps(path: &Path) {
    #[cfg(unix)]
    {
        let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
            return;
        };
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let prefix = format!(".{}.tmp-", name.to_string_lossy());
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let file = entry.file_name();
            let pid = file
                .to_str()
                .and_then(|f| f.strip_prefix(&prefix))
                .and_then(|p| p.parse::<libc::pid_t>().ok())
                .filter(|&p| p > 0);
            if let Some(pid) = pid {
                if !process_exists(pid) {
                    let _ = std::fs::remove_file(entry.path());
                }
            }
        }
    }
}

/// True unless no process has this PID (`kill(pid, 0)` sends nothing; `EPERM` means it
/// exists under another user).
#[cfg(unix)]
fn process_exists(pid: libc::pid_t) -> bool {
    // SAFETY: signal 0 only checks for the process; pid > 0 names one process, not a group.
    let status = unsafe { libc::kill(pid, 0) };
    status == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// The temporary sibling used by [`write_atomic`]: `.NAME.tmp-PID` in the same directory.
pub fn temp_path_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// `Err` naming both flags when the output `out` is the file of one of `inputs` (flag,
/// path): writing it would replace an input the command reads. An output that does not
/// exist yet is no input; a path that is not a file (a built-in scenario's name) is none.
pub fn check_not_input(out_flag: &str, out: &Path, inputs: &[(&str, Option<&Path>)]) -> Result<(), String> {
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    match inputs.iter().find(|(_, p)| p.is_some_and(|p| same(out, p))) {
        Some((flag, _)) => Err(format!(
            "{out_flag} = {} is the {flag} file, expected another file (the input would be overwritten)",
            out.display()
        )),
        None => Ok(()),
    }
}

/// Fails, naming it, when one of `paths` is a directory. A command that writes several
/// files checks them all before it writes the first, so that a target it cannot replace
/// is refused before any work is staged (see [`all_or_none`]; each file is whole either way).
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

/// A CSV field: a number in [`format_number`]'s form, or empty for `None` (what a
/// record's JSON writes as `null` or `"unbounded"`).
pub trait CsvField {
    /// The field's text.
    fn field(&self) -> String;
}

impl CsvField for f64 {
    fn field(&self) -> String {
        format_number(*self)
    }
}

impl CsvField for Option<f64> {
    fn field(&self) -> String {
        self.map_or(String::new(), format_number)
    }
}

/// Writes CSV rows atomically: `header` then every row of `rows`.
pub fn write_csv<F: CsvField>(path: &Path, header: &[&str], rows: impl IntoIterator<Item = Vec<F>>) -> Result<()> {
    write_atomic_with(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(header)?;
        for row in rows {
            csv.write_record(row.iter().map(CsvField::field))?;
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

    /// A symlink keeps pointing at its file, which gets the new content; a FIFO (a
    /// stream, as `/dev/stdout`) is written in place, not replaced by a file.
    #[cfg(unix)]
    #[test]
    fn a_link_is_followed_and_a_fifo_is_written_in_place() {
        use std::os::unix::fs::FileTypeExt;
        let dir = scratch("special");
        let (file, link) = (dir.join("real.csv"), dir.join("link.csv"));
        write_atomic(&file, b"old").unwrap();
        std::os::unix::fs::symlink(&file, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read(&file).unwrap(), b"new");
        // A dangling link: its file is made, the link kept.
        let (missing, dangling) = (dir.join("later.csv"), dir.join("dangling.csv"));
        std::os::unix::fs::symlink("later.csv", &dangling).unwrap();
        write_atomic(&dangling, b"made").unwrap();
        assert!(std::fs::symlink_metadata(&dangling).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read(&missing).unwrap(), b"made");
        let fifo = dir.join("pipe");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a NUL-terminated path; mkfifo(3) reads it only.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_atomic(&fifo, b"streamed").unwrap();
        assert_eq!(reader.join().unwrap(), b"streamed");
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("hiss-io-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A killed writer's temporary files (its PID gone) are removed by the next write of
    /// the same target; a live process's are kept.
    #[cfg(unix)]
    #[test]
    fn abandoned_temporary_files_are_removed_and_live_ones_kept() {
        let dir = scratch("abandoned");
        let target = dir.join("sweep.png");
        let mut done = std::process::Command::new("true").spawn().unwrap();
        let dead_pid = done.id();
        done.wait().unwrap();
        let mut live = std::process::Command::new("sleep").arg("30").spawn().unwrap();
        let dead = dir.join(format!(".sweep.png.tmp-{dead_pid}"));
        let alive = dir.join(format!(".sweep.png.tmp-{}", live.id()));
        let other = dir.join(format!(".sweep.csv.tmp-{dead_pid}"));
        for p in [&dead, &alive, &other] {
            std::fs::write(p, b"staged").unwrap();
        }
        write_atomic(&target, b"new").unwrap();
        assert!(!dead.exists(), "the dead writer's file was kept");
        assert!(alive.exists(), "a live writer's file was removed");
        assert!(other.exists(), "another target's file was touched");
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        live.kill().unwrap();
        live.wait().unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_set_that_fails_part_way_leaves_every_old_file() {
        let dir = scratch("set-fails");
        let (a, b, c) = (dir.join("a.csv"), dir.join("b.json"), dir.join("c.png"));
        for p in [&a, &b, &c] {
            write_atomic(p, b"old").unwrap();
        }
        let r: Result<()> = all_or_none(|| {
            write_atomic(&a, b"new a")?;
            write_atomic(&b, b"new b")?;
            write_atomic_with(&c, |w| {
                w.write_all(b"half")?;
                anyhow::bail!("disk full")
            })
        });
        assert_eq!(r.unwrap_err().to_string(), "disk full");
        for p in [&a, &b, &c] {
            assert_eq!(std::fs::read(p).unwrap(), b"old", "{}", p.display());
            assert!(!temp_path_for(p).exists(), "{} left a temporary file", p.display());
        }
        // Nothing stays staged for the next set on this thread.
        write_atomic(&a, b"after").unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"after");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_set_that_succeeds_is_renamed_whole_and_nested_sets_join_it() {
        let dir = scratch("set-ok");
        let (a, b) = (dir.join("a.csv"), dir.join("sub").join("b.json"));
        write_atomic(&a, b"old").unwrap();
        let n = all_or_none(|| {
            write_atomic(&a, b"first")?;
            write_atomic(&a, b"second")?;
            // Until the set is done the target keeps its old content.
            assert_eq!(std::fs::read(&a).unwrap(), b"old");
            all_or_none(|| write_json(&b, &[1, 2]))?;
            assert!(!b.exists(), "the nested set renamed before the outer one finished");
            Ok(7)
        })
        .unwrap();
        assert_eq!(n, 7);
        assert_eq!(std::fs::read(&a).unwrap(), b"second");
        // A failed part of a set: its files are dropped, the rest of the set is renamed.
        let (c, d) = (dir.join("c.csv"), dir.join("d.csv"));
        all_or_none(|| {
            write_atomic(&c, b"kept")?;
            let part: Result<()> = all_or_none(|| {
                write_atomic(&d, b"half a section")?;
                anyhow::bail!("section failed")
            });
            assert!(part.is_err() && !temp_path_for(&d).exists());
            Ok(())
        })
        .unwrap();
        assert_eq!(std::fs::read(&c).unwrap(), b"kept");
        assert!(!d.exists());
        // One target spelt two ways is one file of the set.
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let dotted = dir.join("sub").join("..").join("c.csv");
        all_or_none(|| {
            write_atomic(&c, b"first")?;
            write_atomic(&dotted, b"second")
        })
        .unwrap();
        assert_eq!(std::fs::read(&c).unwrap(), b"second");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "[\n  1,\n  2\n]\n");
        assert!(!temp_path_for(&a).exists() && !temp_path_for(&b).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
