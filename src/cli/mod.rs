//! One module per subcommand; each has an `Args` (clap) and a `run(Args) -> anyhow::Result<()>`.
//! [`output`] is how they all print: fallible, and quiet on a closed pipe.

pub(crate) mod camera;
pub(crate) mod circles;
pub(crate) mod emulate;
pub(crate) mod fuzzy;
pub(crate) mod lab;
pub(crate) mod output;
pub(crate) mod report;
pub(crate) mod reproduce;
pub(crate) mod robot;
pub(crate) mod servo;
pub(crate) mod track;
pub(crate) mod xidoobot;

/// Bad input (a bad flag value, an unreadable or invalid input file) as an error a subcommand
/// returns: `main` prints it and exits with code 2, as clap does for a bad flag, instead of the
/// 1 of a failure while working. Subcommands return it rather than calling `process::exit`.
#[derive(Debug)]
pub(crate) struct BadInput(pub(crate) String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// File extensions of the image formats the CLI reads (the `image` features the `cli` feature
/// enables), lower case: for subcommands that pick images out of a directory.
#[allow(dead_code)] // for `track --frames DIR` and other directory readers as they adopt it
pub(crate) const IMAGE_EXTENSIONS: &[&str] = &["png", "jpg", "jpeg", "bmp", "tif", "tiff"];

/// Whether `path` names an image the CLI can read, by its extension (any case).
#[allow(dead_code)]
pub(crate) fn is_image_path(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Exit code 2 for [`BadInput`] anywhere in the error's chain (under any context), 1 for
/// anything else.
pub(crate) fn exit_code(error: &anyhow::Error) -> u8 {
    if error.chain().any(|c| c.is::<BadInput>()) {
        2
    } else {
        1
    }
}
