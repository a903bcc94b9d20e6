//! `fmuResourceLocation`: a `file` URI (RFC 8089) of the unzipped `resources` folder.

use std::borrow::Cow;
use std::path::PathBuf;

use percent_encoding::percent_decode_str;

/// Turns `file:///abs/path`, `file://localhost/abs/path` or `file:/abs/path` into a path,
/// decoding `%XX` escapes. A bare absolute path is accepted as well, since some importers pass
/// one. Anything else is an error describing the problem.
pub fn resource_path(uri: &str) -> Result<PathBuf, String> {
    let path = if let Some(rest) = uri.strip_prefix("file:") {
        if let Some(authority_and_path) = rest.strip_prefix("//") {
            let slash = authority_and_path
                .find('/')
                .ok_or_else(|| format!("file URI {uri:?} has no path"))?;
            let (host, path) = authority_and_path.split_at(slash);
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(format!("file URI {uri:?} names the remote host {host:?}"));
            }
            path
        } else {
            rest
        }
    } else if uri.starts_with('/') {
        uri
    } else {
        return Err(format!("{uri:?} is not a file URI"));
    };
    if !path.starts_with('/') {
        return Err(format!("file URI {uri:?} has a relative path"));
    }
    percent_decode(path).map(PathBuf::from)
}

/// Decodes `%XX` escapes with `percent-encoding`; every `%` must start an escape of two hex
/// digits, and the result must be UTF-8.
fn percent_decode(text: &str) -> Result<String, String> {
    let bytes = text.as_bytes();
    let escapes_are_whole = bytes.iter().enumerate().all(|(i, &byte)| {
        byte != b'%'
            || bytes
                .get(i + 1..i + 3)
                .is_some_and(|hex| hex.iter().all(u8::is_ascii_hexdigit))
    });
    if !escapes_are_whole {
        return Err(format!("invalid percent escape in {text:?}"));
    }
    percent_decode_str(text)
        .decode_utf8()
        .map(Cow::into_owned)
        .map_err(|_| format!("{text:?} does not decode to UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::resource_path;
    use std::path::Path;

    #[test]
    fn accepts_the_usual_spellings() {
        for uri in [
            "file:///tmp/my%20fmu/resources",
            "file:/tmp/my%20fmu/resources",
            "file://localhost/tmp/my%20fmu/resources",
            "/tmp/my fmu/resources",
        ] {
            assert_eq!(
                resource_path(uri).as_deref(),
                Ok(Path::new("/tmp/my fmu/resources")),
                "{uri}"
            );
        }
    }

    #[test]
    fn rejects_what_is_no_local_path() {
        for uri in [
            "http://x/y",
            "file://server/share",
            "file:relative",
            "file:///a%2",
            "file:///a%zz",
            "file:///%ff",
        ] {
            assert!(resource_path(uri).is_err(), "{uri}");
        }
    }
}
