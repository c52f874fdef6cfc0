//! A glTF file's buffers: the GLB's binary chunk, files beside it, and `data:` URIs, read by the
//! crate itself so that `gltf`'s `import` (and the image codecs it brings) stays off.

use super::super::files::Files;
use super::super::load_error;
use crate::error::Result;

/// Every buffer's bytes, in the document's order, each at least as long as the document says;
/// a buffer in a file of its own is read no further than that (and only if the file lies where
/// a scene file may reach, [`Files::resolve`]).
pub(super) fn load_buffers(
    files: &Files<'_>,
    document: &::gltf::Document,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>> {
    let path = files.path();
    document
        .buffers()
        .map(|buffer| {
            let bytes = match buffer.source() {
                // Only the first buffer may be the binary chunk; it is moved, not copied.
                ::gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                    load_error(
                        path,
                        format!(
                            "buffer {} is the GLB binary chunk, which the file lacks",
                            buffer.index()
                        ),
                    )
                })?,
                ::gltf::buffer::Source::Uri(uri) => match uri.strip_prefix("data:") {
                    Some(data) => {
                        let bytes = decode_data_uri(data).ok_or_else(|| {
                            load_error(
                                path,
                                format!(
                                    "buffer {}'s data URI is not base64 data (data:...;base64,...)",
                                    buffer.index()
                                ),
                            )
                        })?;
                        files.charge_bytes(bytes.len())?;
                        bytes
                    }
                    None => {
                        let name = percent_decode(uri).ok_or_else(|| {
                            load_error(path, format!("buffer URI {uri:?} is not valid"))
                        })?;
                        let file =
                            files.resolve(&format!("buffer {}'s URI", buffer.index()), &name)?;
                        files.read_named(&file, Some(buffer.length() as u64))?
                    }
                },
            };
            if bytes.len() < buffer.length() {
                return Err(load_error(
                    path,
                    format!(
                        "buffer {} has {} bytes; the file says {}",
                        buffer.index(),
                        bytes.len(),
                        buffer.length()
                    ),
                ));
            }
            Ok(bytes)
        })
        .collect()
}

/// The bytes of a `data:` URI's part after `data:` (`[mime];base64,<data>`).
fn decode_data_uri(data: &str) -> Option<Vec<u8>> {
    let (header, payload) = data.split_once(',')?;
    header.ends_with(";base64").then(|| base64(payload))?
}

/// Standard base64 (RFC 4648, `+` and `/`, padding optional), or `None` for any other character.
fn base64(text: &str) -> Option<Vec<u8>> {
    let text = text.trim_end_matches('=');
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    let (mut bits, mut count) = (0u32, 0u32);
    for c in text.bytes() {
        let value = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        };
        bits = (bits << 6) | u32::from(value);
        count += 6;
        if count >= 8 {
            count -= 8;
            out.push((bits >> count) as u8);
            bits &= (1 << count) - 1;
        }
    }
    Some(out)
}

/// A relative URI's path with its `%XX` escapes decoded, or `None` for a bad escape or a path
/// that is not UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_the_standard_alphabet_with_and_without_padding() {
        assert_eq!(base64("TWFu").unwrap(), b"Man");
        assert_eq!(base64("TWE=").unwrap(), b"Ma");
        assert_eq!(base64("TQ==").unwrap(), b"M");
        assert_eq!(base64("TQ").unwrap(), b"M");
        assert_eq!(base64("").unwrap(), b"");
        assert_eq!(base64("+/8=").unwrap(), [0xfb, 0xff]);
        assert!(base64("TW*u").is_none());
        assert_eq!(
            decode_data_uri("application/octet-stream;base64,AAECAw==").unwrap(),
            [0, 1, 2, 3]
        );
        assert!(decode_data_uri("text/plain,hello").is_none());
    }

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decode("my%20box.bin").unwrap(), "my box.bin");
        assert_eq!(percent_decode("plain.bin").unwrap(), "plain.bin");
        assert!(percent_decode("bad%2").is_none());
        assert!(percent_decode("bad%zz").is_none());
    }
}
