//! The `tamis` command's library: the output folder a run writes (CSV records, ParaView
//! snapshots, checkpoints), the plots of a finished run, and the run loop behind `tamis run`
//! and `tamis resume`. The binary (`src/main.rs`) is a thin clap front end over it.

pub mod info;
pub mod output;
pub mod plot;
pub mod svg;
