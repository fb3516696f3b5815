//! `cargo xtask <command>`: project automation. Each command writes its outputs under `docs/`
//! or `target/` and prints what it wrote.
//!
//! Commands: `accuracy` (contact-law × integrator sweep, `docs/accuracy/contact.md`),
//! `validate` (thesis figures), `peers` (side-by-side runs against LIGGGHTS/LAMMPS).

mod accuracy;
mod peers;
mod physics;
mod sysinfo;
mod validate;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (cmd, rest) = args
        .split_first()
        .map_or(("", &[][..]), |(c, r)| (c.as_str(), r));
    let result = match cmd {
        "accuracy" => accuracy::run(rest),
        "validate" => validate::run(rest),
        "peers" if rest.first().is_some_and(|a| a == "--physics") => physics::run(&rest[1..]),
        "peers" => peers::run(rest),
        // Hidden: one tamis run in its own process, for `peers` (RSS isolation).
        "peers-child" => peers::child(rest),
        _ => Err(format!(
            "unknown command {cmd:?}; commands: accuracy, validate, peers"
        )),
    };
    if let Err(e) = result {
        eprintln!("xtask {cmd}: {e}");
        std::process::exit(2);
    }
}
