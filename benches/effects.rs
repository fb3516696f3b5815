//! Effects cost nothing when off: the same small scene stepped with friction on/off, rotation
//! on/off (friction without spin) and tracer mode (no particle–particle contacts); and an
//! observer a run does not ask for costs nothing: no observer (`()`) against an empty run-time
//! list (`Vec<Box<dyn Observer + Send>>`) and a concentration profile sampled every 1e-4 s.
//!
//! `cargo bench --bench effects -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use tamis::observers::profile::ConcentrationProfile;
use tamis::scene::{BuiltScene, Scene};
use tamis_contact::{NormalLaw, TangentialLaw};
use tamis_core::Observer;
use tamis_integrate::Integrator;
use tamis_soft::{Engine, EngineVisitor, SoftError};

fn built(friction: bool, rotation: Option<bool>, contacts: bool) -> BuiltScene {
    let mut s = Scene::small(4.0, 6.0, 1000);
    s.blobs[0].gap = Some(0.0005);
    s.blobs[0].velocity = [0.0, 0.0, -1.0];
    s.effects.friction = friction;
    s.effects.rotation = rotation;
    s.effects.particle_contacts = contacts;
    s.build().expect("bench scene")
}

fn effects(c: &mut Criterion) {
    let mut g = c.benchmark_group("effects_2000_steps_1000_particles");
    g.sample_size(10);
    for (name, b) in [
        ("friction+rotation", built(true, None, true)),
        ("friction, no rotation", built(true, Some(false), true)),
        ("frictionless", built(false, None, true)),
        ("frictionless tracer", built(false, None, false)),
    ] {
        g.bench_function(name, |bench| {
            bench.iter(|| tamis::percolation::run_soft_steps(&b, 2000).expect("run"))
        });
    }
    g.finish();
}

/// Steps a built engine 2000 times reporting to `O`.
struct Steps<O>(O);

impl<O: Observer + Send> EngineVisitor for Steps<O> {
    type Output = u64;
    fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        mut self,
        mut engine: Engine<N, T, I, PP>,
    ) -> Result<u64, SoftError> {
        engine.run_steps_with(2000, &mut self.0)?;
        Ok(engine.steps())
    }
}

fn observers(c: &mut Criterion) {
    // The cheapest step (no friction, no particle contacts) shows an observer's cost best.
    let b = built(false, None, false);
    let mut g = c.benchmark_group("observers_2000_steps_1000_tracers");
    g.sample_size(10);
    g.bench_function("none", |bench| {
        bench.iter(|| {
            tamis_soft::with_engine(b.system.clone(), &b.choice, b.config, Steps(())).expect("run")
        })
    });
    g.bench_function("empty run-time list", |bench| {
        bench.iter(|| {
            let list: Vec<Box<dyn Observer + Send>> = Vec::new();
            tamis_soft::with_engine(b.system.clone(), &b.choice, b.config, Steps(list))
                .expect("run")
        })
    });
    g.bench_function("concentration profile every 1e-4 s", |bench| {
        bench.iter(|| {
            let p = ConcentrationProfile::new(0.0, 1e-4, 0.0, 0.2, 40).expect("profile");
            tamis_soft::with_engine(b.system.clone(), &b.choice, b.config, Steps(p)).expect("run")
        })
    });
    g.finish();
}

criterion_group!(benches, effects, observers);
criterion_main!(benches);
