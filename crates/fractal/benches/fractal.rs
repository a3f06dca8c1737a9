//! Throughput of the fractal generators at several sizes, so the growth of their cost is
//! visible: `cargo bench -p texfrac-fractal`. Criterion reports elements per second
//! (samples, grid points or triangles).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use texfrac_fractal::{
    Schedule, Terrain, TerrainParams, exact_fbm_1d, midpoint_1d, midpoint_2d, spectral_2d,
};

fn one_d(c: &mut Criterion) {
    let mut g = c.benchmark_group("fbm_1d");
    for levels in [10u32, 14, 18] {
        g.throughput(Throughput::Elements((1u64 << levels) + 1));
        g.bench_with_input(BenchmarkId::new("midpoint", levels), &levels, |b, &l| {
            b.iter(|| midpoint_1d(black_box(l), 0.7, 1.0, Schedule::Exact, 3).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("exact", levels), &levels, |b, &l| {
            b.iter(|| exact_fbm_1d(black_box(l), 0.7, 1.0, 3).unwrap())
        });
    }
    g.finish();
}

fn two_d(c: &mut Criterion) {
    let mut g = c.benchmark_group("fbm_2d");
    g.sample_size(10);
    for levels in [7u32, 9, 11] {
        let side = (1u64 << levels) + 1;
        g.throughput(Throughput::Elements(side * side));
        g.bench_with_input(BenchmarkId::new("midpoint", levels), &levels, |b, &l| {
            b.iter(|| midpoint_2d(black_box(l), 0.7, 1.0, Schedule::Exact, 3).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("spectral", levels), &levels, |b, &l| {
            b.iter(|| spectral_2d(black_box(l), 0.7, 1.0, 3).unwrap())
        });
    }
    g.finish();
}

fn terrain(c: &mut Criterion) {
    let mut g = c.benchmark_group("terrain");
    g.sample_size(10);
    for levels in [6u32, 8, 10, 12] {
        let p = TerrainParams::reference(levels);
        g.throughput(Throughput::Elements(2 << (2 * levels)));
        g.bench_with_input(BenchmarkId::new("heights+mesh", levels), &p, |b, p| {
            b.iter(|| Terrain::generate(black_box(p)).unwrap().mesh(1.0))
        });
    }
    g.finish();
}

criterion_group!(benches, one_d, two_d, terrain);
criterion_main!(benches);
