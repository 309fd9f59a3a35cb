//! Numerical stability: the sweep's small form, the regimes handled on purpose (underflowing
//! kernels, kernels covering the torus, stiff sample kernels, constant masks), and property
//! tests of the energy/ΔE invariants and of parameter validation.

use bluenoise::mask::{
    energy_exact, energy_fast, generate, void_and_cluster, AnnealConfig, Annealer, Budget,
    EnergyParams, FastEnergy, GenerateSpec, ImageKernel, Mask, Proposal, SampleDistance, Schedule,
    ValueMoves,
};
use bluenoise::rng::Rng;
use bluenoise::spectrum::{
    low_frequency_power, power_spectrum, radial_profile, SpectrumAnalyzer, CONSTANT_LABEL,
};
use bluenoise::tooling::research::swap_delta_scalar;
use bluenoise::tooling::stability::{run_case, summary, Outcome, Plan, DRIFT_LIMIT};
use bluenoise::Error;
use proptest::prelude::*;

const EPS: f64 = f64::EPSILON;

fn sorted_values(mask: &Mask) -> Vec<f32> {
    let mut v = mask.values().to_vec();
    v.sort_by(f32::total_cmp);
    v
}

fn params(sigma_image: f64, sigma_sample: f64, toroidal: bool) -> EnergyParams {
    EnergyParams {
        sigma_image,
        sigma_sample,
        sample_distance: if toroidal {
            SampleDistance::Toroidal
        } else {
            SampleDistance::Plain
        },
    }
}

/// y = ‖s − t‖^{d/2} / σ_s² in f64 from the stored f32 values (so g = e^{−y}).
fn sample_exponent(s: &[f32], t: &[f32], p: &EnergyParams) -> f64 {
    let mut n2 = 0.0f64;
    for (a, b) in s.iter().zip(t) {
        let mut d = (*a as f64 - *b as f64).abs();
        if p.sample_distance == SampleDistance::Toroidal {
            d = d.min(1.0 - d);
        }
        n2 += d * d;
    }
    n2.powf(s.len() as f64 / 4.0) / (p.sigma_sample * p.sigma_sample)
}

/// Neumaier's compensated sum.
#[derive(Default)]
struct Neumaier {
    sum: f64,
    c: f64,
}

impl Neumaier {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.c += (self.sum - t) + x;
        } else {
            self.c += (x - t) + self.sum;
        }
        self.sum = t;
    }
    fn value(&self) -> f64 {
        self.sum + self.c
    }
}

/// ΔE of swapping a and b written out as the sum of differences over every other pixel q,
/// 2 Σ_q (k(a,q) − k(b,q)) (g(s_b,s_q) − g(s_a,s_q)), with the weights of `kernel` (its f64
/// table: exactly the terms the library keeps), summed in f64 with compensation.
struct Reference {
    delta: f64,
    /// Σ_q 2 (k_a + k_b)(g_a + g_b): the magnitude the terms' rounding is relative to.
    scale: f64,
    /// Bound on the error of the f32 term arithmetic (see `reference_delta`).
    f32_bound: f64,
}

fn reference_delta(
    mask: &Mask,
    kernel: &ImageKernel,
    p: &EnergyParams,
    a: usize,
    b: usize,
) -> Reference {
    let (w, h) = (mask.width(), mask.height());
    let offset = |from: usize, to: usize, n: usize| -> i32 {
        let d = (to as i64 - from as i64).rem_euclid(n as i64);
        if d > (n / 2) as i64 {
            (d - n as i64) as i32
        } else {
            d as i32
        }
    };
    let weight = |c: usize, q: usize| -> f64 {
        kernel.weight_f64(offset(c % w, q % w, w), offset(c / w, q / w, h))
    };
    // Per sample term of exponent y: the f32 exponential (3e-7) and weight rounding (6e-8),
    // and the f32 exponent's relative error δ moving e^{−y} by ≤ δ·y relative; terms with
    // y > 86 may be flushed to 0 in f32 (error ≤ g itself). δ, in units u = 2⁻²⁴: each
    // coordinate difference and its square u each (3u), the sum of d squares (d − 1)u, so
    // ‖Δ‖² carries (d + 2)u; the power d/4 scales that by d/4 and adds ≤ 3u for its roots
    // and products; the f32 1/σ_s² and the product add 2u.
    let u = f32::EPSILON as f64 / 2.0;
    let dim = mask.dim() as f64;
    let delta = (dim / 4.0 * (dim + 2.0) + 5.0) * u;
    let term_error = |g: f64, y: f64| -> f64 {
        if y > 86.0 {
            g
        } else {
            (4e-7 + delta * y) * g
        }
    };
    let (mut sum, mut scale, mut bound) = (Neumaier::default(), 0.0, 0.0);
    for q in 0..w * h {
        if q == a || q == b {
            continue;
        }
        let (ka, kb) = (weight(a, q), weight(b, q));
        let ya = sample_exponent(mask.pixel(a), mask.pixel(q), p);
        let yb = sample_exponent(mask.pixel(b), mask.pixel(q), p);
        let (ga, gb) = ((-ya).exp(), (-yb).exp());
        sum.add(2.0 * (ka - kb) * (gb - ga));
        scale += 2.0 * (ka + kb) * (ga + gb);
        // Weights stored in f32: relative 6e-8, or ≤ 1e-45 absolute when subnormal.
        let werr = 6e-8 * (ka + kb) + 2e-45;
        bound += 2.0 * ((ka + kb) * (term_error(ga, ya) + term_error(gb, yb)) + werr * (ga + gb));
    }
    Reference {
        delta: sum.value(),
        scale,
        f32_bound: bound + 1e-14 * scale,
    }
}

/// The library's fast ΔE (the annealer's), with every term kept down to `tolerance`.
fn annealer_delta(
    mask: &Mask,
    p: &EnergyParams,
    tolerance: f64,
    a: usize,
    b: usize,
) -> Option<f64> {
    let config = AnnealConfig {
        params: *p,
        tolerance,
        ..AnnealConfig::default()
    };
    Annealer::new(mask.clone(), config)
        .ok()
        .map(|mut ann| ann.swap_delta(a, b))
}

// ---------------------------------------------------------------------------------------------
// The sweep's small form.

#[test]
fn quick_sweep_passes_every_check_or_rejects_specifically() {
    let plan = Plan::quick();
    let results: Vec<_> = plan.cases.iter().map(run_case).collect();
    let s = summary(&results);
    let fails: Vec<_> = results
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Fail(_)))
        .map(|r| format!("{:?}: {:?}", r.case, r.outcome))
        .collect();
    assert!(
        fails.is_empty(),
        "{} failed:\n{}",
        fails.len(),
        fails.join("\n")
    );
    assert!(s.worst_drift <= DRIFT_LIMIT, "{s:?}");
    for r in &results {
        let c = &r.case;
        let text = match &r.outcome {
            Outcome::Rejected(m) | Outcome::Degenerate(m) => m.clone(),
            _ => String::new(),
        };
        if c.width * c.height == 1 {
            assert!(text.contains("single pixel"), "{c:?}: {:?}", r.outcome);
        } else if c.params.sigma_image == 0.05 {
            // exp(−1/0.05²) = e^{−400} underflows f32: no image-kernel term is left.
            assert!(
                text.contains("image-kernel weight underflows"),
                "{c:?}: {text}"
            );
        } else if c.params.sigma_image >= 10.0 && c.params.sigma_sample == 1.0 && c.width > 1 {
            // Kernels covering the whole torus work.
            assert_eq!(r.outcome, Outcome::Pass, "{c:?}");
        }
        if let Some(inside) = r.fast_in_bound {
            assert!(inside, "{c:?}");
        }
        if r.outcome == Outcome::Pass {
            let t0 = r.start_temperature.unwrap_or(f64::NAN);
            assert!(
                t0.is_finite() && t0 > 0.0 && r.permutation == Some(true),
                "{c:?}"
            );
            assert!(r.swaps > 0 && r.drift.is_some(), "{c:?}");
        }
    }
    // Most of the plan runs; the rejections are the regimes that must be rejected.
    assert!(s.passed * 2 > s.cases, "{s:?}");
}

// ---------------------------------------------------------------------------------------------
// Regimes handled on purpose.

#[test]
fn tiny_sigma_gives_zero_energy_zero_delta_and_a_degenerate_error() {
    // σ_i = 0.02: exp(−1/σ_i²) = e^{−2500} underflows even f64, so every term is 0.
    for (w, h, d) in [(4, 4, 1), (8, 3, 3), (5, 5, 8)] {
        let p = params(0.02, 1.0, d == 3);
        let mask = Mask::white(w, h, d, 7).unwrap();
        assert_eq!(energy_exact(&mask, &p), 0.0);
        let fast = energy_fast(&mask, &p).unwrap();
        assert_eq!(fast.value, 0.0);
        assert_eq!(fast.interval(), (0.0, 0.0), "{fast:?}");
        let kernel = ImageKernel::new(w, h, 0.02, 1e-12).unwrap();
        assert_eq!(kernel.kept_count(), 0);
        for a in 0..w * h {
            let b = (a * 7 + 3) % (w * h);
            assert_eq!(swap_delta_scalar(&mask, &kernel, &p, a, b), 0.0);
        }
        let e = Annealer::new(
            mask.clone(),
            AnnealConfig {
                params: p,
                ..AnnealConfig::default()
            },
        )
        .unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, Error::Degenerate(_)), "{msg}");
        assert!(
            msg.contains("sigma_i = 0.02") && msg.contains("underflows"),
            "{msg}"
        );
        // generate() reports it at once instead of spinning.
        let spec = GenerateSpec {
            width: w,
            height: h,
            dim: d,
            params: p,
            ..GenerateSpec::default()
        };
        assert!(matches!(generate(&spec), Err(Error::Degenerate(_))));
    }
    // σ_s = 1e-4 on exact ranks 1/256 apart: every sample term underflows.
    let mask = Mask::stratified(16, 16, 2, 3).unwrap();
    let p = params(2.1, 1e-4, false);
    assert_eq!(energy_exact(&mask, &p), 0.0);
    let msg = Annealer::new(
        mask,
        AnnealConfig {
            params: p,
            ..AnnealConfig::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("sample-space term") && msg.contains("sigma_s = 0.0001"),
        "{msg}"
    );
}

#[test]
fn sigma_below_f32_range_is_bounded_and_small_sigma_still_anneals() {
    // σ_i = 0.05: the exact terms are ≈ e^{−400} ≈ 2e-174 (f64) but 0 in f32; the fast energy
    // is 0 and its bound must still hold the exact value.
    let mask = Mask::white(6, 5, 2, 1).unwrap();
    let p = params(0.05, 1.0, false);
    let exact = energy_exact(&mask, &p);
    assert!(exact > 0.0 && exact < 1e-170, "{exact}");
    let fast = energy_fast(&mask, &p).unwrap();
    let (lo, hi) = fast.interval();
    assert!(
        fast.value == 0.0 && lo <= exact && exact <= hi,
        "{exact} vs {fast:?}"
    );
    // σ_i = 0.2: the nearest neighbours' weight e^{−25} ≈ 1.4e-11 is below the annealer's
    // tolerance 1e-4 but well within f32; the annealer keeps that ring and works.
    let p = params(0.2, 1.0, false);
    let mask = Mask::stratified(16, 16, 2, 5).unwrap();
    let config = AnnealConfig {
        params: p,
        schedule: Schedule::Geometric {
            swaps_per_pixel: 1e6,
            start_acceptance: 0.5,
            end_ratio: 1.0,
        },
        ..AnnealConfig::default()
    };
    let mut ann = Annealer::new(mask.clone(), config).unwrap();
    let t0 = ann.start_temperature();
    assert!(t0.is_finite() && t0 > 0.0, "{t0}");
    let stats = ann.step(Budget::Swaps(20_000));
    assert!(
        !stats.degenerate && stats.swaps_accepted > 1000,
        "{stats:?}"
    );
    assert!(ann.recompute().abs() <= DRIFT_LIMIT);
    let exact = energy_exact(ann.mask(), &p);
    let (lo, hi) = ann.estimate().interval();
    assert!(lo <= exact && exact <= hi, "{exact} not in [{lo}, {hi}]");
    assert_eq!(sorted_values(ann.mask()), sorted_values(&mask));
}

#[test]
fn a_start_where_every_swap_goes_downhill_is_not_degenerate() {
    // On a 2×2 torus the energy only depends on which pairs sit diagonally; this start has
    // the most similar values on the diagonals, so no swap goes uphill (checked below).
    let mask = Mask::stratified(2, 2, 7, 0x5EED).unwrap();
    let p = EnergyParams::default();
    let kernel = ImageKernel::new(2, 2, 2.1, 1e-12).unwrap();
    let deltas: Vec<f64> = (0..4)
        .flat_map(|a| (a + 1..4).map(move |b| (a, b)))
        .map(|(a, b)| swap_delta_scalar(&mask, &kernel, &p, a, b))
        .collect();
    assert!(deltas.iter().all(|&d| d <= 1e-15) && deltas.iter().any(|&d| d < -1e-3));
    let mut ann = Annealer::new(mask, AnnealConfig::default()).unwrap();
    let t0 = ann.start_temperature();
    assert!(t0.is_finite() && t0 > 0.0, "{t0}");
    let stats = ann.step(Budget::Swaps(100));
    assert!(!stats.degenerate && stats.swaps_accepted > 0, "{stats:?}");
    assert!(ann.degenerate_reason().is_none());
    // A 1×3 torus really is degenerate: every pair is 1 apart, so no swap changes E.
    let mut flat =
        Annealer::new(Mask::white(3, 1, 2, 1).unwrap(), AnnealConfig::default()).unwrap();
    let stats = flat.step(Budget::Swaps(1000));
    assert!(stats.degenerate && stats.swaps_tried == 0, "{stats:?}");
    let why = flat.degenerate_reason().unwrap_or_default();
    assert!(
        why.contains("3x1") && why.contains("nothing to optimise"),
        "{why}"
    );
}

#[test]
fn kernels_covering_the_torus_count_each_pair_once() {
    for (w, h) in [(2, 2), (3, 5), (1, 7), (4, 4), (8, 6)] {
        let n = w * h;
        for sigma in [w.max(h) as f64, 1000.0, 1e6] {
            let kernel = ImageKernel::new(w, h, sigma, 1e-12).unwrap();
            assert!(kernel.covers_torus(), "{w}x{h} σ {sigma}");
            assert_eq!(kernel.kept_count(), n - 1, "{w}x{h} σ {sigma}");
            let p = params(sigma, 0.7, w % 2 == 0);
            let mask = Mask::white(w, h, 3, n as u64).unwrap();
            // Independent of the library: at σ_i = 1e6 every image weight is 1 to 1e-11, so E
            // is Σ over ordered pairs p ≠ q of g (each unordered pair twice, never more).
            if sigma == 1e6 {
                let mut direct = 0.0;
                for a in 0..n {
                    for b in 0..n {
                        if a != b {
                            direct += (-sample_exponent(mask.pixel(a), mask.pixel(b), &p)).exp();
                        }
                    }
                }
                let exact = energy_exact(&mask, &p);
                assert!(
                    (exact - direct).abs() <= 1e-9 * direct,
                    "{exact} vs {direct}"
                );
            }
            let exact = energy_exact(&mask, &p);
            let fast = energy_fast(&mask, &p).unwrap();
            let (lo, hi) = fast.interval();
            assert!(
                lo <= exact && exact <= hi,
                "{w}x{h} σ {sigma}: {exact} vs {fast:?}"
            );
            // Nothing is dropped, so the bound is the f32 rounding alone (≈ 1e-6 relative): a
            // pair counted twice would be off by a factor of up to 2.
            assert!(hi - lo <= 1e-4 * exact, "{fast:?}");
            for a in 0..n {
                let b = (a + 1 + a * 5) % n;
                if a == b {
                    continue;
                }
                let r = reference_delta(&mask, &kernel, &p, a, b);
                let mut after = mask.clone();
                after.swap_pixels(a, b);
                let change = energy_exact(&after, &p) - exact;
                let tol = 1e-12 * (exact + r.scale);
                assert!((change - r.delta).abs() <= tol, "{change} vs {}", r.delta);
                if let Some(d) = annealer_delta(&mask, &p, 1e-12, a, b) {
                    assert!(
                        (d - r.delta).abs() <= r.f32_bound,
                        "{w}x{h}: {d} vs {}",
                        r.delta
                    );
                }
            }
        }
    }
}

/// Masks whose values are so close that tiny σ_s gives sample exponents y from ~0 to beyond
/// f32's range: `spread` is the largest coordinate offset from `base`.
fn clustered_mask(
    w: usize,
    h: usize,
    d: usize,
    base: f32,
    spread: f64,
    log: bool,
    seed: u64,
) -> Mask {
    let mut rng = Rng::new(seed);
    let values = (0..w * h * d)
        .map(|_| {
            let u = rng.next_f64();
            let off = if log {
                spread * 10f64.powf(-6.0 * u)
            } else {
                spread * u
            };
            (base as f64 + off) as f32
        })
        .collect();
    Mask::new(w, h, d, values).unwrap()
}

#[test]
fn stiff_sample_kernels_keep_delta_accurate_against_exact_arithmetic() {
    // (d, σ_s, base, spread, log-spread): values such that y = ‖Δ‖^{d/2}/σ_s² runs from about
    // 0 to past 87 (f32's limit), so terms and ΔE's span tens of orders of magnitude.
    let cases = [
        (1, 1e-4, 0.0f32, 1e-12, true),
        (1, 1e-3, 0.0, 1e-8, false),
        (2, 1e-4, 0.0, 1e-6, true),
        (2, 1e-3, 0.3, 1e-4, false),
        (4, 1e-3, 0.5, 4e-3, false),
        (8, 1e-2, 0.2, 0.12, false),
        (8, 1e-4, 0.6, 0.01, true),
    ];
    let mut magnitudes = Vec::new();
    for (i, &(d, ss, base, spread, log)) in cases.iter().enumerate() {
        for (w, h) in [(3, 3), (6, 5)] {
            let mask = clustered_mask(w, h, d, base, spread, log, (i * 10 + w) as u64);
            let p = params(if w == 3 { 2.1 } else { 1.3 }, ss, i % 2 == 1);
            let kernel = ImageKernel::new(w, h, p.sigma_image, 1e-12).unwrap();
            let e0 = {
                // Compensated exact energy: the reference for E(after) − E(before).
                let mut s = Neumaier::default();
                for a in 0..w * h {
                    for b in 0..w * h {
                        if a != b {
                            let y = sample_exponent(mask.pixel(a), mask.pixel(b), &p);
                            let (dx, dy) = ((a % w).abs_diff(b % w), (a / w).abs_diff(b / w));
                            let (dx, dy) = (dx.min(w - dx) as f64, dy.min(h - dy) as f64);
                            s.add(
                                (-(dx * dx + dy * dy) / (p.sigma_image * p.sigma_image) - y).exp(),
                            );
                        }
                    }
                }
                s.value()
            };
            let exact = energy_exact(&mask, &p);
            // Naive vs compensated sums of ≤ 900 positive terms (≤ 900·2⁻⁵³ relative), exponents
            // rounded (≤ 745·2⁻⁵² relative per term), products in the subnormal range (absolute).
            assert!((exact - e0).abs() <= 1e-12 * e0 + 1e-300, "{exact} vs {e0}");
            let mut rng = Rng::new(i as u64);
            for _ in 0..12 {
                let (a, b) = (rng.index(w * h), rng.index(w * h));
                if a == b {
                    continue;
                }
                let r = reference_delta(&mask, &kernel, &p, a, b);
                if r.delta != 0.0 {
                    magnitudes.push(r.delta.abs());
                }
                // f64 library reference: the same terms; each exponent y ≤ 745 is rounded
                // with relative error ~2⁻⁵³, moving e^{−y} by ≤ 745·2·2⁻⁵³ ≈ 2e-13 relative.
                let scalar = swap_delta_scalar(&mask, &kernel, &p, a, b);
                assert!(
                    (scalar - r.delta).abs() <= 1e-12 * r.scale,
                    "d={d} σ_s={ss} {w}x{h}: scalar {scalar:e} vs {:e}",
                    r.delta
                );
                // The annealer's f32 ΔE, within the f32 bound (a bug in a path would be off by
                // the size of a term).
                if let Some(fast) = annealer_delta(&mask, &p, 1e-12, a, b) {
                    assert!(
                        (fast - r.delta).abs() <= r.f32_bound,
                        "d={d} σ_s={ss} {w}x{h}: fast {fast:e} vs {:e} (bound {:e})",
                        r.delta,
                        r.f32_bound
                    );
                }
            }
        }
    }
    let (lo, hi) = magnitudes
        .iter()
        .fold((f64::MAX, 0.0f64), |(lo, hi), &m| (lo.min(m), hi.max(m)));
    assert!(
        hi / lo > 1e20,
        "ΔE's only span {lo:e}..{hi:e}: the cases are not stiff"
    );
}

#[test]
fn constant_masks_have_a_labelled_finite_spectrum() {
    for (w, h, d) in [(16, 16, 1), (7, 5, 3), (1, 1, 2)] {
        let mask = Mask::new(w, h, d, vec![0.375; w * h * d]).unwrap();
        let spectra = SpectrumAnalyzer::new().analyze(&mask);
        assert_eq!(spectra.dims.len(), d);
        for dim in &spectra.dims {
            let c = &dim.values;
            assert!(c.spectrum.constant);
            assert_eq!(c.spectrum.label(), Some(CONSTANT_LABEL));
            assert!(c.spectrum.power.iter().all(|v| v.is_finite()));
            assert!(c.low_frequency_power.is_finite());
            let r = &c.radial;
            assert!(r
                .power
                .iter()
                .chain(&r.anisotropy)
                .chain(&r.frequency)
                .all(|v| v.is_finite()));
            for layer in &dim.layers {
                assert!(layer.channel.spectrum.constant && layer.fill.is_finite());
            }
        }
        let ps = power_spectrum(&mask.channel(0), w, h);
        assert!(ps.constant && ps.mean() == 0.0 && ps.label().is_some());
        let radial = radial_profile(&ps);
        assert!(radial.power.iter().all(|v| v.is_finite()));
        assert!(low_frequency_power(&ps).is_finite());
    }
    // One value one ulp away: not constant, and normalised (mean power 1) without overflow.
    let mut values = vec![0.5f32; 64];
    values[9] = f32::from_bits(0.5f32.to_bits() + 1);
    let ps = power_spectrum(&values, 8, 8);
    assert!(!ps.constant && ps.label().is_none());
    assert!((ps.mean() - 1.0).abs() < 1e-9, "{}", ps.mean());
}

// ---------------------------------------------------------------------------------------------
// Property tests.

fn valid_case() -> impl Strategy<Value = (usize, usize, usize, f64, f64, bool, u64, usize, usize)> {
    (
        1usize..=6,
        1usize..=6,
        1usize..=8,
        -0.5f64..2.0,
        -2.0f64..2.0,
        any::<bool>(),
        any::<u64>(),
        0usize..36,
        0usize..36,
    )
        .prop_map(|(w, h, d, li, ls, tor, seed, a, b)| {
            (
                w,
                h,
                d,
                10f64.powf(li),
                10f64.powf(ls),
                tor,
                seed,
                a % (w * h),
                b % (w * h),
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn energy_and_delta_invariants_hold_for_random_valid_parameters(
        (w, h, d, si, ss, tor, seed, a, b) in valid_case()
    ) {
        let p = params(si, ss, tor);
        let mask = Mask::white(w, h, d, seed).unwrap();
        let e0 = energy_exact(&mask, &p);
        prop_assert!(e0.is_finite() && e0 >= 0.0);
        let fast = energy_fast(&mask, &p).unwrap();
        let (lo, hi) = fast.interval();
        prop_assert!(fast.value.is_finite() && fast.value >= 0.0 && lo <= e0 && e0 <= hi);
        let kernel = ImageKernel::new(w, h, si, 1e-12).unwrap();
        let r = reference_delta(&mask, &kernel, &p, a, b);
        let mut after = mask.clone();
        after.swap_pixels(a, b);
        prop_assert_eq!(sorted_values(&after), sorted_values(&mask));
        let e1 = energy_exact(&after, &p);
        // E(after) − E(before): two naive f64 sums of ≤ N² terms (error ≤ N²·2⁻⁵³ each, relative
        // to E) whose exponents carry rounding ≤ 745·2⁻⁵² relative; the kernel drops terms
        // below 1e-12 (its neglected sum per window, twice, times |Δg| ≤ 1).
        let n2 = (w * h * w * h) as f64;
        let tol = (n2 + 2000.0) * EPS * (e0 + e1 + r.scale) + 4.0 * kernel.neglected_sum();
        let scalar = swap_delta_scalar(&mask, &kernel, &p, a, b);
        prop_assert!(((e1 - e0) - scalar).abs() <= tol, "{} vs {scalar}", e1 - e0);
        prop_assert!((scalar - r.delta).abs() <= 1e-12 * r.scale + 1e-300);
        // Swapping back undoes it: ΔE(a, b) after the swap is −ΔE(a, b) before.
        let back = swap_delta_scalar(&after, &kernel, &p, a, b);
        prop_assert!((scalar + back).abs() <= 1e-14 * r.scale, "{scalar} vs {back}");
        if let (Some(f0), Some(f1)) = (
            annealer_delta(&mask, &p, 1e-12, a, b),
            annealer_delta(&after, &p, 1e-12, a, b),
        ) {
            prop_assert!((f0 - r.delta).abs() <= r.f32_bound, "{f0} vs {}", r.delta);
            prop_assert!((f0 + f1).abs() <= 1e-14 * r.scale, "{f0} vs {f1}");
        }
        // The annealer only permutes.
        if let Ok(mut ann) = Annealer::new(mask.clone(), AnnealConfig { params: p, ..AnnealConfig::default() }) {
            let stats = ann.step(Budget::Swaps(300));
            prop_assert!(stats.energy.is_finite() && stats.drift.is_finite());
            prop_assert_eq!(sorted_values(ann.mask()), sorted_values(&mask));
        }
    }
}

/// An invalid input and the parameter name its error must carry.
#[derive(Clone, Debug)]
enum Bad {
    Width(usize),
    Dim(usize),
    SigmaImage(f64),
    SigmaSample(f64),
    Radius(usize),
    SwapsPerPixel(f64),
    StartAcceptance(f64),
    EndRatio(f64),
    Tolerance(f64),
    Seconds(f64),
    VacSigma(f64),
    ValueFraction(f64),
    ValueNeighbours(usize),
    ValueCandidates(usize),
}

fn bad_float() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0]),
        -1e300f64..-1e-300,
    ]
}

fn bad_sigma() -> impl Strategy<Value = f64> {
    prop_oneof![bad_float(), 1e-300f64..9.9e-5, 1.01e6f64..1e300]
}

fn bad_input() -> impl Strategy<Value = Bad> {
    prop_oneof![
        prop_oneof![Just(0usize), 4097usize..1_000_000].prop_map(Bad::Width),
        prop_oneof![Just(0usize), 9usize..1000].prop_map(Bad::Dim),
        bad_sigma().prop_map(Bad::SigmaImage),
        bad_sigma().prop_map(Bad::SigmaSample),
        prop_oneof![Just(0usize), 17usize..10_000].prop_map(Bad::Radius),
        prop_oneof![bad_float(), 1.01e9f64..1e300].prop_map(Bad::SwapsPerPixel),
        prop_oneof![bad_float(), 1.0f64..1e10].prop_map(Bad::StartAcceptance),
        prop_oneof![bad_float(), 1.0001f64..1e10].prop_map(Bad::EndRatio),
        prop_oneof![bad_float(), 1.0f64..1e10].prop_map(Bad::Tolerance),
        bad_float().prop_map(Bad::Seconds),
        prop_oneof![bad_float(), 1000.5f64..1e300].prop_map(Bad::VacSigma),
        prop_oneof![
            prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
            -1e300f64..-1e-300,
            1.0001f64..1e10
        ]
        .prop_map(Bad::ValueFraction),
        prop_oneof![Just(0usize), 4097usize..1_000_000].prop_map(Bad::ValueNeighbours),
        prop_oneof![Just(0usize), 17usize..1_000_000].prop_map(Bad::ValueCandidates),
    ]
}

fn expect_named(
    r: Result<impl std::fmt::Debug, Error>,
    name: &str,
    value: &str,
) -> Result<(), TestCaseError> {
    match r {
        Err(e @ Error::InvalidParameter { .. }) => {
            let msg = e.to_string();
            prop_assert!(msg.contains(&format!("{name} = {value}")), "{msg}");
            Ok(())
        }
        other => Err(TestCaseError::fail(format!("{name} = {value}: {other:?}"))),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn invalid_parameters_are_rejected_by_name_never_by_panic(bad in bad_input()) {
        let mask = || Mask::white(4, 3, 2, 1).unwrap();
        let config = AnnealConfig::default();
        let geometric = |spp: f64, acc: f64, end: f64| Schedule::Geometric {
            swaps_per_pixel: spp,
            start_acceptance: acc,
            end_ratio: end,
        };
        match bad {
            Bad::Width(w) => {
                expect_named(Mask::white(w, 2, 1, 0), "width", &w.to_string())?;
                expect_named(Mask::stratified(2, w, 1, 0), "height", &w.to_string())?;
                let p = EnergyParams::default();
                expect_named(FastEnergy::new(w, 2, 1, &p, 1e-4), "width", &w.to_string())?;
                let spec = GenerateSpec { width: w, ..GenerateSpec::default() };
                expect_named(generate(&spec), "width", &w.to_string())?;
            }
            Bad::Dim(d) => {
                expect_named(Mask::white(2, 2, d, 0), "dim", &d.to_string())?;
                let spec = GenerateSpec { dim: d, ..GenerateSpec::default() };
                expect_named(generate(&spec), "dim", &d.to_string())?;
            }
            Bad::SigmaImage(v) | Bad::SigmaSample(v) => {
                let (name, p) = match bad {
                    Bad::SigmaImage(_) => ("sigma_i", EnergyParams { sigma_image: v, ..EnergyParams::default() }),
                    _ => ("sigma_s", EnergyParams { sigma_sample: v, ..EnergyParams::default() }),
                };
                let value = v.to_string();
                expect_named(p.validate(), name, &value)?;
                expect_named(energy_fast(&mask(), &p), name, &value)?;
                expect_named(FastEnergy::new(4, 3, 2, &p, 1e-4), name, &value)?;
                expect_named(Annealer::new(mask(), AnnealConfig { params: p, ..config }), name, &value)?;
                let mut ann = Annealer::new(mask(), config).unwrap();
                expect_named(ann.set_params(p), name, &value)?;
                let spec = GenerateSpec { width: 4, height: 3, params: p, ..GenerateSpec::default() };
                expect_named(generate(&spec), name, &value)?;
            }
            Bad::Radius(r) => {
                let c = AnnealConfig { proposal: Proposal::Local { radius: r }, ..config };
                expect_named(Annealer::new(mask(), c), "radius", &r.to_string())?;
            }
            Bad::SwapsPerPixel(v) => {
                let c = AnnealConfig { schedule: geometric(v, 0.2, 1e-3), ..config };
                expect_named(Annealer::new(mask(), c), "swaps_per_pixel", &v.to_string())?;
                let c = AnnealConfig { schedule: Schedule::Greedy { swaps_per_pixel: v }, ..config };
                expect_named(Annealer::new(mask(), c), "swaps_per_pixel", &v.to_string())?;
            }
            Bad::StartAcceptance(v) => {
                let c = AnnealConfig { schedule: geometric(256.0, v, 1e-3), ..config };
                expect_named(Annealer::new(mask(), c), "start_acceptance", &v.to_string())?;
            }
            Bad::EndRatio(v) => {
                let c = AnnealConfig { schedule: geometric(256.0, 0.2, v), ..config };
                expect_named(Annealer::new(mask(), c), "end_ratio", &v.to_string())?;
            }
            Bad::ValueFraction(v) => {
                let vm = ValueMoves { fraction: v, ..ValueMoves::default() };
                let c = AnnealConfig { value_moves: vm, ..config };
                expect_named(Annealer::new(mask(), c), "value_fraction", &v.to_string())?;
                let spec = GenerateSpec { width: 4, height: 3, value_moves: vm, ..GenerateSpec::default() };
                expect_named(generate(&spec), "value_fraction", &v.to_string())?;
            }
            Bad::ValueNeighbours(k) => {
                let vm = ValueMoves { neighbours: k, ..ValueMoves::default() };
                let c = AnnealConfig { value_moves: vm, ..config };
                expect_named(Annealer::new(mask(), c), "value_neighbours", &k.to_string())?;
            }
            Bad::ValueCandidates(k) => {
                let vm = ValueMoves { candidates: k, ..ValueMoves::default() };
                let c = AnnealConfig { value_moves: vm, ..config };
                expect_named(Annealer::new(mask(), c), "value_candidates", &k.to_string())?;
            }
            Bad::Tolerance(v) => {
                let c = AnnealConfig { tolerance: v, ..config };
                expect_named(Annealer::new(mask(), c), "tolerance", &v.to_string())?;
                expect_named(ImageKernel::new(4, 3, 2.1, v), "tolerance", &v.to_string())?;
                let p = EnergyParams::default();
                expect_named(FastEnergy::new(4, 3, 2, &p, v), "tolerance", &v.to_string())?;
            }
            Bad::Seconds(v) => {
                let spec = GenerateSpec {
                    width: 4,
                    height: 3,
                    budget: Some(Budget::Seconds(v)),
                    ..GenerateSpec::default()
                };
                expect_named(generate(&spec), "seconds", &v.to_string())?;
                // A step with such a budget does nothing (and does not panic).
                let mut ann = Annealer::new(mask(), config).unwrap();
                let s = ann.step(Budget::Seconds(v));
                prop_assert_eq!(s.swaps_tried, 0);
            }
            Bad::VacSigma(v) => {
                expect_named(void_and_cluster(8, 8, v, 1), "sigma", &v.to_string())?;
            }
        }
    }
}
