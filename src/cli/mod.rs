//! One module per subcommand; each has an `Args` (clap) and a `run(Args) -> anyhow::Result<()>`.

pub(crate) mod circles;
pub(crate) mod lab;
