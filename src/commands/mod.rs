//! Subcommands of the binary that are larger than a few lines.

pub mod light;
