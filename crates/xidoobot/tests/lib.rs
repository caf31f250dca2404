//! Integration tests of the xidoobot crate.
mod hausdorff;
mod run;
mod safety;
mod tcp;
