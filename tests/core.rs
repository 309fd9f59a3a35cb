//! Integration tests of the mask core: energy evaluators, ΔE against recomputes, the annealer's
//! determinism and progress, the baselines and `generate`.

use bluenoise::mask::{
    energy_exact, energy_fast, generate, AnnealConfig, Annealer, Budget, EnergyParams, FastEnergy,
    GenerateSpec, ImageKernel, Init, Mask, Method, Proposal, SampleDistance, Schedule, ValueMoves,
};
use bluenoise::rng::Rng;
use bluenoise::tooling::converge::mask_figures;
use bluenoise::tooling::research::swap_delta_scalar;
use bluenoise::Error;

fn sorted_values(mask: &Mask) -> Vec<f32> {
    let mut v = mask.values().to_vec();
    v.sort_by(f32::total_cmp);
    v
}

#[test]
fn fast_energy_brackets_the_exact_energy_on_many_shapes() {
    let shapes = [(8, 8), (12, 7), (9, 9), (1, 17), (17, 1), (31, 5), (20, 20)];
    for distance in [SampleDistance::Plain, SampleDistance::Toroidal] {
        let params = EnergyParams {
            sample_distance: distance,
            ..EnergyParams::default()
        };
        for (i, &(w, h)) in shapes.iter().enumerate() {
            for d in 1..=4 {
                let mask = Mask::white(w, h, d, (i * 10 + d) as u64).unwrap();
                let exact = energy_exact(&mask, &params);
                for tol in [1e-12, 1e-4] {
                    let est = FastEnergy::new(w, h, d, &params, tol)
                        .unwrap()
                        .evaluate(&mask)
                        .unwrap();
                    let (lo, hi) = est.interval();
                    assert!(
                        lo <= exact && exact <= hi,
                        "{w}x{h} d={d} {distance} tol {tol}: exact {exact} not in [{lo}, {hi}]"
                    );
                }
            }
        }
    }
}

#[test]
fn energy_scales_with_sigma_and_exponent_as_the_formula_says() {
    // A 1x2 torus with values 0 and 0.25 (d = 1): E = 2 exp(-1/σ_i² - 0.25^{1/2}/σ_s²).
    let mask = Mask::new(2, 1, 1, vec![0.0, 0.25]).unwrap();
    for (si, ss) in [(2.1, 1.0), (1.0, 0.5), (3.0, 2.0)] {
        let params = EnergyParams {
            sigma_image: si,
            sigma_sample: ss,
            ..EnergyParams::default()
        };
        let want = 2.0 * (-1.0 / (si * si) - 0.5 / (ss * ss)).exp();
        let got = energy_exact(&mask, &params);
        assert!(
            (got - want).abs() < 1e-12 * want,
            "σ {si},{ss}: {got} vs {want}"
        );
        let fast = energy_fast(&mask, &params).unwrap();
        assert!((fast.value - want).abs() <= fast.rounding_bound + fast.neglected_bound);
    }
    // d = 4: the exponent d/2 = 2 on the norm, i.e. the squared norm itself.
    let mask = Mask::new(2, 1, 4, vec![0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5]).unwrap();
    let want = 2.0 * (-1.0 / (2.1f64 * 2.1) - 1.0).exp();
    let got = energy_exact(&mask, &EnergyParams::default());
    assert!((got - want).abs() < 1e-12 * want);
}

#[test]
fn fast_and_scalar_delta_agree_with_the_exact_energy_change() {
    let params = EnergyParams::default();
    let mut mask = Mask::white(14, 11, 2, 5).unwrap();
    let kernel = ImageKernel::new(14, 11, params.sigma_image, 1e-12).unwrap();
    let mut rng = Rng::new(9);
    for _ in 0..20 {
        let (a, b) = (rng.index(154), rng.index(154));
        let before = energy_exact(&mask, &params);
        let d = swap_delta_scalar(&mask, &kernel, &params, a, b);
        mask.swap_pixels(a, b);
        let after = energy_exact(&mask, &params);
        // Truncation at 1e-12 changes each of the ≤ 2·154 affected terms by < 1e-12.
        assert!(
            (after - before - d).abs() < 1e-9,
            "{} vs {d}",
            after - before
        );
    }
}

#[test]
fn annealer_delta_of_pairs_far_apart_matches_the_fast_energy_change() {
    // Pairs outside each other's window take the two packed single-window passes (value
    // moves); near pairs the union tables; both must equal the change of the truncated energy.
    for (d, distance) in [(2, SampleDistance::Plain), (3, SampleDistance::Toroidal)] {
        let params = EnergyParams {
            sample_distance: distance,
            ..EnergyParams::default()
        };
        let config = AnnealConfig {
            params,
            ..AnnealConfig::default()
        };
        let (w, h) = (40, 36);
        let mut annealer = Annealer::new(Mask::white(w, h, d, 8).unwrap(), config).unwrap();
        let fast = FastEnergy::new(w, h, d, &params, config.tolerance).unwrap();
        let mut mask = annealer.mask().clone();
        let mut rng = Rng::new(4);
        for i in 0..40 {
            let a = rng.index(w * h);
            // Alternate far partners (across the torus) and near ones.
            let b = if i % 2 == 0 {
                (a + w * h / 2 + w / 2) % (w * h)
            } else {
                (a + 1) % (w * h)
            };
            let before = fast.evaluate(&mask).unwrap().value;
            let delta = annealer.swap_delta(a, b);
            mask.swap_pixels(a, b);
            let after = fast.evaluate(&mask).unwrap().value;
            // Both are f64 sums of the same f32 terms (about 10⁴ of them, each ≤ 1).
            assert!(
                (after - before - delta).abs() < 1e-9 * after,
                "d={d} pair {a},{b}: {} vs {delta}",
                after - before
            );
            mask.swap_pixels(a, b);
        }
    }
}

#[test]
fn value_moves_reach_a_lower_energy_and_less_low_frequency_power_than_local_swaps() {
    let params = EnergyParams::default();
    let run = |value_moves: ValueMoves, seed: u64| {
        let spec = GenerateSpec {
            width: 64,
            height: 64,
            dim: 2,
            seed,
            value_moves,
            schedule: Schedule::default().with_swaps_per_pixel(32.0),
            ..GenerateSpec::default()
        };
        mask_figures(&generate(&spec).unwrap(), &params).unwrap()
    };
    for seed in [1, 2] {
        let on = run(ValueMoves::default(), seed);
        let off = run(ValueMoves::OFF, seed);
        // Measured at this length: E/E_random ≈ 0.9661 against ≈ 0.9676, a gap of ≈ 0.15% of E
        // where seeds differ by ≈ 0.01%; LF about half.
        assert!(
            on.energy < off.energy * (1.0 - 5e-4),
            "seed {seed}: {} vs {}",
            on.energy,
            off.energy
        );
        assert!(
            on.low_frequency_power < 0.8 * off.low_frequency_power,
            "seed {seed}: LF {} vs {}",
            on.low_frequency_power,
            off.low_frequency_power
        );
    }
}

#[test]
fn steered_value_moves_lower_the_low_frequency_power_at_no_cost_in_energy() {
    let params = EnergyParams::default();
    let run = |candidates: usize, seed: u64, threads: usize| {
        let spec = GenerateSpec {
            width: 64,
            height: 64,
            dim: 2,
            seed,
            threads,
            value_moves: ValueMoves {
                candidates,
                ..ValueMoves::default()
            },
            ..GenerateSpec::default()
        };
        mask_figures(&generate(&spec).unwrap(), &params).unwrap()
    };
    assert!(ValueMoves::default().steered());
    for (seed, threads) in [(1, 1), (2, 2)] {
        let steered = run(ValueMoves::default().candidates, seed, threads);
        let plain = run(1, seed, threads);
        // Measured (docs/notes/value-moves.md, "Steered value moves") at 64 attempts/px: about
        // half the low-frequency power, seeds differing by ≈ 15%; the energy a little lower,
        // where seeds differ by ≈ 1e-4 of E.
        assert!(
            steered.low_frequency_power < 0.7 * plain.low_frequency_power,
            "seed {seed}, {threads} threads: LF {} vs {}",
            steered.low_frequency_power,
            plain.low_frequency_power
        );
        assert!(
            steered.energy < plain.energy * (1.0 + 2e-4),
            "seed {seed}, {threads} threads: E {} vs {}",
            steered.energy,
            plain.energy
        );
    }
}

#[test]
fn running_energy_matches_a_full_recompute_after_thousands_of_swaps() {
    for (d, proposal, distance) in [
        (1, Proposal::Local { radius: 3 }, SampleDistance::Plain),
        (2, Proposal::Global, SampleDistance::Plain),
        (3, Proposal::Local { radius: 2 }, SampleDistance::Toroidal),
        (4, Proposal::Local { radius: 5 }, SampleDistance::Plain),
    ] {
        let config = AnnealConfig {
            proposal,
            params: EnergyParams {
                sample_distance: distance,
                ..EnergyParams::default()
            },
            // A hot schedule accepts most swaps: thousands of energy updates.
            schedule: Schedule::Geometric {
                swaps_per_pixel: 1e6,
                start_acceptance: 0.9,
                end_ratio: 1.0,
            },
            seed: d as u64,
            ..AnnealConfig::default()
        };
        let mask = Mask::white(32, 24, d, 3).unwrap();
        let values = sorted_values(&mask);
        let mut annealer = Annealer::new(mask, config).unwrap();
        let stats = annealer.step(Budget::Swaps(8000));
        assert!(
            stats.swaps_accepted > 3000,
            "d={d}: only {} accepted",
            stats.swaps_accepted
        );
        let drift = annealer.recompute();
        assert!(drift.abs() <= 1e-9, "d={d} {proposal:?}: drift {drift}");
        // Swaps permute: the multiset of values is kept.
        assert_eq!(sorted_values(annealer.mask()), values);
        // The recomputed energy is the fast energy of the mask.
        let fresh = FastEnergy::new(32, 24, d, &config.params, config.tolerance)
            .unwrap()
            .evaluate(annealer.mask())
            .unwrap();
        assert!((fresh.value - annealer.energy()).abs() <= 1e-12 * fresh.value);
    }
}

#[test]
fn same_seed_same_mask_and_step_splitting_does_not_matter() {
    let config = AnnealConfig {
        seed: 77,
        ..AnnealConfig::default()
    };
    let run = |chunks: &[u64]| {
        let mut a = Annealer::new(Mask::stratified(24, 24, 2, 1).unwrap(), config).unwrap();
        for &c in chunks {
            a.step(Budget::Swaps(c));
        }
        (a.mask().clone(), a.energy())
    };
    let (m1, e1) = run(&[20_000]);
    let (m2, e2) = run(&[7_000, 1, 12_999]);
    assert_eq!(m1, m2);
    assert_eq!(e1.to_bits(), e2.to_bits());
    let other = Annealer::new(
        Mask::stratified(24, 24, 2, 1).unwrap(),
        AnnealConfig { seed: 78, ..config },
    )
    .map(|mut a| {
        a.step(Budget::Swaps(20_000));
        a.mask().clone()
    })
    .unwrap();
    assert_ne!(m1, other);
}

#[test]
fn annealing_lowers_the_energy_and_greedy_never_raises_it() {
    let mask = Mask::stratified(32, 32, 2, 4).unwrap();
    let params = EnergyParams::default();
    let e0 = energy_exact(&mask, &params);
    let mut greedy = Annealer::new(
        mask.clone(),
        AnnealConfig {
            schedule: Schedule::Greedy {
                swaps_per_pixel: 50.0,
            },
            ..AnnealConfig::default()
        },
    )
    .unwrap();
    let mut last = greedy.energy();
    for _ in 0..10 {
        let s = greedy.step(Budget::Swaps(2000));
        assert!(
            s.energy <= last,
            "greedy raised the energy: {} > {last}",
            s.energy
        );
        assert_eq!(s.temperature, 0.0);
        last = s.energy;
    }
    let spec = GenerateSpec {
        width: 32,
        height: 32,
        dim: 2,
        seed: 4,
        ..GenerateSpec::default()
    };
    let annealed = generate(&spec).unwrap();
    let e1 = energy_exact(&annealed, &params);
    // White/stratified sit at E/E_random ≈ 1, blue masks ≈ 0.97: a 1% drop is far outside noise.
    assert!(e1 < 0.99 * e0, "{e1} vs start {e0}");
}

#[test]
fn degenerate_energies_are_reported_not_spun_on() {
    let tiny = EnergyParams {
        sigma_image: 0.05,
        ..EnergyParams::default()
    };
    let r = Annealer::new(
        Mask::white(16, 16, 1, 1).unwrap(),
        AnnealConfig {
            params: tiny,
            ..AnnealConfig::default()
        },
    );
    assert!(matches!(r, Err(Error::Degenerate(_))), "{r:?}");
    let r = Annealer::new(Mask::white(1, 1, 2, 1).unwrap(), AnnealConfig::default());
    assert!(matches!(r, Err(Error::Degenerate(_))));
    // σ_s tiny: exact ranks 1/256 apart make every sample term underflow.
    let sharp = EnergyParams {
        sigma_sample: 1e-3,
        ..EnergyParams::default()
    };
    let r = Annealer::new(
        Mask::stratified(16, 16, 1, 1).unwrap(),
        AnnealConfig {
            params: sharp,
            ..AnnealConfig::default()
        },
    );
    assert!(matches!(r, Err(Error::Degenerate(_))), "{r:?}");
    // All values equal: the energy is positive but no swap changes it.
    let flat = Mask::new(8, 8, 1, vec![0.5; 64]).unwrap();
    let mut a = Annealer::new(flat, AnnealConfig::default()).unwrap();
    let s = a.step(Budget::Swaps(1_000_000_000));
    assert!(s.degenerate && s.converged && s.swaps_tried == 0);
}

#[test]
fn set_params_continues_from_the_current_mask_under_the_new_energy() {
    let mut a = Annealer::new(
        Mask::stratified(24, 24, 1, 2).unwrap(),
        AnnealConfig::default(),
    )
    .unwrap();
    a.step(Budget::Swaps(10_000));
    let before = a.mask().clone();
    let wide = EnergyParams {
        sigma_image: 3.0,
        ..EnergyParams::default()
    };
    a.set_params(wide).unwrap();
    assert_eq!(a.mask(), &before);
    let fresh = FastEnergy::new(24, 24, 1, &wide, a.config().tolerance)
        .unwrap()
        .evaluate(&before)
        .unwrap();
    assert!((a.energy() - fresh.value).abs() <= 1e-12 * fresh.value);
    a.step(Budget::Swaps(5_000));
    assert!(a.recompute().abs() < 1e-9);
    let bad = EnergyParams {
        sigma_sample: f64::NAN,
        ..EnergyParams::default()
    };
    assert!(a
        .set_params(bad)
        .unwrap_err()
        .to_string()
        .contains("sigma_s"));
}

#[test]
fn generate_runs_each_method_and_rejects_bad_specs() {
    let base = GenerateSpec {
        width: 16,
        height: 12,
        dim: 1,
        ..GenerateSpec::default()
    };
    for method in [Method::Anneal, Method::VoidAndCluster, Method::White] {
        let m = generate(&GenerateSpec { method, ..base }).unwrap();
        assert_eq!((m.width(), m.height(), m.dim()), (16, 12, 1));
        assert_eq!(
            m,
            generate(&GenerateSpec { method, ..base }).unwrap(),
            "{method}"
        );
    }
    // Swaps only permute the stratified start: exact ranks survive annealing.
    let m = generate(&GenerateSpec {
        init: Init::Stratified,
        ..base
    })
    .unwrap();
    let ranks: Vec<usize> = sorted_values(&m)
        .iter()
        .map(|&v| (v as f64 * 192.0) as usize)
        .collect();
    assert_eq!(ranks, (0..192).collect::<Vec<_>>());
    let e = generate(&GenerateSpec {
        method: Method::VoidAndCluster,
        dim: 2,
        ..base
    })
    .unwrap_err();
    assert!(e.to_string().contains("dim = 2"), "{e}");
    let e = generate(&GenerateSpec { width: 0, ..base }).unwrap_err();
    assert!(e.to_string().contains("width = 0"), "{e}");
    let e = generate(&GenerateSpec {
        budget: Some(Budget::Seconds(f64::NAN)),
        ..base
    })
    .unwrap_err();
    assert!(e.to_string().contains("seconds"), "{e}");
}

#[test]
fn tiled_parallel_annealing_is_the_same_for_every_thread_count() {
    let run = |threads: usize, chunks: &[u64]| {
        let config = AnnealConfig {
            threads,
            seed: 5,
            ..AnnealConfig::default()
        };
        let mask = Mask::stratified(64, 48, 2, 3).unwrap();
        let mut a = Annealer::new(mask, config).unwrap();
        assert!(a.is_tiled(), "{threads} threads");
        let e0 = a.energy();
        for &c in chunks {
            a.step(Budget::Swaps(c));
        }
        assert!(a.energy() < e0);
        let drift = a.recompute();
        assert!(drift.abs() <= 1e-9, "tiled drift {drift}");
        (a.mask().clone(), a.energy(), a.attempts())
    };
    let (m2, e2, n2) = run(2, &[100_000]);
    let (m3, e3, n3) = run(3, &[30_000, 70_000]);
    assert_eq!(m2, m3);
    assert_eq!(e2.to_bits(), e3.to_bits());
    assert_eq!(n2, n3);
    // Tiles keep swaps inside themselves: values are only permuted.
    assert_eq!(
        sorted_values(&m2),
        sorted_values(&Mask::stratified(64, 48, 2, 3).unwrap())
    );
    // Value moves only: nothing to tile, so 2 threads run the sequential annealer (the same
    // mask as 1 thread).
    let only_values = |threads: usize| {
        let config = AnnealConfig {
            threads,
            seed: 5,
            value_moves: ValueMoves {
                fraction: 1.0,
                ..ValueMoves::default()
            },
            ..AnnealConfig::default()
        };
        let mut a = Annealer::new(Mask::stratified(64, 48, 2, 3).unwrap(), config).unwrap();
        assert!(!a.is_tiled(), "{threads} threads, value moves only");
        a.step(Budget::Swaps(30_000));
        a.mask().clone()
    };
    assert_eq!(only_values(2), only_values(1));
    // Too small to tile: the sequential annealer runs instead.
    let small = Annealer::new(
        Mask::stratified(8, 8, 1, 1).unwrap(),
        AnnealConfig {
            threads: 2,
            ..AnnealConfig::default()
        },
    )
    .unwrap();
    assert!(!small.is_tiled());
}

#[test]
fn annealed_64x64_masks_have_far_less_low_frequency_power_than_white_noise() {
    use bluenoise::spectrum::{low_frequency_power, power_spectrum};
    // Low-frequency power is the mean normalised power over the ≈ π(64/8)² ≈ 200 bins with
    // 0 < r ≤ 1/8 cycle/pixel; a real input's spectrum is symmetric, so ≈ 100 independent
    // bins, each ≈ Exp(1) for white noise: mean 1, sd ≈ 0.1. White noise is therefore in
    // [0.6, 1.4] (±4 sd), and a blue mask must sit below 0.15 (≥ 8 sd under white's mean).
    for dim in [1, 2] {
        let white = Mask::white(64, 64, dim, 11).unwrap();
        let spec = GenerateSpec {
            width: 64,
            height: 64,
            dim,
            seed: 11,
            schedule: Schedule::Geometric {
                swaps_per_pixel: 32.0,
                start_acceptance: 0.2,
                end_ratio: 1e-3,
            },
            ..GenerateSpec::default()
        };
        let annealed = generate(&spec).unwrap();
        let params = EnergyParams::default();
        assert!(energy_exact(&annealed, &params) < energy_exact(&white, &params));
        for k in 0..dim {
            let lf_white = low_frequency_power(&power_spectrum(&white.channel(k), 64, 64));
            let lf_blue = low_frequency_power(&power_spectrum(&annealed.channel(k), 64, 64));
            println!("d = {dim}, dimension {k}: low-frequency power white {lf_white:.3}, annealed {lf_blue:.4}");
            assert!((0.6..1.4).contains(&lf_white), "white noise {lf_white}");
            assert!(
                lf_blue < 0.15,
                "annealed d = {dim} dimension {k}: {lf_blue}"
            );
        }
    }
}

#[test]
fn simd_and_baseline_builds_of_the_hot_loops_give_the_same_masks() {
    // The AVX2 and AVX-512 copies of the inner loops perform the same IEEE operations in the
    // same order as the baseline build, so masks and energies must match bit for bit (levels
    // the CPU lacks fall back to narrower ones, and the test then checks determinism only).
    use bluenoise::tooling::research::{set_simd_max, SimdLevel};
    let run = |threads: usize, dim: usize, level: SimdLevel| {
        set_simd_max(level);
        let config = AnnealConfig {
            threads,
            seed: 9,
            ..AnnealConfig::default()
        };
        let mut a = Annealer::new(Mask::stratified(48, 40, dim, 2).unwrap(), config).unwrap();
        a.step(Budget::Swaps(60_000));
        let e = a.energy();
        let full = energy_fast(a.mask(), &EnergyParams::default())
            .unwrap()
            .value;
        set_simd_max(SimdLevel::Avx512);
        (a.into_mask(), e.to_bits(), full.to_bits())
    };
    for (threads, dim) in [(1, 1), (1, 2), (2, 3), (1, 4)] {
        let plain = run(threads, dim, SimdLevel::Baseline);
        for level in [SimdLevel::Avx2, SimdLevel::Avx512] {
            let fast = run(threads, dim, level);
            assert!(
                fast == plain,
                "{threads} threads, d = {dim}: {level} and baseline differ"
            );
        }
    }
}
