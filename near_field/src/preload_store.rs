//! Where a relaxed gravity preload is kept between runs.
//!
//! The solver crate relaxes the target and turns the relaxed state into
//! bytes and back (`gravity_preload`); where those bytes live is the
//! caller's choice, behind [`PreloadStore`]: the application keeps them in
//! a folder of files (`gravity.state_dir`), tests keep them in memory
//! ([`MemoryStore`]) or not at all ([`NoStore`]). This crate does no file
//! input or output of its own for the preload.
//!
//! Contract: a key is the config hash of `gravity_preload::preload_hash`
//! (hex digits only). `load` returns exactly the bytes of the last
//! successful `store` of that key, or `None`; a store that cannot keep a
//! state says why and the run goes on (it only costs the next run a new
//! relaxation). The bytes carry their own key and version, so a store
//! never has to judge them.

use std::collections::BTreeMap;

/// Keeps relaxed preload states under their config hash.
pub trait PreloadStore {
    /// Where the state of `key` is (or would be) kept, for the log and the
    /// run file.
    fn location(&self, key: &str) -> String;
    /// The bytes last stored under `key`; `Ok(None)` when there are none,
    /// `Err` (why) when there are some that cannot be read.
    fn load(&mut self, key: &str) -> Result<Option<Vec<u8>>, String>;
    /// Keep `bytes` under `key`: whole, or not at all (`Err`, why).
    fn store(&mut self, key: &str, bytes: &[u8]) -> Result<(), String>;
}

/// Keeps nothing: every run relaxes its target.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoStore;

impl PreloadStore for NoStore {
    fn location(&self, _key: &str) -> String {
        "(not kept)".into()
    }
    fn load(&mut self, _key: &str) -> Result<Option<Vec<u8>>, String> {
        Ok(None)
    }
    fn store(&mut self, _key: &str, _bytes: &[u8]) -> Result<(), String> {
        Ok(())
    }
}

/// Keeps the states in memory, for the life of the value (tests, and runs
/// of one target repeated in one process).
#[derive(Clone, Debug, Default)]
pub struct MemoryStore {
    /// The states by key.
    pub entries: BTreeMap<String, Vec<u8>>,
}

impl PreloadStore for MemoryStore {
    fn location(&self, key: &str) -> String {
        format!("memory:{key}")
    }
    fn load(&mut self, key: &str) -> Result<Option<Vec<u8>>, String> {
        Ok(self.entries.get(key).cloned())
    }
    fn store(&mut self, key: &str, bytes: &[u8]) -> Result<(), String> {
        self.entries.insert(key.to_string(), bytes.to_vec());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_store_returns_the_last_bytes_stored_under_a_key() {
        let mut s = MemoryStore::default();
        assert_eq!(s.load("ab").unwrap(), None);
        s.store("ab", b"one").unwrap();
        s.store("cd", b"other").unwrap();
        s.store("ab", b"two").unwrap();
        assert_eq!(s.load("ab").unwrap().as_deref(), Some(&b"two"[..]));
        assert_eq!(s.load("cd").unwrap().as_deref(), Some(&b"other"[..]));
    }

    #[test]
    fn no_store_never_returns_a_state() {
        let mut s = NoStore;
        s.store("ab", b"x").unwrap();
        assert_eq!(s.load("ab").unwrap(), None);
    }
}
