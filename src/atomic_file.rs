//! Whole-or-nothing file writes: a reader (or a run cut off half-way) never
//! sees a file that looks complete and is not.

use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically: into a temporary file beside it
/// (`<name>.<pid>-<call>.partial`, the project's `.partial` convention),
/// flushed to disk, then renamed over `path`. The temporary name is unique to the process and the call, so two
/// writers of one path (two runs of one target in one process, or in two
/// processes) never write into each other's temporary file; the last
/// rename wins with a whole file either way. On an error the temporary file
/// is removed, `path` is left as it was, and the error names `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static CALLS: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let call = CALLS.fetch_add(1, Ordering::Relaxed);
    let tmp = path.with_file_name(format!("{name}.{}-{call}.partial", std::process::id()));
    let attempt = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    };
    attempt().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        std::io::Error::new(e.kind(), format!("cannot write {}: {e}", path.display()))
    })
}

#[cfg(test)]
mod tests {
    use super::write_atomic;

    /// Writers racing on one file: every write succeeds and the file is
    /// always one writer's whole content. With a temporary name per process
    /// only, the writers shared one temporary file: a rename found it gone
    /// (an error) or moved another writer's half-written bytes.
    #[test]
    fn concurrent_writers_of_one_file_each_write_a_whole_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("preload-test.bin");
        let len = 1 << 16;
        std::thread::scope(|sc| {
            for k in 0..8u8 {
                let path = &path;
                sc.spawn(move || {
                    for _ in 0..20 {
                        write_atomic(path, &vec![k; len]).expect("every write succeeds");
                    }
                });
            }
        });
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes.len(), len);
        assert!(bytes.iter().all(|&b| b == bytes[0]), "mixed content");
        let leftovers: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name() != "preload-test.bin")
            .collect();
        assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    }

    #[test]
    fn a_failed_write_names_the_file_and_leaves_nothing() {
        // The rename fails (the path is a folder holding a file), after the
        // temporary file was written: it must be gone.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.bin");
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("inside"), b"keep").unwrap();
        let e = write_atomic(&path, b"abc").unwrap_err();
        assert!(e.to_string().contains("x.bin"), "{e}");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["x.bin"], "temporary file left");
        assert_eq!(std::fs::read(path.join("inside")).unwrap(), b"keep");
    }
}
