//! Golden masks: the exact output of fixed-seed runs of every method, start and annealer path,
//! pinned by a hash of their values' bits.
//!
//! This is a characterisation test, not a correctness test (the invariant tests beside each
//! module are those): it fails on *any* change of the swaps made for a seed, which is what a
//! refactoring of the annealer must not cause. A change of the algorithm that is meant
//! (another proposal scheme, a new parallel layout) updates these hashes in the same commit,
//! together with [`crate::mask::ANNEALER_REVISION`]. The masks depend on IEEE arithmetic only
//! (every SIMD copy of the hot loops performs the same operations in the same order, tested in
//! `tests/core.rs`) and on the platform's `exp` and `powf`, correctly rounded in practice on
//! the x86-64 Linux machines the project runs on.

use crate::mask::{generate, GenerateSpec, Init, Method, Schedule, ValueMoves};

/// FNV-1a over the values' bits, with the shape.
fn fingerprint(mask: &crate::mask::Mask) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let shape = [mask.width() as u32, mask.height() as u32, mask.dim() as u32];
    for word in shape
        .into_iter()
        .chain(mask.values().iter().map(|v| v.to_bits()))
    {
        for byte in word.to_le_bytes() {
            h ^= byte as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// The cases: (name, spec). 32×32 is the smallest size the tiled annealer tiles with strips at
/// the default σ_i, so the threads = 2 cases take the tiled path with parallel value moves.
fn cases() -> Vec<(String, GenerateSpec)> {
    let mut out = Vec::new();
    for dim in 1..=4 {
        for threads in [1, 2] {
            for init in [Init::White, Init::Stratified, Init::Ordered] {
                let base = GenerateSpec {
                    width: 32,
                    height: 32,
                    dim,
                    seed: 7,
                    threads,
                    init,
                    schedule: Schedule::default().with_swaps_per_pixel(8.0),
                    ..GenerateSpec::default()
                };
                let name = format!("d{dim}_t{threads}_{init}");
                out.push((name.clone(), base));
                out.push((
                    format!("{name}_greedy"),
                    GenerateSpec {
                        schedule: Schedule::Greedy {
                            swaps_per_pixel: 8.0,
                        },
                        ..base
                    },
                ));
                out.push((
                    format!("{name}_local"),
                    GenerateSpec {
                        value_moves: ValueMoves::OFF,
                        ..base
                    },
                ));
                out.push((
                    format!("{name}_unsteered"),
                    GenerateSpec {
                        value_moves: ValueMoves {
                            candidates: 1,
                            ..ValueMoves::default()
                        },
                        ..base
                    },
                ));
            }
        }
        out.push((
            format!("d{dim}_white_noise"),
            GenerateSpec {
                width: 32,
                height: 32,
                dim,
                seed: 3,
                method: Method::White,
                ..GenerateSpec::default()
            },
        ));
    }
    out.push((
        "vac".to_string(),
        GenerateSpec {
            width: 32,
            height: 32,
            dim: 1,
            seed: 3,
            method: Method::VoidAndCluster,
            ..GenerateSpec::default()
        },
    ));
    out
}

/// The fingerprints of [`cases`], in order.
const GOLDEN: &[u64] = &[
    0xcbec1d19929fd20c, // d1_t1_white
    0xd5cf7c2d9aeccdf0, // d1_t1_white_greedy
    0x98cfbc3aa7d35574, // d1_t1_white_local
    0x2ff1d20c82d9f9b0, // d1_t1_white_unsteered
    0xab2f83783c918da4, // d1_t1_stratified
    0x670f99496ab540bc, // d1_t1_stratified_greedy
    0x45e3e15fd284cfc4, // d1_t1_stratified_local
    0x16eb8756864993c8, // d1_t1_stratified_unsteered
    0x8862db994871e084, // d1_t1_ordered
    0x884bce530cd408d0, // d1_t1_ordered_greedy
    0xb5f96d3debf3d9a0, // d1_t1_ordered_local
    0x3d5a6b5b98227038, // d1_t1_ordered_unsteered
    0x2df679918663d7a0, // d1_t2_white
    0x6a62093dd982f1cc, // d1_t2_white_greedy
    0xff5581345c3e1484, // d1_t2_white_local
    0xceb9e9d01714d8e0, // d1_t2_white_unsteered
    0xbfc1344867027c48, // d1_t2_stratified
    0x9847f515af07d008, // d1_t2_stratified_greedy
    0x559ef5a340f33a40, // d1_t2_stratified_local
    0xbc4214a11cf15a70, // d1_t2_stratified_unsteered
    0x22122f4051ae5f0c, // d1_t2_ordered
    0x99335e1d235bc4b0, // d1_t2_ordered_greedy
    0xf5e44f9244d94ca0, // d1_t2_ordered_local
    0x64f4d42f2d99cb18, // d1_t2_ordered_unsteered
    0xa372bdbc1f43496a, // d1_white_noise
    0x6a1cd7730d0c7667, // d2_t1_white
    0xb3bef2f211c3f863, // d2_t1_white_greedy
    0x7b5e49b112a0df7b, // d2_t1_white_local
    0x147abfb277498cbb, // d2_t1_white_unsteered
    0x1713e0ccde2286a7, // d2_t1_stratified
    0xd16123cb1b3dd647, // d2_t1_stratified_greedy
    0xdad65d8ecd5d8493, // d2_t1_stratified_local
    0x8b3949cae6caa963, // d2_t1_stratified_unsteered
    0x469312ad10d4fd33, // d2_t1_ordered
    0xbb46df64f10caa1f, // d2_t1_ordered_greedy
    0xc7b48e9c71a3cb6f, // d2_t1_ordered_local
    0x22fe8be74d592747, // d2_t1_ordered_unsteered
    0x24633ec876cfad6b, // d2_t2_white
    0xa2fdc031f5d037a3, // d2_t2_white_greedy
    0x0a3f284d77f54ba3, // d2_t2_white_local
    0xe4819dc3450c3033, // d2_t2_white_unsteered
    0xffcd989762dd31df, // d2_t2_stratified
    0xce4081f73fdfb977, // d2_t2_stratified_greedy
    0x225cf866ec7277ff, // d2_t2_stratified_local
    0x1683c919605f2ceb, // d2_t2_stratified_unsteered
    0xeb056c94e3eb3f57, // d2_t2_ordered
    0x65f10620620fad0f, // d2_t2_ordered_greedy
    0x040a8e873948f5cb, // d2_t2_ordered_local
    0xea6a644bc8541c37, // d2_t2_ordered_unsteered
    0x9f033eafe1851914, // d2_white_noise
    0xfaa15901b4a7ec59, // d3_t1_white
    0x2953ebf6fdb54875, // d3_t1_white_greedy
    0xaf9c6381c23fd0d5, // d3_t1_white_local
    0x618674996d823b15, // d3_t1_white_unsteered
    0x725125cd62963296, // d3_t1_stratified
    0x4086d220ddee8976, // d3_t1_stratified_greedy
    0xbf106b766e4a6c86, // d3_t1_stratified_local
    0x63035b6980a1ca2a, // d3_t1_stratified_unsteered
    0x705702892f74b3f6, // d3_t1_ordered
    0xece28f766c485d26, // d3_t1_ordered_greedy
    0x375af10b2c827a72, // d3_t1_ordered_local
    0x5283c7dbde0cd4de, // d3_t1_ordered_unsteered
    0xf85ee2b824ba8b4d, // d3_t2_white
    0xb54fe9f642ab61cd, // d3_t2_white_greedy
    0x7a5f52152c87a2d1, // d3_t2_white_local
    0xaacaf8465babbfc1, // d3_t2_white_unsteered
    0xb00814f40d3d62ce, // d3_t2_stratified
    0xe0ce58514727724a, // d3_t2_stratified_greedy
    0x40d48d20055bff26, // d3_t2_stratified_local
    0x6713c4dbf43ef82a, // d3_t2_stratified_unsteered
    0xdc1b8665fb52f8de, // d3_t2_ordered
    0xc2c2986555592536, // d3_t2_ordered_greedy
    0x4a54ef27b78832ea, // d3_t2_ordered_local
    0x386173efe5ef827a, // d3_t2_ordered_unsteered
    0xab450c4be76e7c5a, // d3_white_noise
    0xdb290ab9ccf49491, // d4_t1_white
    0x50f051643d4321f9, // d4_t1_white_greedy
    0x19a2fa7427c5b39d, // d4_t1_white_local
    0xdf59ce1d595a2c85, // d4_t1_white_unsteered
    0x1e5d390c938a009d, // d4_t1_stratified
    0x555176e5098f3e95, // d4_t1_stratified_greedy
    0x2c97e8297067c8d9, // d4_t1_stratified_local
    0xce62c479a60de96d, // d4_t1_stratified_unsteered
    0xaa2a7ab4a2560201, // d4_t1_ordered
    0xf94189b080aef4f1, // d4_t1_ordered_greedy
    0xe72ccd76a2cbf3f5, // d4_t1_ordered_local
    0xa3b96257ccc4d745, // d4_t1_ordered_unsteered
    0xcf3112384fa2d3e5, // d4_t2_white
    0xd4f49892ce638935, // d4_t2_white_greedy
    0x93e6b6b27b9ffba1, // d4_t2_white_local
    0x4cf7117b88536385, // d4_t2_white_unsteered
    0x1b5ebb6d190a0905, // d4_t2_stratified
    0xf05deb51ff860a75, // d4_t2_stratified_greedy
    0x159de0cf399f10b1, // d4_t2_stratified_local
    0x0d2aca229e8e9ec5, // d4_t2_stratified_unsteered
    0x6bac6d737743c319, // d4_t2_ordered
    0xd720f9510d0a9bfd, // d4_t2_ordered_greedy
    0x40790d2bb72a654d, // d4_t2_ordered_local
    0xc8a4f44f85a38c7d, // d4_t2_ordered_unsteered
    0x75dfe6c496dfb450, // d4_white_noise
    0x9bbb16a41abb2acc, // vac
];

#[test]
fn fixed_seed_masks_are_unchanged() {
    let got: Vec<(String, u64)> = cases()
        .into_iter()
        .map(|(name, spec)| {
            let mask = generate(&spec).unwrap();
            (name, fingerprint(&mask))
        })
        .collect();
    let listing: String = got
        .iter()
        .map(|(name, h)| format!("    0x{h:016x}, // {name}\n"))
        .collect();
    assert!(
        got.iter().map(|g| g.1).eq(GOLDEN.iter().copied()),
        "the masks of fixed seeds changed; if that is meant, bump ANNEALER_REVISION and \
         replace GOLDEN with:\n{listing}"
    );
}
