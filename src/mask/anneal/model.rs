//! The energy machinery of one set of parameters (kernel, offset tables, padded planes, the
//! parallel tiling) and ΔE of a swap through it.

use std::sync::Arc;

use crate::error::Result;
use crate::mask::anneal::config::Proposal;
use crate::mask::anneal::tiling::Tiling;
use crate::mask::energy::delta::{delta_fused, delta_two_pass, wrap_offset, LocalTables};
use crate::mask::energy::kernel::ImageKernel;
use crate::mask::energy::params::{EnergyParams, SampleDistance};
use crate::mask::energy::planes::Planes;
use crate::mask::energy::terms::TermBuffers;
use crate::mask::energy::total::{planes_energy, planes_padding};
use crate::mask::sample_mask::Mask;

/// The energy machinery for one set of parameters.
#[derive(Clone, Debug)]
pub(crate) struct Model {
    /// The energy parameters.
    pub params: EnergyParams,
    /// The truncated image kernel.
    pub kernel: ImageKernel,
    /// The packed windows of the one-pass ΔE, per partner offset.
    pub local: LocalTables,
    /// The mask's values in padded planes, swapped in step with the mask.
    pub planes: Planes,
    /// 1/σ_s².
    pub inv_s2: f32,
    /// Whether sample distances wrap.
    pub toroidal: bool,
    /// The parallel tiling, when more than one thread is asked for and the mask can be tiled.
    pub tiling: Option<Tiling>,
}

impl Model {
    pub fn new(
        mask: &Mask,
        params: &EnergyParams,
        tolerance: f64,
        proposal: Proposal,
        pool: Option<&Arc<rayon::ThreadPool>>,
    ) -> Result<Self> {
        params.validate()?;
        let radius = match proposal {
            Proposal::Local { radius } => radius,
            // Global partners that happen to be close still use the one-pass form.
            Proposal::Global => 3,
        };
        let kernel = ImageKernel::with_margin(
            mask.width(),
            mask.height(),
            params.sigma_image,
            tolerance,
            radius,
        )?;
        let local = LocalTables::new(&kernel, radius);
        let (left, right) = planes_padding(&kernel, radius);
        let planes = Planes::new(mask, left, right);
        let tiling = match (proposal, pool) {
            (Proposal::Local { radius }, Some(pool)) => {
                Tiling::new(&kernel, &local, radius, pool.clone())
            }
            _ => None,
        };
        Ok(Model {
            params: *params,
            kernel,
            local,
            planes,
            tiling,
            inv_s2: (1.0 / (params.sigma_sample * params.sigma_sample)) as f32,
            toroidal: params.sample_distance == SampleDistance::Toroidal,
        })
    }

    pub fn energy(&self, dim: usize) -> f64 {
        planes_energy(&self.planes, &self.kernel, &self.params, dim)
    }
}

/// ΔE of swapping a and b in the model's current planes.
#[inline(always)]
pub(crate) fn delta<const D: usize, const TOR: bool>(
    model: &Model,
    scratch: &mut Vec<f32>,
    terms: &mut TermBuffers,
    a: usize,
    b: usize,
) -> f64 {
    let (w, h) = (model.kernel.width(), model.kernel.height());
    let (pa, pb) = ((a % w, a / w), (b % w, b / w));
    let sa: [f32; D] = std::array::from_fn(|k| model.planes.get(k, pa.0, pa.1));
    let sb: [f32; D] = std::array::from_fn(|k| model.planes.get(k, pb.0, pb.1));
    let (ox, oy) = (wrap_offset(pa.0, pb.0, w), wrap_offset(pa.1, pb.1, h));
    if let Some(table) = model.local.get(ox, oy) {
        return delta_fused::<D, TOR, _>(&model.planes, table, pa, &sa, &sb, model.inv_s2, terms);
    }
    match model.local.window() {
        // b outside a's window (and so a outside b's): ΔE is the sum over a's window of
        // k(a,q)·(g(s_b,q) − g(s_a,q)) plus the same over b's window with a and b exchanged
        // (q = a, b carry weight 0), two packed passes.
        Some(window) if model.kernel.weight(ox, oy) == 0.0 => {
            let planes = &model.planes;
            delta_fused::<D, TOR, _>(planes, window, pa, &sa, &sb, model.inv_s2, terms)
                + delta_fused::<D, TOR, _>(planes, window, pb, &sb, &sa, model.inv_s2, terms)
        }
        _ => delta_two_pass::<D, TOR>(
            &model.planes,
            &model.kernel,
            pa,
            pb,
            &sa,
            &sb,
            model.inv_s2,
            scratch,
            terms,
        ),
    }
}
