//! Tests of the volume annealers: ΔE against full recomputes, histograms, T = 1, threads.

use super::annealer::starts;
use super::*;
use crate::mask::{generate, EnergyParams, Proposal, SampleDistance, Schedule};
use crate::rng::Rng;
use crate::spectrum::temporal_spectra;

fn paper(w: usize, h: usize, t: usize, d: usize, spp: f64) -> VolumeSpec {
    VolumeSpec {
        width: w,
        height: h,
        frames: t,
        dim: d,
        schedule: Schedule::default().with_swaps_per_pixel(spp),
        ..VolumeSpec::default()
    }
}

fn filter(spatial: &str, temporal: &str, combine: &str) -> VolumeEnergy {
    VolumeEnergy::Filter {
        spatial: Filter::parse(spatial, false).unwrap(),
        temporal: Filter::parse(temporal, true).unwrap(),
        combine: Combine::parse(combine).unwrap(),
    }
}

#[test]
fn paper_delta_equals_a_full_recompute_wrapped_in_t() {
    // 12×10 pixels, 5 frames, σ_t = 1.5: offsets ±1, ±2 reach across the loop's end (frame 0
    // pairs with frames 3 and 4). Local and far partners, both sample distances.
    for (d, toroidal, proposal) in [
        (1, false, Proposal::Local { radius: 1 }),
        (2, false, Proposal::Global),
        (2, true, Proposal::Local { radius: 2 }),
    ] {
        let mut spec = paper(12, 10, 5, d, 4.0);
        spec.proposal = proposal;
        spec.energy = VolumeEnergy::Paper {
            params: EnergyParams {
                sample_distance: if toroidal {
                    SampleDistance::Toroidal
                } else {
                    SampleDistance::Plain
                },
                ..EnergyParams::default()
            },
            sigma_time: 1.5,
        };
        let mut a = VolumeAnnealer::new(&spec).unwrap();
        let run = a.paper_mut().unwrap();
        run.recompute();
        let mut e0 = run.spatial + run.temporal;
        let mut rng = Rng::new(5);
        for _ in 0..60 {
            let t = rng.index(5);
            let (p, q) = (rng.index(120), rng.index(120));
            let delta = run.swap_delta(t, p, q);
            run.swap(t, p, q);
            run.recompute();
            let e1 = run.spatial + run.temporal;
            // Both sides sum the same f32 terms (each within 6e-8 relative of its rounding),
            // a few hundred of them of size ≤ 1 per swap: 1e-4 is far above the rounding
            // and far below one term of either kind (≥ tolerance 1e-2 times a sample term).
            assert!(
                ((e1 - e0) - delta).abs() < 1e-4,
                "d = {d}: {} vs {delta}",
                e1 - e0
            );
            e0 = e1;
        }
    }
}

#[test]
fn filter_delta_equals_a_full_recompute_and_the_field_stays_exact() {
    for energy in [
        filter("gauss:1", "ema:0.3", "separate:0.5"),
        filter("box:3", "gauss:1.5", "product"),
        filter("binomial:4", "box:4", "separate:0.2"),
    ] {
        let mut spec = paper(9, 7, 6, 2, 4.0);
        spec.energy = energy;
        let mut a = VolumeAnnealer::new(&spec).unwrap();
        let run = a.filter_mut().unwrap();
        let mut e0 = run.energy;
        let mut rng = Rng::new(9);
        for _ in 0..60 {
            let t = rng.index(6);
            let (p, q) = (rng.index(63), rng.index(63));
            let delta = run.swap_delta(t, p, q);
            run.swap(t, p, q);
            run.energy += delta;
            // The running energy and field after the update against fresh ones: f64 sums of
            // O(10³) terms of size ≤ 1, so 1e-10 is rounding-proof and catches any wrong term.
            let running = run.energy;
            run.recompute();
            assert!((run.energy - running).abs() < 1e-10, "{energy:?}");
            assert!(((run.energy - e0) - delta).abs() < 1e-10, "{energy:?}");
            e0 = run.energy;
        }
    }
}

#[test]
fn the_filter_energy_is_the_squared_response_to_the_filter() {
    // Box filters have no truncated tail: E must equal ‖k ⋆ c‖² summed directly.
    let (w, h, t) = (6, 5, 4);
    let mut spec = paper(w, h, t, 1, 1.0);
    for combine in ["product", "separate:0.3"] {
        spec.energy = filter("box:2", "box:3", combine);
        let mut a = VolumeAnnealer::new(&spec).unwrap();
        let run = a.filter_mut().unwrap();
        let v = run.volume.clone();
        let c = |x: usize, y: usize, f: usize| {
            v.at_wrapped(x as i64, y as i64, f as i64)[0] as f64 - 0.5
        };
        let (mut spatial, mut temporal, mut product) = (0.0, 0.0, 0.0);
        for f in 0..t {
            for y in 0..h {
                for x in 0..w {
                    let s: f64 = (0..2)
                        .flat_map(|i| (0..2).map(move |j| (i, j)))
                        .map(|(i, j)| c(x + i, y + j, f) / 4.0)
                        .sum();
                    spatial += s * s;
                    let q: f64 = (0..3).map(|k| c(x, y, f + k) / 3.0).sum();
                    temporal += q * q;
                    let p: f64 = (0..3)
                        .flat_map(|k| (0..2).flat_map(move |i| (0..2).map(move |j| (i, j, k))))
                        .map(|(i, j, k)| c(x + i, y + j, f + k) / 12.0)
                        .sum();
                    product += p * p;
                }
            }
        }
        let want = if combine == "product" {
            product
        } else {
            0.3 * spatial + 0.7 * temporal
        };
        assert!(
            (run.energy - want).abs() < 1e-12 * (1.0 + want),
            "{combine}: {} vs {want}",
            run.energy
        );
    }
}

#[test]
fn swaps_keep_every_frames_histogram() {
    for energy in [
        VolumeEnergy::default(),
        filter("gauss:1", "ema:0.1", "product"),
    ] {
        let mut spec = paper(16, 16, 6, 2, 8.0);
        spec.energy = energy;
        let before = starts(&spec).unwrap();
        let after = generate_volume(&spec).unwrap();
        assert_ne!(after.slice(0), before[0], "nothing was swapped");
        for (t, start) in before.iter().enumerate() {
            let sorted = |v: &[f32]| {
                let mut p: Vec<[u32; 2]> = v
                    .chunks(2)
                    .map(|c| [c[0].to_bits(), c[1].to_bits()])
                    .collect();
                p.sort();
                p
            };
            assert_eq!(
                sorted(after.slice_values(t)),
                sorted(start.values()),
                "frame {t}"
            );
        }
    }
}

#[test]
fn one_frame_is_exactly_the_2d_mask_of_the_same_seed() {
    for threads in [1, 2] {
        let mut spec = paper(32, 32, 1, 2, 16.0);
        spec.threads = threads;
        spec.seed = 7;
        let v = generate_volume(&spec).unwrap();
        let m = generate(&spec.mask_spec(EnergyParams::default())).unwrap();
        assert_eq!(v.slice(0), m, "threads {threads}");
    }
}

/// The golden start's frame t is the 2-D mask of the same settings shifted by frac(t · α),
/// value by value, so every frame keeps the mask's (shifted) histogram.
#[test]
fn the_golden_start_is_the_2d_mask_shifted_by_r_d_each_frame() {
    let mut spec = paper(16, 16, 5, 2, 8.0);
    spec.start = VolumeStart::Golden;
    let frames = starts(&spec).unwrap();
    let base = generate(&spec.mask_spec(EnergyParams::default())).unwrap();
    let alpha = crate::mask::rd_alpha(2);
    assert_eq!(frames[0], base);
    for (t, f) in frames.iter().enumerate() {
        for (p, (v, b)) in f.values().iter().zip(base.values()).enumerate() {
            let s = (t as f64 * alpha[p % 2]).fract();
            let expected = (*b as f64 + s).fract();
            // Compared on the circle: a sum that rounds to 1 in f32 wraps to 0.
            let d = (*v as f64 - expected).abs();
            assert!(d.min(1.0 - d) < 1e-6, "t {t} value {p}");
        }
    }
    // The anneal starts there: a filter volume from the golden start differs from one from
    // independent frames, and is made again bit for bit.
    spec.energy = filter("gauss:1", "ema:0.1", "product");
    let golden = generate_volume(&spec).unwrap();
    assert_eq!(generate_volume(&spec).unwrap(), golden);
    spec.start = VolumeStart::Frames;
    assert_ne!(generate_volume(&spec).unwrap(), golden);
}

#[test]
fn volumes_depend_on_the_seed_not_on_the_thread_count() {
    let mut spec = paper(16, 12, 7, 1, 8.0);
    let one = generate_volume(&spec).unwrap();
    for threads in [2, 3] {
        spec.threads = threads;
        assert_eq!(generate_volume(&spec).unwrap(), one, "threads {threads}");
    }
    spec.seed = 2;
    assert_ne!(generate_volume(&spec).unwrap(), one);
}

#[test]
fn a_volume_is_the_same_however_its_steps_are_cut() {
    // 16 frames in 4 phases (σ_t = 1.5 couples offsets up to 3); steps of one attempt run one
    // phase each, a generate's steps several sweeps: the same visits with the same streams.
    let spec = paper(12, 10, 16, 2, 32.0);
    let whole = generate_volume(&spec).unwrap();
    let mut annealer = VolumeAnnealer::new(&spec).unwrap();
    let mut steps = 0;
    while !annealer.is_finished() {
        annealer.step(1);
        steps += 1;
    }
    // 32 attempts per pixel and at least 16 sweeps: visits of 2 per pixel, 16 sweeps of 4
    // phases.
    assert_eq!(steps, 64);
    assert_eq!(annealer.into_volume(), whole);
}

#[test]
fn the_volumes_temporal_low_frequency_power_is_below_whites() {
    // 16×16 pixels over 32 frames (the band below 1/16 cycle per frame is k = 1). White noise
    // scores 1 ± 0.2 there (256 pixels' χ²₂/2 values: σ of the mean 1/16 ≈ 0.06, 3σ);
    // a volume whose sequences are blue in time must score far lower.
    for energy in [
        VolumeEnergy::default(),
        filter("gauss:1", "gauss:1", "separate:0.5"),
    ] {
        let mut spec = paper(16, 16, 32, 1, 32.0);
        spec.energy = energy;
        let v = generate_volume(&spec).unwrap();
        let s = &temporal_spectra(&v)[0];
        assert!(
            s.low_frequency_power < 0.5,
            "{energy:?}: {}",
            s.low_frequency_power
        );
        let white = crate::mask::Volume::from_slices(&starts(&spec).unwrap()).unwrap();
        let sw = &temporal_spectra(&white)[0];
        assert!(sw.low_frequency_power > 0.8, "{}", sw.low_frequency_power);
    }
}

#[test]
fn bad_specs_are_refused_by_name() {
    let cases: Vec<(VolumeSpec, &str)> = vec![
        (
            VolumeSpec {
                frames: 0,
                ..VolumeSpec::default()
            },
            "frames",
        ),
        (
            VolumeSpec {
                frames: 257,
                ..VolumeSpec::default()
            },
            "frames",
        ),
        (
            VolumeSpec {
                energy: VolumeEnergy::Paper {
                    params: EnergyParams::default(),
                    sigma_time: 0.0,
                },
                ..VolumeSpec::default()
            },
            "sigma_t",
        ),
        (
            VolumeSpec {
                energy: VolumeEnergy::Paper {
                    params: EnergyParams::default(),
                    sigma_time: f64::NAN,
                },
                ..VolumeSpec::default()
            },
            "sigma_t",
        ),
        (
            VolumeSpec {
                energy: VolumeEnergy::Filter {
                    spatial: Filter::Gauss { sigma: 1.0 },
                    temporal: Filter::Ema { alpha: 0.0 },
                    combine: Combine::Product,
                },
                ..VolumeSpec::default()
            },
            "alpha",
        ),
        (
            VolumeSpec {
                threads: 0,
                ..VolumeSpec::default()
            },
            "threads",
        ),
    ];
    for (spec, name) in cases {
        let e = VolumeAnnealer::new(&spec).unwrap_err().to_string();
        assert!(e.contains(name), "{name}: {e}");
    }
}
