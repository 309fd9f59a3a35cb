//! The samplers beyond the paper: optimised Sobol keys are unbiased and beat the paper's
//! shifted pattern on the default scene; Heitz et al. 2019's table renders; zsobol and
//! OpenQMC's samplers are unbiased over seeds, reproducible and refused where they cannot
//! serve; every kind of the registry renders every built-in scene it can; the lattice kinds
//! shift the lattice by their mask.

use bluenoise::render::{blue_mask, blue_mask_spec, measure, render_reference, Renderer, SceneId};
use bluenoise::sampling::{
    wrap_add, ErrorMaskOptimiser, ErrorMaskSpec, Heitz2019, KeyOptimiser, KeySpec, Offsets,
    OpenQmc, OpenQmcVariant, Pattern, PatternKind, PixelSamples, Sampler, SamplerInputs,
    SamplerKind, SamplerNeeds, SobolKeys, ZSobol,
};

/// The heaviside 1[x + y < 0.7] on the unit square; its integral is 0.7² / 2.
fn edge(x: &[f32]) -> f64 {
    f64::from(u8::from(x[0] + x[1] < 0.7))
}
const EDGE_INTEGRAL: f64 = 0.245;

/// Over S = 64 seeds (each a new scrambling, new test integrands and a new optimisation), the
/// mean of every pixel's 4-sample estimate of a heaviside converges to its integral.
///
/// Per pixel, z = (mean over seeds − I) / (s / √S) with s the spread over seeds: unbiased ⇒ z is
/// t-distributed with 63 degrees of freedom, so over 64 pixels mean z² ≈ 1 (sd ≈ 0.18) and
/// max |z| < 4.5 (P(|t₆₃| > 4.5) ≈ 3e-5 per pixel). We require mean z² < 1.8 and max |z| < 4.5. A
/// pixel that always got the keys of lowest (or highest) error would fail both at once.
#[test]
fn optimised_keys_are_unbiased_over_seeds() {
    const S: usize = 64;
    let (w, h, spp) = (8, 8, 4);
    let mut estimates = vec![Vec::with_capacity(S); w * h];
    for seed in 0..S as u64 {
        let spec = KeySpec {
            width: w,
            height: h,
            dim: 2,
            spp,
            seed,
            integrands: 16,
            attempts_per_pixel: 64.0,
            ..KeySpec::default()
        };
        let mut opt = KeyOptimiser::new(&spec).unwrap();
        let stats = opt.run();
        assert!(
            stats.energy_ratio < 1.0,
            "seed {seed}: {}",
            stats.energy_ratio
        );
        let keys = opt.keys();
        let mut s = [0.0f32; 2];
        for y in 0..h {
            for x in 0..w {
                let mean = (0..spp as u64)
                    .map(|k| {
                        keys.sample(x, y, k, &mut s);
                        edge(&s)
                    })
                    .sum::<f64>()
                    / spp as f64;
                estimates[y * w + x].push(mean);
            }
        }
    }
    let n = S as f64;
    let z: Vec<f64> = estimates
        .iter()
        .map(|e| {
            let m = e.iter().sum::<f64>() / n;
            let var = e.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
            (m - EDGE_INTEGRAL) / (var / n).sqrt().max(1e-12)
        })
        .collect();
    let mean_z2 = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
    let max_z = z.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(mean_z2 < 1.8, "mean z² {mean_z2}");
    assert!(max_z < 4.5, "max |z| {max_z}");
}

/// On the default scene (soft shadows), keys optimised for 4 and for 16 spp give a lower
/// low-pass RMSE than the paper's mask shifting its jittered pattern at the same spp, and the
/// same RMSE class (within 1.5×: both are stratified per pixel).
///
/// Measured at release sizes (128² tiles, 256² images) the ratio is far below 1 (BENCHMARKS.md);
/// here at 32² tiles on a 64² image, with a 1024-spp reference whose own error (RMSE ≈ 0.2 of a
/// 16-spp render's, and white) adds equally to both sides.
#[test]
fn optimised_keys_beat_the_paper_at_4_and_16_spp_on_the_default_scene() {
    let scene = SceneId::SoftShadows.scene();
    let (side, tile) = (64, 32);
    let reference = render_reference(&scene, side, side, 1024, 77).unwrap();
    let mask = blue_mask(&blue_mask_spec(2, tile, 3), None).unwrap();
    for spp in [4usize, 16] {
        let spec = KeySpec {
            width: tile,
            height: tile,
            dim: 2,
            spp,
            seed: 3,
            ..KeySpec::default()
        };
        let mut opt = KeyOptimiser::new(&spec).unwrap();
        let stats = opt.run();
        assert!(
            stats.energy_ratio < 0.9,
            "{spp} spp: E ratio {}",
            stats.energy_ratio
        );
        let render = |sampler: Sampler| {
            let mut r = Renderer::with_sampler(&scene, side, side, sampler, 5)
                .unwrap()
                .with_pattern_size(spp)
                .unwrap();
            r.add_passes(spp as u64);
            measure(&r.image(), &reference, 1.0).unwrap()
        };
        let optimised = render(Sampler::Sobol(opt.keys()));
        let paper = render(Sampler::Shifted(Offsets::Blue(mask.clone())));
        assert!(
            optimised.lowpass_rmse < paper.lowpass_rmse,
            "{spp} spp: optimised {optimised:?}, paper {paper:?}"
        );
        assert!(
            optimised.rmse < 1.5 * paper.rmse,
            "{spp} spp: {optimised:?} vs {paper:?}"
        );
    }
}

/// Renders with Heitz's table converge to the reference like the others (16 spp), and past its
/// 256 samples the renderer keeps going (shifted blocks) instead of repeating them.
#[test]
fn heitz_tables_render_and_continue_past_256_samples() {
    let scene = SceneId::SoftShadows.scene();
    let reference = render_reference(&scene, 32, 32, 1024, 9).unwrap();
    let table = Heitz2019::new(16).unwrap();
    let mut r = Renderer::with_sampler(&scene, 32, 32, Sampler::Heitz2019(table), 1).unwrap();
    r.add_passes(16);
    let at16 = measure(&r.image(), &reference, 1.0).unwrap();
    let mut s = PixelSamples::new(Sampler::Heitz2019(table), 4, 4, 2, 1, 1).unwrap();
    let (mut a, mut b) = ([0.0f32; 2], [0.0f32; 2]);
    s.prepare(3);
    s.sample(1, 1, 3, &mut a);
    s.prepare(259);
    s.sample(1, 1, 259, &mut b);
    assert_ne!(a, b);
    assert_eq!(a[0], table.value(1, 1, 3, 0));
    assert!(at16.rmse < 0.2, "{at16:?}");
    assert!(Renderer::with_sampler(
        &SceneId::AreaLightDof.scene(),
        8,
        8,
        Sampler::Heitz2019(table),
        1
    )
    .is_ok());
}

/// A key table of the wrong dimension is refused by name, like a mask.
#[test]
fn samplers_of_the_wrong_dimension_are_refused() {
    let keys = SobolKeys::new(8, 8, 3, 4, 1).unwrap();
    let e = Renderer::with_sampler(&SceneId::SoftShadows.scene(), 8, 8, Sampler::Sobol(keys), 1)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("key table dimension = 3"), "{e}");
}

/// A shifted sampler gives pixel (x, y) what the unshifted one gives pixel (x + dx, y + dy),
/// wrapping at the image for offsets and at the tile for key and Heitz tables; the renderer
/// keeps its shift through a new pattern size.
#[test]
fn a_shifted_sampler_reads_its_neighbour_pixels_samples() {
    let (w, h, dim) = (12, 10, 2);
    let samplers = [
        Sampler::Shifted(Offsets::White { seed: 4 }),
        Sampler::Sobol(SobolKeys::new(8, 8, dim, 4, 3).unwrap()),
        Sampler::Heitz2019(Heitz2019::new(4).unwrap()),
    ];
    let (dx, dy) = (5, 7);
    for sampler in samplers {
        let plain = PixelSamples::new(sampler.clone(), w, h, dim, 4, 1).unwrap();
        let shifted = plain.clone().with_shift(dx, dy);
        let (mut a, mut b) = ([0.0f32; 2], [0.0f32; 2]);
        for (x, y) in [(0, 0), (3, 2), (11, 9), (6, 5)] {
            for pass in 0..4 {
                shifted.sample(x, y, pass, &mut a);
                let (sx, sy) = match sampler {
                    Sampler::Shifted(_) => ((x + dx) % w, (y + dy) % h),
                    _ => (x + dx, y + dy),
                };
                plain.sample(sx, sy, pass, &mut b);
                assert_eq!(a, b, "{sampler:?} at ({x}, {y}) pass {pass}");
            }
        }
        let mut c = [0.0f32; 2];
        plain.sample(0, 0, 0, &mut c);
        shifted.sample(0, 0, 0, &mut a);
        assert_ne!(a, c, "{sampler:?}: the shift changed nothing");
    }
    let scene = SceneId::SoftShadows.scene();
    let keys = SobolKeys::new(16, 16, 2, 4, 3).unwrap();
    let render = |shift: (usize, usize)| {
        let mut r = Renderer::with_sampler(&scene, 16, 16, Sampler::Sobol(keys.clone()), 1)
            .unwrap()
            .with_sampler_shift(shift.0, shift.1)
            .with_pattern_size(4)
            .unwrap();
        r.add_passes(4);
        r.image()
    };
    assert_ne!(render((0, 0)), render((3, 0)));
}

/// Per-pixel z-scores of S estimates (one per seed) of `EDGE_INTEGRAL`: (mean − I) / (s / √S).
/// Unbiased ⇒ each is t-distributed with S − 1 degrees of freedom (see
/// `optimised_keys_are_unbiased_over_seeds` for the bounds).
fn assert_unbiased(name: &str, estimates: &[Vec<f64>]) {
    let z: Vec<f64> = estimates
        .iter()
        .map(|e| {
            let n = e.len() as f64;
            let m = e.iter().sum::<f64>() / n;
            let var = e.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
            (m - EDGE_INTEGRAL) / (var / n).sqrt().max(1e-12)
        })
        .collect();
    let mean_z2 = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
    let max_z = z.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(mean_z2 < 1.8, "{name}: mean z² {mean_z2}");
    assert!(max_z < 4.5, "{name}: max |z| {max_z}");
}

/// Each pixel's `spp`-sample estimate of the heaviside, over seeds 0..64, from `make(seed)`
/// on an 8 × 8 image.
fn estimates(make: impl Fn(u64) -> Sampler, spp: usize) -> Vec<Vec<f64>> {
    const S: u64 = 64;
    let (w, h) = (8, 8);
    let mut out = vec![Vec::new(); w * h];
    for seed in 0..S {
        let mut samples = PixelSamples::new(make(seed), w, h, 2, spp, seed).unwrap();
        let table = samples.table(spp);
        for (p, pixel) in table.chunks(spp * 2).enumerate() {
            let mean = pixel.chunks(2).map(edge).sum::<f64>() / spp as f64;
            out[p].push(mean);
        }
    }
    out
}

/// zsobol and OpenQMC's four samplers: over 64 seeds every pixel's 1- and 4-sample estimates
/// of a heaviside are unbiased (the same z bounds as the optimised keys').
#[test]
fn zsobol_and_openqmc_are_unbiased_over_seeds() {
    for spp in [1, 4] {
        let zsobol = estimates(|seed| Sampler::ZSobol(ZSobol::new(spp, seed).unwrap()), spp);
        assert_unbiased(&format!("zsobol at {spp} spp"), &zsobol);
        for v in [
            OpenQmcVariant::Sobol,
            OpenQmcVariant::SobolBn,
            OpenQmcVariant::LatticeBn,
            OpenQmcVariant::PmjBn,
        ] {
            let e = estimates(|seed| Sampler::OpenQmc(OpenQmc::new(v, seed)), spp);
            assert_unbiased(&format!("{v:?} at {spp} spp"), &e);
        }
    }
}

/// The same seed gives the same samples, another seed others; zsobol and OpenQMC are refused
/// by name at 9 dimensions, zsobol at 0 spp and where the image times the spp needs more than
/// 2^32 points of its sequence.
#[test]
fn zsobol_and_openqmc_are_reproducible_and_refused_where_they_cannot_serve() {
    for kind in [
        SamplerKind::ZSobol,
        SamplerKind::OpenQmcSobol,
        SamplerKind::OpenQmcSobolBn,
        SamplerKind::OpenQmcLatticeBn,
        SamplerKind::OpenQmcPmjBn,
    ] {
        let table = |seed| {
            let s = kind.build(SamplerInputs::new(3, 8, 16, seed)).unwrap();
            PixelSamples::new(s, 12, 10, 3, 8, seed).unwrap().table(8)
        };
        assert_eq!(table(3), table(3), "{kind:?}");
        assert_ne!(table(3), table(4), "{kind:?}");
        let e = kind
            .build(SamplerInputs::new(9, 8, 16, 1))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("dims = 9") && e.contains(kind.name()), "{e}");
        let built = kind.build(SamplerInputs::new(2, 8, 16, 1)).unwrap();
        let e = PixelSamples::new(built, 4, 4, 9, 1, 1)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("dims = 9"), "{e}");
    }
    let e = SamplerKind::ZSobol
        .build(SamplerInputs::new(2, 0, 16, 1))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("spp = 0"), "{e}");
    let big = Sampler::ZSobol(ZSobol::new(1 << 16, 1).unwrap());
    let e = Renderer::with_sampler(&SceneId::SoftShadows.scene(), 4096, 4096, big, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("2^32"), "{e}");
}

/// Every kind of the registry that needs no mask or keys renders every built-in scene it can
/// serve, to a finite image, and is refused by the registry's check (by
/// name) on the others: the check and the renderer agree.
#[test]
fn every_registry_kind_renders_the_scenes_it_can_serve() {
    for id in SceneId::ALL {
        let scene = id.scene();
        let d = scene.dim();
        for kind in SamplerKind::ALL {
            if kind.needs() != SamplerNeeds::Nothing {
                continue;
            }
            let built = kind.build(SamplerInputs::new(d, 4, 16, 2));
            if kind.check(d, 4).is_err() {
                assert!(built.is_err(), "{kind:?} on {id:?}");
                continue;
            }
            let mut r = Renderer::with_sampler(&scene, 16, 16, built.unwrap(), 2).unwrap();
            r.add_passes(4);
            let image = r.image();
            assert!(
                image.data.iter().all(|v| v.is_finite()),
                "{kind:?} on {id:?}"
            );
        }
    }
}

/// The lattice kinds: pass k < N of pixel (x, y) reads the N-point lattice's point k shifted by
/// the mask's value at (x mod W, y mod H), exactly; later blocks shift the whole lattice by a
/// vector shared by all pixels; a missing mask and a lattice the registry cannot make are
/// refused by name.
#[test]
fn lattice_kinds_shift_the_lattice_by_their_mask() {
    let (n, d) = (8, 2);
    let spec = ErrorMaskSpec::new(
        PatternKind::Lattice,
        n,
        KeySpec {
            width: 8,
            height: 8,
            dim: d,
            integrands: 16,
            attempts_per_pixel: 16.0,
            ..KeySpec::default()
        },
    );
    let mut opt = ErrorMaskOptimiser::new(&spec).unwrap();
    opt.run();
    let mask = opt.mask();
    let lattice = Pattern::lattice(n, d).unwrap();
    for kind in [SamplerKind::Lattice, SamplerKind::LatticePaper] {
        let inputs = SamplerInputs {
            mask: Some(mask.clone()),
            ..SamplerInputs::new(d, n, 8, 1)
        };
        let sampler = kind.build(inputs).unwrap();
        assert_eq!(sampler.label(), kind.name());
        let passes = 2 * n;
        let table = PixelSamples::new(sampler, 12, 10, d, 3, 5)
            .unwrap()
            .table(passes);
        let at = |x: usize, y: usize, k: usize| {
            let i = ((y * 12 + x) * passes + k) * d;
            [table[i], table[i + 1]]
        };
        for (x, y) in [(0, 0), (9, 3), (11, 9)] {
            for k in 0..n {
                let offset = mask.at_wrapped(x as i64, y as i64);
                let p = lattice.point(k);
                let want = [wrap_add(p[0], offset[0]), wrap_add(p[1], offset[1])];
                assert_eq!(at(x, y, k), want, "{kind:?} ({x}, {y}) pass {k}");
            }
        }
        // Block 1: every pixel's samples moved by one shared vector (mod 1) from block 0's.
        let moved = |x, y, k| {
            let (a, b) = (at(x, y, k), at(x, y, n + k));
            [(b[0] - a[0]).rem_euclid(1.0), (b[1] - a[1]).rem_euclid(1.0)]
        };
        let first = moved(0, 0, 0);
        assert!(first != [0.0, 0.0]);
        for (x, y, k) in [(5, 5, 3), (11, 2, 7)] {
            let m = moved(x, y, k);
            for j in 0..2 {
                let diff = (m[j] - first[j]).abs();
                assert!(
                    diff < 1e-5 || (1.0 - diff) < 1e-5,
                    "{kind:?}: {m:?} vs {first:?}"
                );
            }
        }
        let e = kind
            .build(SamplerInputs::new(d, n, 8, 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains(kind.name()) && e.contains("mask"), "{e}");
        let e = kind.check(3, 9000).unwrap_err().to_string();
        assert!(e.starts_with("spp = 9000"), "{e}");
    }
}
