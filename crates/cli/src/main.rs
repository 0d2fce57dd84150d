//! The `cyclic` command.
fn main() {}
