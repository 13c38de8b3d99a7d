//! The gravity preload's states kept as files: `<gravity.state_dir>/
//! preload-<hash>.bin`, one per relaxed target (the solver encodes and
//! decodes them; `near_field::preload_store` says what a store promises).
//!
//! A missing file is no state (the run relaxes and writes one); a file that
//! exists and cannot be read is reported in the run's log and relaxed
//! around. Files are written whole or not at all
//! ([`crate::atomic_file::write_atomic`]), so a run cut off while writing
//! leaves the previous state or none, never half of one.

use near_field::preload_store::PreloadStore;
use std::path::PathBuf;

/// A folder of relaxed preload states.
#[derive(Clone, Debug)]
pub struct PreloadFiles {
    /// The folder (`gravity.state_dir`), created on the first write.
    pub dir: PathBuf,
}

impl PreloadFiles {
    /// The states of folder `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> PreloadFiles {
        PreloadFiles { dir: dir.into() }
    }

    /// The file of `key`.
    pub fn path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("preload-{key}.bin"))
    }
}

impl PreloadStore for PreloadFiles {
    fn location(&self, key: &str) -> String {
        self.path(key).display().to_string()
    }

    fn load(&mut self, key: &str) -> Result<Option<Vec<u8>>, String> {
        match std::fs::read(self.path(key)) {
            Ok(b) => Ok(Some(b)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e.to_string()),
        }
    }

    fn store(&mut self, key: &str, bytes: &[u8]) -> Result<(), String> {
        std::fs::create_dir_all(&self.dir)
            .map_err(|e| format!("cannot create {}: {e}", self.dir.display()))?;
        crate::atomic_file::write_atomic(&self.path(key), bytes).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stored_state_is_read_back_and_a_missing_one_is_none() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = PreloadFiles::new(dir.path().join("states"));
        assert_eq!(s.load("0a1b").unwrap(), None);
        s.store("0a1b", b"relaxed").unwrap();
        assert!(s.path("0a1b").ends_with("states/preload-0a1b.bin"));
        assert_eq!(s.load("0a1b").unwrap().as_deref(), Some(&b"relaxed"[..]));
    }

    #[test]
    fn an_unreadable_state_is_an_error_not_a_missing_one() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = PreloadFiles::new(dir.path());
        // A folder where the file should be cannot be read as one.
        std::fs::create_dir_all(s.path("ff")).unwrap();
        assert!(s.load("ff").is_err());
    }
}
