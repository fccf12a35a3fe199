//! # Reading the files a run is given, bounded
//!
//! Owns the one way gearchaos reads a file it did not just write: study
//! files and their `extends` bases, shard files, `--from-search` files,
//! checkpoint journals, result files the report or a merge reads, and the
//! head of a report file. The path must be a regular file (a FIFO, device
//! or folder is refused from its metadata before it is opened, so nothing
//! hangs on a pipe or reads `/dev/zero` without end), and at most a stated
//! number of bytes is read ([`read_bounded`]), or only the first bytes
//! ([`read_head`]).

use std::io::Read as _;
use std::path::Path;

/// Largest result, shard, search or journal file read: 1 GiB, far above
/// what the largest run the memory check lets through writes.
pub const MAX_RESULT_BYTES: u64 = 1 << 30;

/// Why a file was not read.
#[derive(Debug)]
pub enum ReadFileError {
    /// Opening or reading failed (missing, no permission, ...).
    Io(std::io::Error),
    /// Not a regular file: what it is (`a folder`, `a FIFO (named pipe)`,
    /// `a device`, ...).
    NotRegular(&'static str),
    /// Larger than the bound: at least this many bytes.
    TooLarge(u64),
}

impl ReadFileError {
    /// Whether the file is missing.
    pub fn not_found(&self) -> bool {
        matches!(self, ReadFileError::Io(e) if e.kind() == std::io::ErrorKind::NotFound)
    }

    /// A one-line message: what is wrong and `accepted` (e.g. `a regular
    /// file of at most 1 GiB`).
    pub fn message(&self, accepted: &str) -> String {
        match self {
            ReadFileError::Io(e) => format!("cannot be read: {e}"),
            ReadFileError::NotRegular(what) => format!("is {what}; accepted: {accepted}"),
            ReadFileError::TooLarge(n) => format!("has {n} bytes or more; accepted: {accepted}"),
        }
    }
}

/// What a file that is not regular is, for messages.
fn kind_of(m: &std::fs::Metadata) -> &'static str {
    let ft = m.file_type();
    if ft.is_dir() {
        "a folder"
    } else if is_fifo(&ft) {
        "a FIFO (named pipe)"
    } else if is_device(&ft) {
        "a device"
    } else {
        "not a regular file"
    }
}

/// `path` opened for reading, checked to be a regular file before it is
/// opened (so a FIFO is never opened) and after (it may have been
/// replaced between the two looks); with its length.
fn open_regular(path: &Path) -> Result<(std::fs::File, u64), ReadFileError> {
    let meta = std::fs::metadata(path).map_err(ReadFileError::Io)?;
    if !meta.is_file() {
        return Err(ReadFileError::NotRegular(kind_of(&meta)));
    }
    let file = std::fs::File::open(path).map_err(ReadFileError::Io)?;
    let meta = file.metadata().map_err(ReadFileError::Io)?;
    if !meta.is_file() {
        return Err(ReadFileError::NotRegular(kind_of(&meta)));
    }
    Ok((file, meta.len()))
}

/// The bytes of regular file `path`, of at most `max` bytes (a larger
/// file is refused, also one that grows while it is read).
pub fn read_bounded(path: &Path, max: u64) -> Result<Vec<u8>, ReadFileError> {
    let (file, len) = open_regular(path)?;
    if len > max {
        return Err(ReadFileError::TooLarge(len));
    }
    let mut bytes = Vec::new();
    file.take(max.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(ReadFileError::Io)?;
    if bytes.len() as u64 > max {
        return Err(ReadFileError::TooLarge(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The first (at most) `n` bytes of regular file `path`.
pub fn read_head(path: &Path, n: u64) -> Result<Vec<u8>, ReadFileError> {
    let (file, _) = open_regular(path)?;
    let mut bytes = Vec::new();
    file.take(n)
        .read_to_end(&mut bytes)
        .map_err(ReadFileError::Io)?;
    Ok(bytes)
}

/// The text of regular file `path` in UTF-8, of at most `max` bytes.
pub fn read_text_bounded(path: &Path, max: u64) -> Result<String, ReadFileError> {
    String::from_utf8(read_bounded(path, max)?).map_err(|_| {
        ReadFileError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        ))
    })
}

#[cfg(unix)]
fn is_fifo(ft: &std::fs::FileType) -> bool {
    use std::os::unix::fs::FileTypeExt as _;
    ft.is_fifo()
}

#[cfg(not(unix))]
fn is_fifo(_: &std::fs::FileType) -> bool {
    false
}

#[cfg(unix)]
fn is_device(ft: &std::fs::FileType) -> bool {
    use std::os::unix::fs::FileTypeExt as _;
    ft.is_char_device() || ft.is_block_device()
}

#[cfg(not(unix))]
fn is_device(_: &std::fs::FileType) -> bool {
    false
}
