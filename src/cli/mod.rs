//! One module per subcommand; each has an `Args` (clap) and a `run(Args) -> anyhow::Result<()>`.

pub(crate) mod camera;
pub(crate) mod circles;
pub(crate) mod emulate;
pub(crate) mod fuzzy;
pub(crate) mod lab;
pub(crate) mod reproduce;
pub(crate) mod robot;
pub(crate) mod servo;
pub(crate) mod track;
