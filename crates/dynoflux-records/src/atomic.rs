//! Writing a whole file so that no reader ever sees half of it: the bytes go
//! to a temporary file beside the target (same folder, so the same file
//! system), which is synced and then renamed over the target. A crash leaves
//! either the old file or the new one, and at most a stray temporary file.

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` through the temporary file `.<name>.tmp<pid>`
/// in the same folder, synced to disk, then renamed over `path`. The folder
/// must exist. On failure the temporary file is removed and `path` is
/// untouched.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("dynoflux-records-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let file = dir.join("a.txt");
/// dynoflux_records::write_atomic(&file, b"one").unwrap();
/// dynoflux_records::write_atomic(&file, b"two").unwrap();
/// assert_eq!(std::fs::read(&file).unwrap(), b"two");
/// assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no temporary file is left");
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_path(path)?;
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// `.<name>.tmp<pid>` beside `path`: hidden, and distinct per process.
fn temporary_path(path: &Path) -> std::io::Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, format!("{} is not a file path", path.display()))
    })?;
    let mut tmp = std::ffi::OsString::from(".");
    tmp.push(name);
    tmp.push(format!(".tmp{}", std::process::id()));
    Ok(path.with_file_name(tmp))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_target_alone() {
        let dir = std::env::temp_dir().join(format!("dynoflux-records-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("keep.txt");
        write_atomic(&target, b"old").unwrap();
        // Renaming a file over a non-empty folder fails: the write must not
        // leave its temporary file behind.
        let blocked = dir.join("blocked");
        std::fs::create_dir_all(blocked.join("inside")).unwrap();
        assert!(write_atomic(&blocked, b"new").is_err());
        let names: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        assert_eq!(names.len(), 2, "{names:?}");
        assert_eq!(std::fs::read(&target).unwrap(), b"old");
        assert!(write_atomic(Path::new("/"), b"x").is_err(), "a path without a file name is refused");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
