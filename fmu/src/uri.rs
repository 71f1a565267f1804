//! Resolution of `fmuResourceLocation` (a file URI, RFC 8089) to a directory path.

use std::ffi::OsString;
use std::os::unix::ffi::OsStringExt;
use std::path::PathBuf;

/// Resolves `file:///dir`, `file://localhost/dir` or `file:/dir` (with percent escapes) to an
/// existing directory. The error says what is wrong with the URI.
pub fn resource_directory(uri: &str) -> Result<PathBuf, String> {
    let rest = uri.strip_prefix("file:").ok_or_else(|| {
        format!("fmuResourceLocation {uri:?} is not a file URI (allowed: file:///path or file:/path)")
    })?;
    let path = if let Some(authority_and_path) = rest.strip_prefix("//") {
        // file://host/path: only an empty host or localhost is this machine.
        let slash = authority_and_path.find('/').unwrap_or(authority_and_path.len());
        let host = &authority_and_path[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "fmuResourceLocation {uri:?} names the remote host {host:?} (allowed: an empty host or localhost)"
            ));
        }
        &authority_and_path[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("fmuResourceLocation {uri:?} has no absolute path"));
    }
    let bytes = percent_decode(path).map_err(|e| format!("fmuResourceLocation {uri:?}: {e}"))?;
    let dir = PathBuf::from(OsString::from_vec(bytes));
    if !dir.is_dir() {
        return Err(format!(
            "fmuResourceLocation {uri:?} resolves to {}, which is not a directory",
            dir.display()
        ));
    }
    Ok(dir)
}

/// Decodes `%XX` escapes; a `%` not followed by two hex digits is an error.
fn percent_decode(text: &str) -> Result<Vec<u8>, String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                Some(b) => out.push(b),
                None => return Err(format!("invalid percent escape at byte {i} (allowed: %XX, X hex)")),
            }
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_file_uri_form_names_the_same_directory() {
        let dir = std::env::temp_dir().join("grinding contact%uri");
        std::fs::create_dir_all(&dir).expect("temp dir");
        let p = dir.to_str().expect("utf-8 temp dir");
        let escaped = p.replace('%', "%25").replace(' ', "%20");
        for uri in
            [format!("file://{escaped}"), format!("file://localhost{escaped}/"), format!("file:{escaped}")]
        {
            let got = resource_directory(&uri).unwrap_or_else(|e| panic!("{uri}: {e}"));
            assert_eq!(got.canonicalize().ok(), dir.canonicalize().ok(), "{uri}");
        }
    }

    #[test]
    fn malformed_or_foreign_uris_are_refused_with_a_reason() {
        for uri in
            ["http://x/y", "file://server/share", "file:relative", "file:///tmp/%zz", "file:///no/such/dir"]
        {
            let e = resource_directory(uri).expect_err(uri);
            assert!(e.contains("fmuResourceLocation"), "{e}");
        }
    }
}
