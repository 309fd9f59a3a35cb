//! Cost of the live spectral analysis the explorer refreshes: the full set for a mask
//! (per-dimension 2D spectra, radial profiles with anisotropy, low-frequency power and the
//! default four threshold layers per dimension).

use bluenoise::spectrum::SpectrumAnalyzer;
use bluenoise::Mask;
use criterion::{criterion_group, criterion_main, Criterion};

fn spectrum(c: &mut Criterion) {
    let mut group = c.benchmark_group("spectrum");
    for &(side, dim) in &[(128usize, 2usize), (64, 1), (256, 2)] {
        let mask = Mask::stratified(side, side, dim, 1).expect("valid shape");
        let mut analyzer = SpectrumAnalyzer::new();
        let name = if side == 128 && dim == 2 {
            "128x128".to_string()
        } else {
            format!("{side}x{side}_d{dim}")
        };
        group.bench_function(name, |b| {
            b.iter(|| analyzer.analyze(std::hint::black_box(&mask)))
        });
    }
    group.finish();
}

criterion_group!(benches, spectrum);
criterion_main!(benches);
