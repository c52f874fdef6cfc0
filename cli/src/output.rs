//! The lightmaps written: one file per receiver in the output folder, named after the receiver
//! (made safe for a file name, numbered where names repeat), through the crate's own savers.

use std::fs;
use std::path::PathBuf;

use caustics::bake::{CausticTexture, ToneMap};

use crate::config::{Config, Format};
use crate::failure::Failure;

/// The quantile of the brightest receiver's texels that the automatic PNG exposure maps to white.
const PNG_WHITE_QUANTILE: f32 = 0.99;

/// `name` as a file stem: letters, digits, `-`, `_` and `.` kept, anything else `_`; never
/// empty, hidden or a relative folder.
pub fn file_stem(name: &str) -> String {
    let safe: String = name
        .chars()
        .map(
            |c| match c.is_alphanumeric() || matches!(c, '-' | '_' | '.') {
                true => c,
                false => '_',
            },
        )
        .collect();
    match safe.trim_start_matches('.') {
        "" => "receiver".to_owned(),
        s if s.len() < safe.len() => format!("_{s}"),
        _ => safe,
    }
}

/// The file of each receiver: `out/<stem>.<ext>`, a repeated stem numbered `-2`, `-3`, ...
pub fn file_names(config: &Config, names: &[String]) -> Vec<PathBuf> {
    let mut taken: Vec<String> = Vec::new();
    names
        .iter()
        .map(|name| {
            let stem = file_stem(name);
            let mut unique = stem.clone();
            let mut n = 1;
            while taken.iter().any(|t| t.eq_ignore_ascii_case(&unique)) {
                n += 1;
                unique = format!("{stem}-{n}");
            }
            taken.push(unique.clone());
            config
                .out
                .join(format!("{unique}.{}", config.format.extension()))
        })
        .collect()
}

/// Writes each texture to its file, in the config's format; returns the files.
pub fn save(
    config: &Config,
    names: &[String],
    textures: &[CausticTexture],
) -> Result<Vec<PathBuf>, Failure> {
    fs::create_dir_all(&config.out).map_err(|error| Failure::Write {
        path: config.out.clone(),
        error,
    })?;
    let exposure = config.exposure.unwrap_or_else(|| {
        textures
            .iter()
            .map(|t| t.exposure_for_quantile(PNG_WHITE_QUANTILE))
            .fold(f32::MAX, f32::min)
    });
    let files = file_names(config, names);
    for (texture, path) in textures.iter().zip(&files) {
        match config.format {
            Format::Exr => texture.save_exr(path)?,
            Format::Hdr => texture.save_hdr(path)?,
            Format::Png => texture.save_png(path, ToneMap::Linear { exposure })?,
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_safe_distinct_file_names() {
        assert_eq!(file_stem("Table"), "Table");
        assert_eq!(file_stem("Glass/Top [1]"), "Glass_Top__1_");
        assert_eq!(file_stem(".."), "receiver");
        assert_eq!(file_stem(".hidden"), "_hidden");
        assert_eq!(file_stem(""), "receiver");
        let config = Config::default();
        let names = ["Wall", "Wall", "wall", "a/b"].map(String::from);
        let files = file_names(&config, &names);
        let shown: Vec<_> = files
            .iter()
            .map(|f| f.file_name().unwrap().to_str().unwrap())
            .collect();
        assert_eq!(shown, ["Wall.exr", "Wall-2.exr", "wall-3.exr", "a_b.exr"]);
        assert!(
            files
                .iter()
                .all(|f| f.parent() == Some(config.out.as_path()))
        );
    }
}
