//! `tamis sweep collect` on a sweep of D/d follows thesis Fig. 4.14: the mean transit time ⟨t⟩
//! falls as D/d grows (here: as the particle diameter d shrinks at a fixed bed diameter D),
//! and the plot of ⟨t⟩ against the swept key is written.

#[path = "common/sweep.rs"]
mod sweep;

use sweep::{plan, table, tamis_ok, tiny_event};

/// Bed-sphere diameter of `Scene::small`, m.
const BED_D: f64 = 0.016;

#[test]
fn mean_transit_time_falls_as_d_over_d_grows() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut base = tiny_event(40);
    if let tamis::scene::BedSpec::Powell { height_over_d, .. } = &mut base.bed {
        // A bed deep enough for a first-passage plane 2 D below its top above the exit.
        *height_over_d = 5.0;
    }
    base.stop.time_cap = 5.0;
    base.outputs.records = false;
    base.outputs.moments = false;
    std::fs::write(
        tmp.path().join("base.toml"),
        base.to_toml().expect("renders"),
    )
    .expect("base");
    // D/d = 7, 9, 12, 16: above the trapping threshold 6.46, as in Fig. 4.14.
    let ratios = [7.0, 9.0, 12.0, 16.0];
    let diameters: Vec<String> = ratios.iter().map(|r| format!("{:?}", BED_D / r)).collect();
    let file = tmp.path().join("sweep.toml");
    std::fs::write(
        &file,
        format!(
            "base = \"base.toml\"\nseeds = 3\n[sweep]\n\"blobs[0].diameter\" = [{}]\n",
            diameters.join(", ")
        ),
    )
    .expect("sweep");
    let dir = tmp.path().join("dd");
    plan(&file, &dir);
    tamis_ok(&[&"sweep", &"run", &dir, &"--local", &"--jobs", &"2"]);
    let out = tamis_ok(&[&"sweep", &"collect", &dir]);
    let svg = dir.join("plots/mean_transit_time_s_vs_blobs_0__diameter.svg");
    assert!(
        out.contains("mean_transit_time_s_vs_blobs_0__diameter.svg"),
        "{out}"
    );
    assert!(
        std::fs::read_to_string(&svg)
            .expect("the plot")
            .contains("<svg"),
        "not an SVG"
    );

    let points = table(&dir.join("points.csv"));
    assert_eq!(points.len(), ratios.len());
    let mut t: Vec<(f64, f64, f64)> = points
        .iter()
        .map(|p| {
            let d: f64 = p["blobs[0].diameter"].parse().expect("d");
            assert_eq!(
                p["mean_transit_time_s_n"], "3",
                "a seed has no transit time"
            );
            (
                BED_D / d,
                p["mean_transit_time_s_mean"].parse().expect("mean"),
                p["mean_transit_time_s_sem"].parse().expect("sem"),
            )
        })
        .collect();
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in t.windows(2) {
        assert!(
            w[1].1 < w[0].1,
            "<t> rises from D/d = {} to {}: {:?}",
            w[0].0,
            w[1].0,
            t
        );
    }
    let (first, last) = (t[0], t[t.len() - 1]);
    assert!(
        first.1 - last.1 > 2.0 * (first.2 + last.2),
        "the fall of <t> over D/d = 7..16 is within the seeds' noise: {t:?}"
    );
}
