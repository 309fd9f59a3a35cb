//! Renderer throughput: one pass (one sample per pixel) of each scene at 512×512, and the
//! default scene at 256×256. Criterion's time per iteration is seconds per pass (passes/s is
//! its inverse); the throughput line is samples/s. Offsets come from a stratified mask: the
//! speed does not depend on the mask's quality.
//!
//! `cargo bench --bench render`

use bluenoise::mask::Mask;
use bluenoise::render::{Renderer, SceneId};
use bluenoise::sampling::Offsets;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn renderer(id: SceneId, side: usize) -> Renderer {
    let scene = id.scene();
    let mask = Mask::stratified(128, 128, scene.dim(), 1).expect("valid mask shape");
    Renderer::new(&scene, side, side, Offsets::Blue(mask), 1).expect("built-in scenes are valid")
}

fn render_pass(c: &mut Criterion) {
    let mut group = c.benchmark_group("render_pass");
    group.sample_size(30);
    let mut cases: Vec<(SceneId, usize)> = SceneId::ALL.iter().map(|&id| (id, 512)).collect();
    cases.push((SceneId::SoftShadows, 256));
    for (id, side) in cases {
        let mut r = renderer(id, side);
        group.throughput(Throughput::Elements((side * side) as u64));
        group.bench_function(format!("{id}_{side}"), |b| b.iter(|| r.add_pass()));
    }
    group.finish();
}

criterion_group!(benches, render_pass);
criterion_main!(benches);
