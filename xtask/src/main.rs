//! `cargo xtask <command>`: project automation. Each command writes its outputs under `docs/`
//! or `target/` and prints what it wrote.
//!
//! Commands: `accuracy` (contact-law × integrator sweep, `docs/accuracy/contact.md`; with
//! `--scene`, whole scenes, `docs/accuracy/scene.md`),
//! `validate` (thesis figures), `peers` (side-by-side runs against LIGGGHTS/LAMMPS). Partial
//! runs write under `target/xtask/partial/` instead of over the committed reports ([`out`]).

mod accuracy;
mod accuracy_scene;
mod costs;
mod multirate;
mod out;
mod peers;
mod physics;
mod sysinfo;
mod validate;

const USAGE: &str =
    "usage: cargo xtask <command> [options]; `cargo xtask <command> --help` for its options
commands:
  accuracy   contact-law x integrator accuracy and cost (docs/accuracy/contact.md);
             `accuracy --scene` for whole scenes (docs/accuracy/scene.md)
  validate   the thesis figures (docs/validation/README.md)
  peers      tamis against LIGGGHTS and LAMMPS (docs/peers.md); `peers --physics` for the physics
  multirate  time to solution, plain against multi-rate stepping (docs/multirate.md)
partial runs (validate --only, accuracy --quick, accuracy --scene --size smoke, a reduced peers sweep, peers --physics --only)
write under target/xtask/partial/ and leave the committed reports alone";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (cmd, rest) = args
        .split_first()
        .map_or(("", &[][..]), |(c, r)| (c.as_str(), r));
    let result = match cmd {
        "--help" | "-h" | "help" => {
            println!("{USAGE}");
            return;
        }
        "accuracy" if rest.iter().any(|a| a == "--scene") => accuracy_scene::run(rest),
        "accuracy" => accuracy::run(rest),
        "validate" => validate::run(rest),
        "multirate" => multirate::run(rest),
        "peers" if rest.first().is_some_and(|a| a == "--physics") => physics::run(&rest[1..]),
        "peers" => peers::run(rest),
        // Hidden: one tamis run in its own process, for `peers` (RSS isolation).
        "peers-child" => peers::child(rest),
        _ => Err(format!("unknown command {cmd:?}\n{USAGE}")),
    };
    if let Err(e) = result {
        eprintln!("xtask {cmd}: {e}");
        std::process::exit(2);
    }
}
