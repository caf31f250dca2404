//! One module per subcommand; each has an `Args` (clap) and a `run(Args) -> anyhow::Result<()>`.
//! [`output`] is how they all print: fallible, and quiet on a closed pipe.

pub(crate) mod camera;
pub(crate) mod circles;
pub(crate) mod emulate;
pub(crate) mod fuzzy;
pub(crate) mod lab;
pub(crate) mod output;
// Wired into `reproduce` once every experiment returns its section.
#[allow(dead_code)]
pub(crate) mod report;
pub(crate) mod reproduce;
pub(crate) mod robot;
pub(crate) mod track;
