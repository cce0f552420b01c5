//! fmuResourceLocation → a directory. RFC 3986 `file:` URIs in the forms importers really send
//! (`file:///p`, `file:/p`, `file://localhost/p`, percent-encoded), NULL (libcosim) and "" (some
//! standalone runners). Without a usable URI the adapter falls back to `<fmu>/resources` located
//! from the shared library's own path (binaries/<platform>/<id>.so → ../../resources).

use std::path::PathBuf;

/// Decode `%XX` escapes. Invalid escapes are an error rather than guessed at.
pub fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b.get(i + 1..i + 3).ok_or_else(|| format!("truncated percent escape in '{s}'"))?;
            let h = std::str::from_utf8(hex).ok().and_then(|h| u8::from_str_radix(h, 16).ok());
            out.push(h.ok_or_else(|| format!("invalid percent escape in '{s}'"))?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("'{s}' does not decode to UTF-8"))
}

/// Parse a resource-location URI. `Ok(None)` means "not given" (NULL or empty).
pub fn resource_dir_from_uri(uri: Option<&str>) -> Result<Option<PathBuf>, String> {
    let Some(uri) = uri.map(str::trim) else { return Ok(None) };
    if uri.is_empty() {
        return Ok(None);
    }
    let lower = uri.to_ascii_lowercase();
    let path = if let Some(rest) = lower.strip_prefix("file:").map(|_| &uri[5..]) {
        if let Some(after) = rest.strip_prefix("//") {
            // authority form: file://host/path; only an empty host or localhost is local.
            let slash = after.find('/').unwrap_or(after.len());
            let host = &after[..slash];
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(format!("resource URI '{uri}' names a remote host '{host}'"));
            }
            after[slash..].to_string()
        } else {
            rest.to_string()
        }
    } else if uri.contains("://") {
        return Err(format!("resource URI '{uri}' is not a file: URI"));
    } else {
        // A bare path: not a URI, but some importers pass one; accept it as is.
        uri.to_string()
    };
    let decoded = percent_decode(&path)?;
    if decoded.is_empty() {
        return Err(format!("resource URI '{uri}' has no path"));
    }
    Ok(Some(PathBuf::from(decoded)))
}

/// `<unzipped fmu>/resources` located from the path of the shared object containing the code
/// address `addr` (an address only: dladdr looks it up in the loader's tables, nothing reads it).
pub fn resource_dir_from_library(addr: usize) -> Option<PathBuf> {
    let mut info = libc::Dl_info {
        dli_fname: std::ptr::null(),
        dli_fbase: std::ptr::null_mut(),
        dli_sname: std::ptr::null(),
        dli_saddr: std::ptr::null_mut(),
    };
    // SAFETY: dladdr only reads the loader's tables; `info` is a valid out-pointer.
    let ok = unsafe { libc::dladdr(addr as *const libc::c_void, &mut info) };
    if ok == 0 || info.dli_fname.is_null() {
        return None;
    }
    // SAFETY: dli_fname is a NUL-terminated path owned by the loader.
    let lib = unsafe { std::ffi::CStr::from_ptr(info.dli_fname) }.to_str().ok()?;
    let lib = std::fs::canonicalize(lib).ok()?;
    let dir = lib.parent()?.parent()?.parent()?.join("resources");
    dir.is_dir().then_some(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_forms() {
        let p = |s| resource_dir_from_uri(Some(s)).unwrap().unwrap();
        assert_eq!(p("file:///tmp/a%20b/resources"), PathBuf::from("/tmp/a b/resources"));
        assert_eq!(p("file:/tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(p("file://localhost/tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(p("FILE:///tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(p("/tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(resource_dir_from_uri(None).unwrap(), None);
        assert_eq!(resource_dir_from_uri(Some("")).unwrap(), None);
        assert!(resource_dir_from_uri(Some("file://remote/x")).is_err());
        assert!(resource_dir_from_uri(Some("http://x/y")).is_err());
        assert!(resource_dir_from_uri(Some("file:///bad%zz")).is_err());
    }
}
