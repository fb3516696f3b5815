//! Costs that rank, for `cargo xtask accuracy`: the intervals of an interleaved CPU-time
//! measurement ([`tamis_harness::timing`]) kept per pass, the orderings they support (claimed
//! only where two intervals are disjoint), their check against another pass or a previous
//! invocation, and the JSON file that carries them from one invocation to the next.

use std::fmt::Write as _;

use tamis_harness::timing::{Budget, Estimate, Order, compare};

/// One measured cell: a variant of a group (a contact law, or free flight).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    /// Group whose variants are ranked against each other (a law name, or "free-flight").
    pub group: String,
    /// What one step is ("contact-step" or "particle-step").
    pub unit: String,
    /// Scheme name.
    pub scheme: String,
    /// Mean ns per step and its interval.
    pub estimate: Estimate,
}

/// One pass of the interleaved measurement.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pass {
    /// Seed of the round orders.
    pub seed: u64,
    /// Rounds run.
    pub rounds: usize,
    /// CPU time of the timed batches, s.
    pub cpu_s: f64,
    /// Wall time of the pass, s.
    pub wall_s: f64,
    /// Every variant's estimate.
    pub cells: Vec<Cell>,
}

impl Pass {
    fn get(&self, group: &str, scheme: &str) -> Option<&Estimate> {
        self.cells
            .iter()
            .find(|c| c.group == group && c.scheme == scheme)
            .map(|c| &c.estimate)
    }

    /// Group names in order of first appearance.
    pub fn groups(&self) -> Vec<&str> {
        let mut g: Vec<&str> = Vec::new();
        for c in &self.cells {
            if !g.contains(&c.group.as_str()) {
                g.push(&c.group);
            }
        }
        g
    }

    fn in_group<'a>(&'a self, group: &'a str) -> impl Iterator<Item = &'a Cell> + 'a {
        self.cells.iter().filter(move |c| c.group == group)
    }
}

/// `docs/accuracy/contact-costs.json`: what one invocation measured and where.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CostFile {
    /// Start of the invocation, UTC.
    pub date: String,
    /// Commit of the sources measured.
    pub commit: String,
    /// CPU model and count.
    pub machine: String,
    /// Load average (1, 5, 15 min) before the measurement.
    pub load_before: String,
    /// Load average after it.
    pub load_after: String,
    /// Whether this was a `--quick` run.
    pub quick: bool,
    /// Target CPU time of one batch, ms.
    pub batch_cpu_ms: f64,
    /// Stop rule of each pass.
    pub budget: Budget,
    /// The passes, in the order run.
    pub passes: Vec<Pass>,
}

/// "`faster` is cheaper than `slower` in `group`", claimed from disjoint intervals.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Claim {
    /// Group of both variants.
    pub group: String,
    /// The cheaper scheme.
    pub faster: String,
    /// The dearer scheme.
    pub slower: String,
}

/// Every ordering `pass` supports: each pair within a group whose intervals are disjoint.
pub fn claims(pass: &Pass) -> Vec<Claim> {
    let mut out = Vec::new();
    for g in pass.groups() {
        let cells: Vec<&Cell> = pass.in_group(g).collect();
        for (i, a) in cells.iter().enumerate() {
            for b in &cells[i + 1..] {
                let (faster, slower) = match compare(&a.estimate, &b.estimate) {
                    Order::Faster => (a, b),
                    Order::Slower => (b, a),
                    Order::Indistinguishable => continue,
                };
                out.push(Claim {
                    group: g.to_string(),
                    faster: faster.scheme.clone(),
                    slower: slower.scheme.clone(),
                });
            }
        }
    }
    out
}

/// The orderings `passes` support together: pairs whose **envelopes** are disjoint, the
/// envelope of a variant being the smallest interval holding its interval of every pass
/// ([`envelope`]). A drift of the machine between passes widens the envelopes, so an ordering
/// that rests on less than that drift is not claimed.
pub fn claims_all(passes: &[&Pass]) -> Vec<Claim> {
    envelope(passes).map_or_else(Vec::new, |p| claims(&p))
}

/// The first of `passes` with each cell's interval replaced by the smallest interval holding
/// that cell's interval in every pass (cells missing from a pass keep the others'). `None` for
/// no pass.
pub fn envelope(passes: &[&Pass]) -> Option<Pass> {
    let (first, rest) = passes.split_first()?;
    let mut out = (*first).clone();
    for c in &mut out.cells {
        let (mut lo, mut hi) = (c.estimate.lo(), c.estimate.hi());
        for p in rest {
            if let Some(e) = p.get(&c.group, &c.scheme) {
                lo = lo.min(e.lo());
                hi = hi.max(e.hi());
            }
        }
        c.estimate.mean_ns = 0.5 * (lo + hi);
        c.estimate.half_width_ns = 0.5 * (hi - lo);
    }
    Some(out)
}

/// What `other` says of `claim`: `Some(Faster)` when it holds there (disjoint, same direction),
/// `Some(Slower)` reversed, `Some(Indistinguishable)` not supported, `None` when `other` lacks a
/// variant.
pub fn check(claim: &Claim, other: &Pass) -> Option<Order> {
    let a = other.get(&claim.group, &claim.faster)?;
    let b = other.get(&claim.group, &claim.slower)?;
    Some(compare(a, b))
}

/// `mean ± half-width (n)`, with † where the target was not reached.
pub fn cell_text(e: &Estimate) -> String {
    format!(
        "{:.2} ± {:.2} ({}){}",
        e.mean_ns,
        e.half_width_ns,
        e.batches,
        if e.reached { "" } else { " †" }
    )
}

fn verdict(o: Option<Order>) -> &'static str {
    match o {
        Some(Order::Faster) => "holds",
        Some(Order::Slower) => "reversed",
        Some(Order::Indistinguishable) => "indistinguishable",
        None => "not measured",
    }
}

/// Markdown: how many of the orderings `cl` hold in every pass of `to` ([`check`]), and the
/// list of those that do not, with their intervals in `from` (where they were claimed) and in
/// the first pass of `to` where they fail. Returns (text, held, claims).
pub fn check_section(
    cl: &[Claim],
    from: &Pass,
    to: &[&Pass],
    from_name: &str,
    to_name: &str,
) -> (String, usize, usize) {
    let mut s = String::new();
    let mut failed = Vec::new();
    for c in cl {
        if let Some((p, o)) = to
            .iter()
            .map(|p| (*p, check(c, p)))
            .find(|(_, o)| *o != Some(Order::Faster))
        {
            failed.push((c, p, o));
        }
    }
    let held = cl.len() - failed.len();
    let _ = writeln!(
        s,
        "**{held} of {} orderings of {from_name} hold in {to_name}** (held = the two intervals are disjoint in the same direction there too).\n",
        cl.len()
    );
    if failed.is_empty() {
        let _ = writeln!(s, "None fails.\n");
    } else {
        let _ = writeln!(
            s,
            "Those that do not:\n\n| group | ordering | {from_name} | {to_name} | there |\n|---|---|---|---|---|"
        );
        for (c, p, o) in failed {
            let pair = |p: &Pass| match (p.get(&c.group, &c.faster), p.get(&c.group, &c.slower)) {
                (Some(a), Some(b)) => format!("{} vs {}", cell_text(a), cell_text(b)),
                _ => "—".into(),
            };
            let _ = writeln!(
                s,
                "| {} | `{}` < `{}` | {} | {} | {} |",
                c.group,
                c.faster,
                c.slower,
                pair(from),
                pair(p),
                verdict(o)
            );
        }
        let _ = writeln!(s);
    }
    (s, held, cl.len())
}

/// Markdown: per group, each scheme's interval in the first of `passes` and the schemes it is
/// faster than in every pass ([`claims_all`]); the others are indistinguishable or slower.
pub fn ordering_tables(passes: &[&Pass]) -> String {
    let mut s = String::new();
    let Some(first) = passes.first() else {
        return s;
    };
    let claimed = claims_all(passes);
    for g in first.groups() {
        let cells: Vec<&Cell> = first.in_group(g).collect();
        let unit = cells.first().map_or("step", |c| c.unit.as_str());
        let _ = writeln!(
            s,
            "\n`{g}` (ns per {unit}):\n\n| scheme | mean ± half-width (n) | faster than | indistinguishable from |\n|---|---|---|---|"
        );
        let mut sorted = cells.clone();
        sorted.sort_by(|a, b| a.estimate.mean_ns.total_cmp(&b.estimate.mean_ns));
        let holds = |fast: &str, slow: &str| {
            claimed
                .iter()
                .any(|c| c.group == g && c.faster == fast && c.slower == slow)
        };
        for a in sorted {
            let (mut faster, mut same) = (Vec::new(), Vec::new());
            for b in &cells {
                if b.scheme == a.scheme {
                    continue;
                }
                if holds(&a.scheme, &b.scheme) {
                    faster.push(format!("`{}`", b.scheme));
                } else if !holds(&b.scheme, &a.scheme) {
                    same.push(format!("`{}`", b.scheme));
                }
            }
            let list = |v: Vec<String>| {
                if v.is_empty() {
                    "—".into()
                } else {
                    v.join(", ")
                }
            };
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} |",
                a.scheme,
                cell_text(&a.estimate),
                list(faster),
                list(same)
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(group: &str, scheme: &str, mean: f64, half: f64) -> Cell {
        Cell {
            group: group.into(),
            unit: "contact-step".into(),
            scheme: scheme.into(),
            estimate: Estimate {
                mean_ns: mean,
                half_width_ns: half,
                batches: 12,
                reached: true,
            },
        }
    }

    fn pass(cells: Vec<Cell>) -> Pass {
        Pass {
            seed: 1,
            rounds: 12,
            cpu_s: 1.0,
            wall_s: 1.0,
            cells,
        }
    }

    #[test]
    fn claims_only_disjoint_pairs_in_the_right_direction_within_a_group() {
        let p = pass(vec![
            cell("lsd", "a", 20.0, 0.5),
            cell("lsd", "b", 10.0, 0.5),
            cell("lsd", "c", 10.8, 0.5),   // overlaps b
            cell("hertz", "a", 30.0, 0.1), // other group: never compared with lsd
        ]);
        let c = claims(&p);
        assert_eq!(
            c,
            vec![
                Claim {
                    group: "lsd".into(),
                    faster: "b".into(),
                    slower: "a".into()
                },
                Claim {
                    group: "lsd".into(),
                    faster: "c".into(),
                    slower: "a".into()
                },
            ]
        );
        // All overlapping: nothing claimed.
        let q = pass(vec![
            cell("lsd", "a", 10.0, 1.0),
            cell("lsd", "b", 11.0, 1.0),
        ]);
        assert!(claims(&q).is_empty());
    }

    #[test]
    fn checks_hold_reverse_and_overlap() {
        let p1 = pass(vec![cell("g", "a", 10.0, 0.1), cell("g", "b", 12.0, 0.1)]);
        let claim = &claims(&p1)[0];
        let same = pass(vec![cell("g", "a", 10.5, 0.1), cell("g", "b", 12.5, 0.1)]);
        let rev = pass(vec![cell("g", "a", 13.0, 0.1), cell("g", "b", 12.0, 0.1)]);
        let blur = pass(vec![cell("g", "a", 10.0, 3.0), cell("g", "b", 12.0, 0.1)]);
        assert_eq!(check(claim, &same), Some(Order::Faster));
        assert_eq!(check(claim, &rev), Some(Order::Slower));
        assert_eq!(check(claim, &blur), Some(Order::Indistinguishable));
        assert_eq!(check(claim, &pass(vec![])), None);
        let (text, held, n) = check_section(&claims(&p1), &p1, &[&rev], "pass 1", "pass 2");
        assert_eq!((held, n), (0, 1));
        assert!(text.contains("reversed"), "{text}");
        // Against several passes it must hold in each.
        let (_, held, _) = check_section(&claims(&p1), &p1, &[&same, &blur], "a", "b");
        assert_eq!(held, 0);
        let (_, held, _) = check_section(&claims(&p1), &p1, &[&same, &same], "a", "b");
        assert_eq!(held, 1);
    }

    #[test]
    fn only_orderings_every_pass_shows_are_claimed() {
        let p1 = pass(vec![
            cell("g", "a", 10.0, 0.1),
            cell("g", "b", 12.0, 0.1),
            cell("g", "c", 14.0, 0.1),
        ]);
        // Pass 2 confirms a < c and b < c but blurs a against b.
        let p2 = pass(vec![
            cell("g", "a", 10.0, 2.5),
            cell("g", "b", 12.0, 0.1),
            cell("g", "c", 14.0, 0.1),
        ]);
        let both = claims_all(&[&p1, &p2]);
        assert_eq!(claims(&p1).len(), 3);
        assert_eq!(both.len(), 2, "{both:?}");
        assert!(!both.iter().any(|c| c.faster == "a" && c.slower == "b"));
        let t = ordering_tables(&[&p1, &p2]);
        let row_a = t.lines().find(|l| l.starts_with("| `a`")).unwrap();
        assert!(row_a.contains("| `c` | `b` |"), "{row_a}");
        assert!(claims_all(&[]).is_empty());
        // Disjoint in each pass, but the drift between the passes is larger than the gap:
        // the envelopes a ∈ [9.9, 11.6] and b ∈ [11.3, 13.1] overlap, nothing is claimed.
        let q1 = pass(vec![cell("g", "a", 10.0, 0.1), cell("g", "b", 11.4, 0.1)]);
        let q2 = pass(vec![cell("g", "a", 11.5, 0.1), cell("g", "b", 13.0, 0.1)]);
        assert_eq!(claims(&q1).len(), 1);
        assert_eq!(claims(&q2).len(), 1);
        assert!(claims_all(&[&q1, &q2]).is_empty());
        let e = envelope(&[&q1, &q2]).unwrap();
        let a = e.get("g", "a").unwrap();
        assert!(
            (a.lo() - 9.9).abs() < 1e-12 && (a.hi() - 11.6).abs() < 1e-12,
            "{a:?}"
        );
    }
}
