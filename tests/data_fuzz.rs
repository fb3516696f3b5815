//! The data-file reader on arbitrary and mutated input: it returns (an error or a file), it
//! never panics or hangs.

use proptest::prelude::*;
use tamis::io::lammps::LammpsData;

const GOOD: &str = "tiny\n\n3 atoms\n2 atom types\n\n0 0.16 xlo xhi\n0 0.16 ylo yhi\n0 0.3 zlo zhi\n\nAtoms\n\n\
1 1 0.0016 7800 0.07 0.07 0.2253\n2 1 0.0016 7800 0.072 0.07 0.2253\n3 2 0.016 2500 0.08 0.08 0.008\n\n\
Velocities\n\n1 0 0 -1 0 0 0\n2 0.5 0 -1 0 0 3\n3 0 0 0 0 0 0\n";

fn parse(bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    if let Ok(d) = LammpsData::parse(&text) {
        // What loads converts or is refused, also without a panic.
        let _ = d.to_system(2, tamis_core::PairProps::smooth(0.9), true);
    }
}

#[test]
fn every_truncation_and_line_edit_is_handled() {
    let b = GOOD.as_bytes();
    for cut in 0..=b.len() {
        parse(&b[..cut]);
    }
    let lines: Vec<&str> = GOOD.lines().collect();
    for k in 0..lines.len() {
        let mut del = lines.clone();
        del.remove(k);
        parse(del.join("\n").as_bytes());
        let mut dup = lines.clone();
        dup.insert(k, lines[k]);
        parse(dup.join("\n").as_bytes());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        parse(&bytes);
    }

    #[test]
    fn byte_flips(edits in proptest::collection::vec((0usize..GOOD.len(), any::<u8>()), 1..6)) {
        let mut b = GOOD.as_bytes().to_vec();
        for (i, v) in edits {
            b[i] = v;
        }
        parse(&b);
    }

    #[test]
    fn numbers_replaced(k in 0usize..40, v in prop_oneof![Just("nan"), Just("-inf"), Just("1e308"), Just("-0"), Just("4294967296"), Just("0")]) {
        let mut toks: Vec<String> = GOOD.split(' ').map(String::from).collect();
        let k = k % toks.len();
        toks[k] = v.to_string();
        parse(toks.join(" ").as_bytes());
    }
}
