//! TEMPORARY stand-ins with the contract's names, used until the core, spectrum and render
//! modules land. Removed before the app is called done.
#![allow(dead_code, missing_docs)]

use std::time::Instant;

use crate::error::Result;
use crate::mask::{EnergyParams, Mask};
use crate::rng::Rng;

#[derive(Clone, Copy, Debug)]
pub enum Proposal {
    Global,
    Local { radius: usize },
}

#[derive(Clone, Copy, Debug)]
pub enum Schedule {
    Geometric,
    Greedy,
}

#[derive(Clone, Debug)]
pub struct AnnealConfig {
    pub params: EnergyParams,
    pub proposal: Proposal,
    pub schedule: Schedule,
    pub seed: u64,
}

impl Default for AnnealConfig {
    fn default() -> Self {
        AnnealConfig {
            params: EnergyParams::default(),
            proposal: Proposal::Local { radius: 3 },
            schedule: Schedule::Greedy,
            seed: 1,
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub enum Budget {
    Swaps(u64),
    Seconds(f64),
}

#[derive(Clone, Copy, Debug, Default)]
pub struct StepStats {
    pub swaps_tried: u64,
    pub swaps_accepted: u64,
    pub energy: f64,
    pub elapsed_seconds: f64,
    pub temperature: f64,
    pub drift: f64,
    pub converged: bool,
}

pub struct Annealer {
    mask: Mask,
    config: AnnealConfig,
    rng: Rng,
    energy: f64,
}

fn pair_term(mask: &Mask, p: &EnergyParams, a: usize, b: usize, va: &[f32], vb: &[f32]) -> f64 {
    let w = mask.width() as i64;
    let h = mask.height() as i64;
    let (ax, ay) = ((a as i64) % w, (a as i64) / w);
    let (bx, by) = ((b as i64) % w, (b as i64) / w);
    let dx = (ax - bx).rem_euclid(w).min((bx - ax).rem_euclid(w)) as f64;
    let dy = (ay - by).rem_euclid(h).min((by - ay).rem_euclid(h)) as f64;
    let ds2: f64 = va
        .iter()
        .zip(vb)
        .map(|(x, y)| ((x - y) as f64).powi(2))
        .sum();
    let d = mask.dim() as f64;
    (-(dx * dx + dy * dy) / (p.sigma_image * p.sigma_image)
        - ds2.sqrt().powf(d / 2.0) / (p.sigma_sample * p.sigma_sample))
        .exp()
}

impl Annealer {
    pub fn new(mask: Mask, config: AnnealConfig) -> Result<Annealer> {
        config.params.validate()?;
        let rng = Rng::new(config.seed);
        Ok(Annealer {
            mask,
            config,
            rng,
            energy: 0.0,
        })
    }

    fn local_energy(&self, i: usize, v: &[f32], skip: usize) -> f64 {
        let w = self.mask.width() as i64;
        let h = self.mask.height() as i64;
        let r = 3i64.min(w / 2).min(h / 2);
        let (x, y) = ((i as i64) % w, (i as i64) / w);
        let mut e = 0.0;
        for dy in -r..=r {
            for dx in -r..=r {
                let j = ((y + dy).rem_euclid(h) * w + (x + dx).rem_euclid(w)) as usize;
                if j != i && j != skip {
                    e += pair_term(&self.mask, &self.config.params, i, j, v, self.mask.pixel(j));
                }
            }
        }
        e
    }

    pub fn step(&mut self, budget: Budget) -> StepStats {
        let start = Instant::now();
        let n = self.mask.pixel_count();
        let mut stats = StepStats::default();
        loop {
            match budget {
                Budget::Swaps(s) if stats.swaps_tried >= s => break,
                Budget::Seconds(t) if start.elapsed().as_secs_f64() >= t => break,
                _ => {}
            }
            let a = self.rng.index(n);
            let b = self.rng.index(n);
            stats.swaps_tried += 1;
            if a == b {
                continue;
            }
            let va = self.mask.pixel(a).to_vec();
            let vb = self.mask.pixel(b).to_vec();
            let before = self.local_energy(a, &va, b) + self.local_energy(b, &vb, a);
            let after = self.local_energy(a, &vb, b) + self.local_energy(b, &va, a);
            if after < before {
                self.mask.swap_pixels(a, b);
                self.energy += 2.0 * (after - before);
                stats.swaps_accepted += 1;
            }
        }
        stats.energy = self.energy;
        stats.elapsed_seconds = start.elapsed().as_secs_f64();
        stats
    }

    pub fn mask(&self) -> &Mask {
        &self.mask
    }

    pub fn energy(&self) -> f64 {
        self.energy
    }

    pub fn set_params(&mut self, params: EnergyParams) -> Result<()> {
        params.validate()?;
        self.config.params = params;
        Ok(())
    }
}

/// Per-dimension spectrum figures (stand-in for crate::spectrum).
pub struct DimSpectrum {
    pub width: usize,
    pub height: usize,
    /// DC-centred power, white noise averages 1.
    pub power: Vec<f64>,
    pub radial: Vec<f64>,
    pub anisotropy: Vec<f64>,
    pub low_frequency_power: f64,
}

pub struct SpectrumAnalyzer {
    planner: rustfft::FftPlanner<f64>,
}

impl SpectrumAnalyzer {
    pub fn new() -> Self {
        SpectrumAnalyzer {
            planner: rustfft::FftPlanner::new(),
        }
    }

    pub fn power(&mut self, values: &[f32], w: usize, h: usize) -> DimSpectrum {
        use rustfft::num_complex::Complex;
        let n = (w * h) as f64;
        let mean = values.iter().map(|&v| v as f64).sum::<f64>() / n;
        let var = values
            .iter()
            .map(|&v| (v as f64 - mean).powi(2))
            .sum::<f64>()
            / n;
        let mut buf: Vec<Complex<f64>> = values
            .iter()
            .map(|&v| Complex::new(v as f64 - mean, 0.0))
            .collect();
        let row = self.planner.plan_fft_forward(w);
        for r in buf.chunks_mut(w) {
            row.process(r);
        }
        let col = self.planner.plan_fft_forward(h);
        let mut c = vec![Complex::new(0.0, 0.0); h];
        for x in 0..w {
            for y in 0..h {
                c[y] = buf[y * w + x];
            }
            col.process(&mut c);
            for y in 0..h {
                buf[y * w + x] = c[y];
            }
        }
        let norm = if var > 0.0 { 1.0 / (n * var) } else { 0.0 };
        let mut power = vec![0.0; w * h];
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = ((x + w / 2) % w, (y + h / 2) % h);
                power[cy * w + cx] = buf[y * w + x].norm_sqr() * norm;
            }
        }
        let rmax = (w.min(h) / 2).max(1);
        let mut sum = vec![0.0; rmax];
        let mut sq = vec![0.0; rmax];
        let mut cnt = vec![0.0; rmax];
        for y in 0..h {
            for x in 0..w {
                let fx = x as f64 - (w / 2) as f64;
                let fy = y as f64 - (h / 2) as f64;
                let r = (fx * fx + fy * fy).sqrt().round() as usize;
                if r < rmax {
                    let p = power[y * w + x];
                    sum[r] += p;
                    sq[r] += p * p;
                    cnt[r] += 1.0;
                }
            }
        }
        let radial: Vec<f64> = (0..rmax)
            .map(|r| if cnt[r] > 0.0 { sum[r] / cnt[r] } else { 0.0 })
            .collect();
        let anisotropy = (0..rmax)
            .map(|r| {
                if cnt[r] > 1.0 && radial[r] > 0.0 {
                    let v = sq[r] / cnt[r] - radial[r] * radial[r];
                    10.0 * (v.max(1e-300) / (radial[r] * radial[r])).log10()
                } else {
                    0.0
                }
            })
            .collect();
        let lf_r = rmax / 4;
        let lf = radial[1..=lf_r.max(1).min(rmax - 1)].iter().sum::<f64>() / lf_r.max(1) as f64;
        DimSpectrum {
            width: w,
            height: h,
            power,
            radial,
            anisotropy,
            low_frequency_power: lf,
        }
    }
}

/// Stand-in scene.
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: &'static str,
    pub dims: usize,
}

impl Scene {
    pub fn dims(&self) -> usize {
        self.dims
    }
}

pub fn scenes() -> Vec<Scene> {
    vec![
        Scene {
            name: "soft-shadows",
            dims: 2,
        },
        Scene {
            name: "motion-blur",
            dims: 1,
        },
    ]
}

pub enum Offsets {
    Blue(Mask),
    White { seed: u64 },
    None,
}

#[derive(Clone, Copy, Debug)]
pub struct PassStats {
    pub spp: u32,
    pub seconds: f64,
}

pub struct Renderer {
    scene: Scene,
    w: usize,
    h: usize,
    offsets: Offsets,
    seed: u64,
    sum: Vec<f32>,
    spp: u32,
}

impl Renderer {
    pub fn new(scene: &Scene, w: usize, h: usize, offsets: Offsets, seed: u64) -> Result<Renderer> {
        Ok(Renderer {
            scene: scene.clone(),
            w,
            h,
            offsets,
            seed,
            sum: vec![0.0; w * h],
            spp: 0,
        })
    }

    pub fn add_pass(&mut self) -> PassStats {
        let start = Instant::now();
        let p = self.spp as f64;
        let base = [(p * 0.754_877_666).fract(), (p * 0.569_840_29).fract()];
        let d = self.scene.dims;
        for y in 0..self.h {
            for x in 0..self.w {
                let off: Vec<f64> = match &self.offsets {
                    Offsets::Blue(m) => m
                        .at_wrapped(x as i64, y as i64)
                        .iter()
                        .map(|&v| v as f64)
                        .collect(),
                    Offsets::White { seed } => {
                        let mut r = Rng::new(crate::rng::derive_seed(
                            *seed ^ self.seed,
                            (y * self.w + x) as u64,
                        ));
                        (0..d).map(|_| r.next_f64()).collect()
                    }
                    Offsets::None => vec![0.0; d],
                };
                let u = (base[0] + off[0]).fract();
                let v = if d > 1 {
                    (base[1] + off[1]).fract()
                } else {
                    0.5
                };
                let fx = x as f64 / self.w as f64 - 0.5 + 0.3 * (u - 0.5);
                let fy = y as f64 / self.h as f64 - 0.5 + 0.3 * (v - 0.5);
                let lit = if fx * fx + fy * fy < 0.06 { 0.1 } else { 0.9 };
                self.sum[y * self.w + x] += lit as f32;
            }
        }
        self.spp += 1;
        PassStats {
            spp: self.spp,
            seconds: start.elapsed().as_secs_f64(),
        }
    }

    pub fn image_srgb(&self) -> image::RgbImage {
        let n = self.spp.max(1) as f32;
        image::RgbImage::from_fn(self.w as u32, self.h as u32, |x, y| {
            let v = (self.sum[(y as usize) * self.w + x as usize] / n * 255.0) as u8;
            image::Rgb([v, v, v])
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Npy,
    Png8,
    Png16,
    Exr,
}

#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Sidecar {
    pub extra: serde_json::Map<String, serde_json::Value>,
}

pub fn write_mask(
    path: &std::path::Path,
    mask: &Mask,
    format: Format,
    sidecar: &Sidecar,
    overwrite: bool,
) -> Result<()> {
    use crate::error::Error;
    if path.exists() && !overwrite {
        return Err(Error::file(path, "exists"));
    }
    let bytes = match format {
        Format::Npy => {
            let header = format!(
                "{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}, {}), }}",
                mask.height(),
                mask.width(),
                mask.dim()
            );
            let mut h = header.into_bytes();
            while (h.len() + 11) % 64 != 0 {
                h.push(b' ');
            }
            h.push(b'\n');
            let mut out = b"\x93NUMPY\x01\x00".to_vec();
            out.extend_from_slice(&(h.len() as u16).to_le_bytes());
            out.extend_from_slice(&h);
            for v in mask.values() {
                out.extend_from_slice(&v.to_le_bytes());
            }
            out
        }
        _ => {
            let img =
                image::GrayImage::from_fn(mask.width() as u32, mask.height() as u32, |x, y| {
                    image::Luma([
                        (mask.pixel(y as usize * mask.width() + x as usize)[0] * 256.0) as u8,
                    ])
                });
            let mut out = Vec::new();
            img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
                .map_err(|e| Error::file(path, e.to_string()))?;
            out
        }
    };
    std::fs::write(path, bytes).map_err(|e| Error::file(path, e.to_string()))?;
    let json =
        serde_json::to_string_pretty(sidecar).map_err(|e| Error::file(path, e.to_string()))?;
    std::fs::write(path.with_extension("json"), json)
        .map_err(|e| Error::file(path, e.to_string()))?;
    Ok(())
}

pub fn read_mask(path: &std::path::Path) -> Result<Mask> {
    use crate::error::Error;
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, e.to_string()))?;
    if !bytes.starts_with(b"\x93NUMPY") {
        return Err(Error::file(path, "not a .npy file"));
    }
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = String::from_utf8_lossy(&bytes[10..10 + hlen]).to_string();
    let shape: Vec<usize> = header
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .map(|s| s.split(',').filter_map(|t| t.trim().parse().ok()).collect())
        .unwrap_or_default();
    let (h, w, d) = match shape[..] {
        [h, w] => (h, w, 1),
        [h, w, d] => (h, w, d),
        _ => return Err(Error::file(path, "shape")),
    };
    let values = bytes[10 + hlen..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Mask::new(w, h, d, values)
}
