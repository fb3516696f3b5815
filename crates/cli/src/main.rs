//! `tamis`: run percolation scenes from the command line.

fn main() {}
