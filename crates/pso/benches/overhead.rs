//! The optimizer's own overhead per particle update (Eqs. 11–12, bounds, bookkeeping), with a
//! trivial fitness so the fitness cost is negligible.
//!
//! Run with `cargo bench -p ismc-rrcf-pso -- --quick`. Throughput is in particle updates
//! (`m · G_max` per run); criterion reports elements per second. The plain variants use the
//! default [`Parallelism::Auto`], which runs such cheap generations serially on the calling
//! thread; the `_parallel` variants force the old behaviour, every generation's batches of 4
//! handed to the rayon pool, and show what that hand-off costs. The `_1thread` variants run in
//! a one-thread rayon pool. Every variant computes the same run.

#![expect(clippy::unwrap_used, reason = "a bench's configurations are valid")]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pso::{Config, Parallelism, Pso};

fn overhead(c: &mut Criterion) {
    let mut group = c.benchmark_group("overhead");
    for (dimension, swarm, generations) in [(5, 20, 200), (30, 40, 100)] {
        let config = Config::builder(vec![(-1.0, 1.0); dimension])
            .swarm_size(swarm)
            .max_generations(generations)
            .build()
            .unwrap();
        let pso = Pso::new(config);
        let trivial = |x: &[f64]| x[0];
        group.throughput(Throughput::Elements((swarm * generations) as u64));
        group.bench_function(format!("l{dimension}_m{swarm}_g{generations}"), |b| {
            b.iter(|| pso.minimize(&trivial).unwrap().best_fitness)
        });
        // The same in a one-thread pool.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        group.bench_function(
            format!("l{dimension}_m{swarm}_g{generations}_1thread"),
            |b| b.iter(|| pool.install(|| pso.minimize(&trivial).unwrap().best_fitness)),
        );
        // Forced parallel (the behaviour before `Parallelism::Auto`), called from outside and
        // from inside a one-thread pool.
        let parallel = Pso::new(
            Config::builder(vec![(-1.0, 1.0); dimension])
                .swarm_size(swarm)
                .max_generations(generations)
                .parallelism(Parallelism::Parallel)
                .build()
                .unwrap(),
        );
        group.bench_function(
            format!("l{dimension}_m{swarm}_g{generations}_parallel"),
            |b| b.iter(|| parallel.minimize(&trivial).unwrap().best_fitness),
        );
        group.bench_function(
            format!("l{dimension}_m{swarm}_g{generations}_parallel_1thread"),
            |b| b.iter(|| pool.install(|| parallel.minimize(&trivial).unwrap().best_fitness)),
        );
    }
    group.finish();
}

criterion_group!(benches, overhead);
criterion_main!(benches);
