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

/// `anyhow::bail!` for bad input: returns a [`BadInput`] with the formatted message, so the
/// subcommand exits with code 2.
macro_rules! bad_input {
    ($($arg:tt)*) => {
        return Err($crate::cli::BadInput(format!($($arg)*)).into())
    };
}
pub(crate) use bad_input;

/// Checks, before a long run, that the file `path` can be created where it is named: its folder
/// exists. A run that has worked for minutes must not end on a typo in `-o`.
pub(crate) fn check_output_folder(flag: &str, path: &std::path::Path) -> anyhow::Result<()> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    if !folder.is_dir() {
        bad_input!(
            "{flag} {}: the folder {} does not exist",
            path.display(),
            folder.display()
        );
    }
    if path.is_dir() {
        bad_input!("{flag} {}: is a folder, not a file", path.display());
    }
    Ok(())
}

/// Opens an input image; a file that is missing, unreadable or not an image is [`BadInput`].
pub(crate) fn open_image(path: &std::path::Path) -> anyhow::Result<image::DynamicImage> {
    image::open(path)
        .map_err(|e| BadInput(format!("cannot read {} as an image: {e}", path.display())).into())
}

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

/// The exit code of a failed subcommand: 2 when the request itself is wrong, 1 when a valid
/// request failed while working.
///
/// "Wrong" is [`BadInput`] anywhere in the error's chain (under any context), or a library
/// error that describes the caller's input: an invalid parameter, ROI or image, an engine or
/// controller file that does not parse or is not what was asked for. A failure is everything
/// else: writing output, a robot or camera that times out, drops the link or answers with a
/// protocol error, a plot that cannot be drawn. Clap's own argument errors exit 2 as well, so a
/// script can tell "fix the command" from "try again".
pub(crate) fn exit_code(error: &anyhow::Error) -> u8 {
    if error.chain().any(is_bad_input) {
        2
    } else {
        1
    }
}

fn is_bad_input(e: &(dyn std::error::Error + 'static)) -> bool {
    if e.is::<BadInput>()
        || e.is::<softvision::genetic::Error>()
        || e.is::<softvision::fuzzy_color::Error>()
        || e.is::<softvision::ga_circle::Error>()
    {
        return true;
    }
    if let Some(e) = e.downcast_ref::<softvision::fuzzy::Error>() {
        return !matches!(e, softvision::fuzzy::Error::Plot { .. });
    }
    if let Some(e) = e.downcast_ref::<softvision::geno_fuzzy::Error>() {
        return matches!(
            e,
            softvision::geno_fuzzy::Error::InvalidParameter { .. }
                | softvision::geno_fuzzy::Error::NotAController(_)
        );
    }
    if let Some(e) = e.downcast_ref::<softvision::robot_io::Error>() {
        return matches!(
            e,
            softvision::robot_io::Error::InvalidParameter { .. }
                | softvision::robot_io::Error::Unsupported { .. }
        );
    }
    if let Some(e) = e.downcast_ref::<softvision::xidoobot::Error>() {
        return matches!(
            e,
            softvision::xidoobot::Error::InvalidParameter { .. }
                | softvision::xidoobot::Error::BadFrame { .. }
                | softvision::xidoobot::Error::EmptyModel
        );
    }
    false
}
