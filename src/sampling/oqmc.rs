//! OpenQMC, the Academy Software Foundation's sampler library (Framestore's production
//! samplers), through the `openqmc-rs` crate (Apache-2.0, a bit-exact port; its NOTICE ships
//! with the binary, see `bluenoise --licences`).
//!
//! Pixel (x, y) at pass k is OpenQMC's sampler `S::new(x, y, 0, k)`, moved into a domain
//! keyed by the seed (`new_domain(seed key)`: another scramble, and for the blue-noise
//! variants another toroidal shift of their tables); dimensions 4g..4g+3 are drawn from its
//! child domain g (`new_domain(g).draw_sample::<4>()`), the library's own padding. The
//! variants:
//! - `SobolSampler`: Owen-scrambled Sobol, decorrelated per pixel (white noise between pixels,
//!   the reference);
//! - `SobolBnSampler`, `LatticeBnSampler`, `PmjBnSampler`: Sobol, a rank-1 lattice and
//!   progressive multi-jittered (0,2) points, each given per-pixel scramble keys and index
//!   ranks from one 256 × 256 table (after Belcour & Heitz) so that the pixels' errors are
//!   blue noise at every prefix: progressive, one table for every spp.
//!
//! OpenQMC encodes pixels in 8 bits per axis: the samplers tile every 256 pixels. Sample
//! indices above 2^16 move to a new pattern (the library's rule); passes wrap at 2^31.

use ::openqmc::{
    LatticeBnSampler, PmjBnSampler, Sampler as OqmcSampler, SamplerImpl, SobolBnSampler,
    SobolSampler,
};

use super::registry::SamplerKind;

/// Side of the tile the OpenQMC samplers repeat on.
pub const OPENQMC_TILE: usize = 256;

/// Which OpenQMC sampler.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OpenQmcVariant {
    /// `SobolSampler`: Owen-scrambled Sobol, independent between pixels.
    Sobol,
    /// `SobolBnSampler`: the same sequence with blue-noise keys and ranks.
    SobolBn,
    /// `LatticeBnSampler`: a rank-1 lattice with blue-noise shifts and ranks.
    LatticeBn,
    /// `PmjBnSampler`: progressive multi-jittered (0,2) points with blue-noise keys and ranks.
    PmjBn,
}

/// One of OpenQMC's samplers, seeded (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OpenQmc {
    variant: OpenQmcVariant,
    seed: u64,
    /// The root domain key derived from the seed.
    seed_key: i32,
}

impl OpenQmc {
    /// The sampler `variant` with its domain decided by `seed`.
    pub fn new(variant: OpenQmcVariant, seed: u64) -> Self {
        let seed_key = super::sobol::hash3(seed, 0x0E9E_2C00, 0) as i32;
        OpenQmc {
            variant,
            seed,
            seed_key,
        }
    }

    /// Which sampler.
    pub fn variant(&self) -> OpenQmcVariant {
        self.variant
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Its entry in the registry.
    pub fn kind(&self) -> SamplerKind {
        match self.variant {
            OpenQmcVariant::Sobol => SamplerKind::OpenQmcSobol,
            OpenQmcVariant::SobolBn => SamplerKind::OpenQmcSobolBn,
            OpenQmcVariant::LatticeBn => SamplerKind::OpenQmcLatticeBn,
            OpenQmcVariant::PmjBn => SamplerKind::OpenQmcPmjBn,
        }
    }

    /// Sample `pass` of pixel (x, y), written to `out` (one value per dimension).
    #[inline]
    pub fn sample(&self, x: usize, y: usize, pass: u64, out: &mut [f32]) {
        // Pixels are encoded modulo 256 by the library; passes wrap at 2^31 (its index is an
        // i32 that must not be negative).
        let (x, y) = ((x % OPENQMC_TILE) as i32, (y % OPENQMC_TILE) as i32);
        let index = (pass & 0x7fff_ffff) as i32;
        match self.variant {
            OpenQmcVariant::Sobol => {
                draw::<_>(SobolSampler::new(x, y, 0, index), self.seed_key, out)
            }
            OpenQmcVariant::SobolBn => {
                draw::<_>(SobolBnSampler::new(x, y, 0, index), self.seed_key, out)
            }
            OpenQmcVariant::LatticeBn => {
                draw::<_>(LatticeBnSampler::new(x, y, 0, index), self.seed_key, out)
            }
            OpenQmcVariant::PmjBn => {
                draw::<_>(PmjBnSampler::new(x, y, 0, index), self.seed_key, out)
            }
        }
    }
}

/// Dimensions 4g..4g+3 of `out` from child domain g of the seed's domain under `root`.
#[inline]
fn draw<T: SamplerImpl>(root: OqmcSampler<T>, seed_key: i32, out: &mut [f32]) {
    let seeded = root.new_domain(seed_key);
    for (g, chunk) in out.chunks_mut(4).enumerate() {
        let values = seeded.new_domain(g as i32).draw_sample_f32::<4>();
        chunk.copy_from_slice(&values[..chunk.len()]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [OpenQmcVariant; 4] = [
        OpenQmcVariant::Sobol,
        OpenQmcVariant::SobolBn,
        OpenQmcVariant::LatticeBn,
        OpenQmcVariant::PmjBn,
    ];

    /// The values are the library's own for the seed's domain, the tile repeats every 256
    /// pixels and seeds give other values.
    #[test]
    fn samples_are_the_librarys_and_the_tile_wraps() {
        let q = OpenQmc::new(OpenQmcVariant::SobolBn, 5);
        let mut a = [0.0f32; 6];
        q.sample(3, 9, 2, &mut a);
        let root = SobolBnSampler::new(3, 9, 0, 2).new_domain(q.seed_key);
        let first = root.new_domain(0).draw_sample_f32::<4>();
        let second = root.new_domain(1).draw_sample_f32::<4>();
        assert_eq!(a[..4], first);
        assert_eq!(a[4..], second[..2]);
        for v in ALL {
            let q = OpenQmc::new(v, 5);
            let (mut b, mut c) = ([0.0f32; 3], [0.0f32; 3]);
            q.sample(3, 9, 2, &mut b);
            q.sample(3 + 256, 9 + 512, 2, &mut c);
            assert_eq!(b, c, "{v:?}");
            OpenQmc::new(v, 6).sample(3, 9, 2, &mut c);
            assert_ne!(b, c, "{v:?}");
            assert!(b.iter().all(|s| (0.0..1.0).contains(s)));
        }
    }

    /// Every variant's pixel is stratified at 16 samples in its first two dimensions (one
    /// value per 1/16 of each).
    #[test]
    fn a_pixel_is_stratified_at_sixteen_samples() {
        for v in ALL {
            let q = OpenQmc::new(v, 1);
            let mut s = [0.0f32; 2];
            for d in 0..2 {
                let mut cells: Vec<usize> = (0..16)
                    .map(|k| {
                        q.sample(40, 7, k, &mut s);
                        (s[d] * 16.0) as usize
                    })
                    .collect();
                cells.sort_unstable();
                assert_eq!(cells, (0..16).collect::<Vec<_>>(), "{v:?} dim {d}");
            }
        }
    }
}
