//! Output files written so that a failure never costs earlier results: paths checked before work starts, files staged and renamed into place when complete, and a manifest of what SeatLab wrote into a folder so its stale files (and nothing else) are removed when it writes there again.

use std::collections::BTreeSet;
use std::io;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Name of the manifest SeatLab keeps in each output folder.
pub const MANIFEST: &str = ".seatlab-outputs";

/// Suffix of a recording still being written (renamed to its name when the run ends).
pub const PARTIAL_SUFFIX: &str = ".partial";

static SERIAL: AtomicUsize = AtomicUsize::new(0);

fn unique_suffix() -> String {
    format!("{}-{}", std::process::id(), SERIAL.fetch_add(1, Ordering::Relaxed))
}

/// Whether `dir` can hold new files: created if missing, then a probe file created and removed.
pub fn check_dir(dir: &Path) -> io::Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(io::Error::new(io::ErrorKind::AlreadyExists, "exists and is not a folder"));
    }
    std::fs::create_dir_all(dir)?;
    let probe = dir.join(format!(".seatlab-probe-{}", unique_suffix()));
    std::fs::write(&probe, b"")?;
    std::fs::remove_file(&probe)
}

/// Whether a file can be written at `path`: not a folder, and its folder can hold new files.
pub fn check_file(path: &Path) -> io::Result<()> {
    if path.is_dir() {
        return Err(io::Error::new(io::ErrorKind::AlreadyExists, "is a folder"));
    }
    if path.file_name().is_none() {
        return Err(io::Error::new(io::ErrorKind::InvalidInput, "names no file"));
    }
    check_dir(parent_of(path))
}

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `bytes` to `path` through a temporary file beside it, renamed into place: `path`
/// holds either its old content or all of the new.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let name = path.file_name().ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "names no file"))?;
    let tmp = parent_of(path).join(format!(".{}.tmp-{}", name.to_string_lossy(), unique_suffix()));
    let result = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// A relative path safe to join to an output folder (no `..`, not absolute).
fn is_safe_relative(rel: &str) -> bool {
    let p = Path::new(rel);
    !rel.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)))
}

/// The files a manifest lists (those that are safe relative paths).
pub fn read_manifest(dir: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(dir.join(MANIFEST))
        .map(|t| t.lines().map(str::trim).filter(|l| is_safe_relative(l)).map(str::to_owned).collect())
        .unwrap_or_default()
}

/// A set of files for one output folder, written first into a staging folder inside it and
/// moved into place by [`Staging::commit`]. Dropped without a commit, it leaves the folder as
/// it was.
#[derive(Debug)]
pub struct Staging {
    dest: PathBuf,
    stage: PathBuf,
    files: BTreeSet<String>,
    committed: bool,
}

impl Staging {
    /// Opens `dest` (created if missing) for a new set of outputs.
    pub fn new(dest: &Path) -> io::Result<Self> {
        check_dir(dest)?;
        let stage = dest.join(format!(".seatlab-staging-{}", unique_suffix()));
        std::fs::create_dir_all(&stage)?;
        Ok(Self { dest: dest.to_owned(), stage, files: BTreeSet::new(), committed: false })
    }

    /// The destination folder.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// The staging folder (for writers that fill a folder; see [`Staging::adopt_all`]).
    pub fn stage_dir(&self) -> &Path {
        &self.stage
    }

    /// Where to write output `rel` (a relative path such as `runs/run_0001.mcap`) now; it is
    /// moved to `dest/rel` by the commit.
    pub fn file(&mut self, rel: &str) -> io::Result<PathBuf> {
        if !is_safe_relative(rel) {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("`{rel}` is not a relative file name")));
        }
        let p = self.stage.join(rel);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)?;
        }
        self.files.insert(rel.to_owned());
        Ok(p)
    }

    /// Takes every file found in the staging folder into the set.
    pub fn adopt_all(&mut self) -> io::Result<()> {
        fn walk(root: &Path, dir: &Path, out: &mut BTreeSet<String>) -> io::Result<()> {
            for e in std::fs::read_dir(dir)? {
                let p = e?.path();
                if p.is_dir() {
                    walk(root, &p, out)?;
                } else if let Ok(rel) = p.strip_prefix(root) {
                    let parts: Vec<String> =
                        rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
                    out.insert(parts.join("/"));
                }
            }
            Ok(())
        }
        let stage = self.stage.clone();
        walk(&stage, &stage, &mut self.files)
    }

    /// Moves every staged file into place, removes the files an earlier write listed that this
    /// one did not write, and writes the new manifest.
    pub fn commit(mut self) -> io::Result<()> {
        let old = read_manifest(&self.dest);
        for rel in &self.files {
            let from = self.stage.join(rel);
            if !from.exists() {
                continue;
            }
            let to = self.dest.join(rel);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent)?;
            }
            std::fs::rename(&from, &to)?;
        }
        for rel in old.difference(&self.files) {
            let p = self.dest.join(rel);
            if p.is_file() {
                std::fs::remove_file(&p)?;
            }
        }
        let mut text = String::new();
        for rel in &self.files {
            text.push_str(rel);
            text.push('\n');
        }
        write_atomic(&self.dest.join(MANIFEST), text.as_bytes())?;
        self.committed = true;
        let _ = std::fs::remove_dir_all(&self.stage);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}

/// The path a recording is written at until it is complete: `run.mcap` → `run.mcap.partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(PARTIAL_SUFFIX);
    PathBuf::from(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("seatlab-outputs-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_second_write_removes_only_its_own_stale_files() {
        let d = tmp("stale");
        let mut s = Staging::new(&d).unwrap_or_else(|e| panic!("{e}"));
        for rel in ["a.csv", "runs/r1.mcap", "runs/r2.mcap"] {
            std::fs::write(s.file(rel).unwrap_or_else(|e| panic!("{e}")), rel).unwrap_or_else(|e| panic!("{e}"));
        }
        s.commit().unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(d.join("mine.txt"), "user's").unwrap_or_else(|e| panic!("{e}"));
        let mut s = Staging::new(&d).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(s.file("runs/r1.mcap").unwrap_or_else(|e| panic!("{e}")), "new")
            .unwrap_or_else(|e| panic!("{e}"));
        s.commit().unwrap_or_else(|e| panic!("{e}"));
        assert!(!d.join("a.csv").exists() && !d.join("runs/r2.mcap").exists());
        assert_eq!(std::fs::read_to_string(d.join("runs/r1.mcap")).unwrap_or_default(), "new");
        assert!(d.join("mine.txt").exists(), "files SeatLab did not write are left alone");
    }

    #[test]
    fn an_uncommitted_set_leaves_the_folder_as_it_was() {
        let d = tmp("abort");
        std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(d.join("a.csv"), "old").unwrap_or_else(|e| panic!("{e}"));
        {
            let mut s = Staging::new(&d).unwrap_or_else(|e| panic!("{e}"));
            std::fs::write(s.file("a.csv").unwrap_or_else(|e| panic!("{e}")), "new").unwrap_or_else(|e| panic!("{e}"));
        }
        assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap_or_default(), "old");
        let left: Vec<_> = std::fs::read_dir(&d).map(|r| r.count()).into_iter().collect();
        assert_eq!(left, [1], "no staging folder left behind");
    }

    #[test]
    fn a_manifest_cannot_point_outside_its_folder() {
        assert!(!is_safe_relative("../x") && !is_safe_relative("/etc/passwd") && is_safe_relative("runs/a.mcap"));
    }
}
