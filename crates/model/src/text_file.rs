//! Reading the user's text files (the config, a survey CSV) without trusting
//! them: at most a size cap (a path such as `/dev/zero` must not be read
//! forever), UTF-8 checked, a leading UTF-8 byte-order mark dropped
//! (spreadsheet programs write one).

use std::io::Read;
use std::path::Path;

/// Largest config file read, bytes (the shipped ones are a few kB).
pub const MAX_CONFIG_BYTES: u64 = 16 << 20;

/// Largest survey CSV read, bytes (a station every metre of a 10 km well is
/// about 300 kB).
pub const MAX_SURVEY_BYTES: u64 = 64 << 20;

/// The text of `path`, or why not (the caller names the file).
pub fn read_text(path: &Path, limit: u64) -> Result<String, String> {
    let file = std::fs::File::open(path).map_err(|e| io_reason(&e))?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| io_reason(&e))?;
    if bytes.len() as u64 > limit {
        return Err(format!("larger than {} MiB; this is not a text file of the kind expected", limit >> 20));
    }
    let text = String::from_utf8(bytes)
        .map_err(|e| format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()))?;
    Ok(strip_bom(&text).to_string())
}

/// Why a file could not be read, in a few words (the OS's text without its
/// "(os error N)").
fn io_reason(error: &std::io::Error) -> String {
    match error.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        std::io::ErrorKind::IsADirectory => "is a directory".into(),
        _ => error.to_string(),
    }
}

/// `text` without a leading UTF-8 byte-order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// The text of a config file, capped at [`MAX_CONFIG_BYTES`].
pub fn read_config_text(path: &Path) -> Result<String, crate::ConfigError> {
    read_text(path, MAX_CONFIG_BYTES)
        .map_err(|reason| crate::ConfigError::Read { path: path.display().to_string(), reason })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_endless_file_is_refused_at_the_cap() {
        // /dev/zero never ends: the read stops at the cap plus one byte.
        let err = read_text(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(err.contains("larger than 1 MiB"), "{err}");
    }

    #[test]
    fn a_byte_order_mark_is_dropped_and_binary_refused() {
        let dir = std::env::temp_dir().join(format!("bitbounce-text-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bom = dir.join("bom.csv");
        std::fs::write(&bom, b"\xef\xbb\xbfmd_m,inc_deg\n").unwrap();
        assert_eq!(read_text(&bom, 100).unwrap(), "md_m,inc_deg\n");
        let binary = dir.join("binary");
        std::fs::write(&binary, b"ab\xff\xfe").unwrap();
        assert!(read_text(&binary, 100).unwrap_err().contains("offset 2"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
