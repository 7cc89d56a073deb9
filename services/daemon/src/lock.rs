//! The data-directory lock: one daemon (or one `touchline retrain` run) per data directory,
//! so exactly one process runs jobs. An exclusive `flock` on `daemon.lock`, which the kernel
//! releases however the process dies (`kill -9` included).

use rustix::fs::FlockOperation;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use touchline_app::error::AppError;

/// The lock file inside the data directory.
pub const LOCK_FILE: &str = "daemon.lock";

/// A held data-directory lock; dropping it releases the lock.
#[derive(Debug)]
pub struct DataDirLock {
    _file: File,
    path: PathBuf,
}

impl DataDirLock {
    /// Takes the lock of `data_dir` (creating the directory), or says who holds it.
    pub fn acquire(data_dir: &Path) -> Result<DataDirLock, AppError> {
        std::fs::create_dir_all(data_dir).map_err(AppError::io(data_dir))?;
        let path = data_dir.join(LOCK_FILE);
        let mut file = File::options()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&path)
            .map_err(AppError::io(&path))?;
        match rustix::fs::flock(&file, FlockOperation::NonBlockingLockExclusive) {
            Ok(()) => {}
            Err(e) if e == rustix::io::Errno::WOULDBLOCK => {
                let holder = std::fs::read_to_string(&path).unwrap_or_default();
                return Err(AppError::Conflict(format!(
                    "{} is locked by another touchline process (pid {}): one daemon per data directory",
                    path.display(),
                    holder.trim()
                )));
            }
            Err(e) => return Err(AppError::io(&path)(e.into())),
        }
        file.set_len(0).map_err(AppError::io(&path))?;
        write!(file, "{}", std::process::id()).map_err(AppError::io(&path))?;
        Ok(DataDirLock { _file: file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
