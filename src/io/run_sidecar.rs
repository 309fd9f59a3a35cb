//! The sidecar of a generated mask, written from its run description ([`GenerateSpec`]) and
//! the run's statistics, and the description read back from it (`bluenoise generate --from`).
//! The CLI and the explorer both write their sidecars here, so a sidecar from either makes its
//! mask again.
//!
//! Layout (unchanged from the CLI's earlier sidecars, so every sidecar the project has written
//! reads back): `method`, `seed`, `params`, `init` at the top level; `extra` holds `proposal`,
//! `value_moves`, `schedule`, `tolerance`, `threads`, `budget` (`"schedule"`, `{"swaps": n}` or
//! `{"seconds": s}`), `vac_sigma` (void-and-cluster), the run's `converged`, `drift` and
//! `annealed_energy`, the `annealer_revision` that made it ([`ANNEALER_REVISION`]; another
//! revision's swaps differ, so [`Sidecar::spec`] refuses it), the `tool` that made it and,
//! when the run was changed while it ran (the explorer's σ sliders, running on past the
//! schedule, an export before the end), `edits`: what was done, in words. Such a run is not
//! the description's, and [`Sidecar::spec`] refuses it.

use serde::de::DeserializeOwned;

use crate::error::{Error, Result};
use crate::io::Sidecar;
use crate::mask::{
    energy_fast, Budget, GenerateSpec, Mask, Method, Proposal, Schedule, StepStats, ValueMoves,
    ANNEALER_REVISION,
};
use crate::spectrum::SpectrumAnalyzer;

/// What a run did, beside its description.
#[derive(Clone, Debug, Default)]
pub struct RunRecord {
    /// The annealer's last statistics (default for baselines).
    pub stats: StepStats,
    /// Swaps accepted in all.
    pub accepted: u64,
    /// Wall time of the run, seconds.
    pub seconds: f64,
    /// What made it: `"bluenoise generate"`, `"bluenoise explorer"`.
    pub tool: String,
    /// Changes made while it ran, in words; empty when the mask is the description's.
    pub edits: Vec<String>,
}

fn budget_json(budget: Option<Budget>) -> serde_json::Value {
    match budget {
        None => serde_json::json!("schedule"),
        Some(Budget::Swaps(n)) => serde_json::json!({ "swaps": n }),
        Some(Budget::Seconds(s)) => serde_json::json!({ "seconds": s }),
    }
}

impl Sidecar {
    /// The sidecar of `mask`, made as `spec` describes (with `spec.params` the energy in use
    /// at the end): the description, the run's figures, the mask's energy (with its error
    /// bound) and its low-frequency power per dimension.
    pub fn for_run(mask: &Mask, spec: &GenerateSpec, run: &RunRecord) -> Result<Sidecar> {
        let energy = energy_fast(mask, &spec.params)?;
        let spectra = SpectrumAnalyzer::new().analyze(mask);
        let mut sidecar = Sidecar::for_mask(mask);
        sidecar.method = Some(spec.method.to_string());
        sidecar.seed = Some(spec.seed);
        sidecar.params = Some(spec.params);
        sidecar.seconds = Some(run.seconds);
        sidecar.energy = Some(energy.value);
        sidecar.low_frequency_power = spectra.low_frequency_powers();
        let extra = &mut sidecar.extra;
        match spec.method {
            Method::Anneal => {
                let s = &run.stats;
                sidecar.init = Some(spec.init);
                sidecar.swaps = Some(s.total_swaps);
                sidecar.swaps_accepted = Some(run.accepted);
                let fields = serde_json::json!({
                    "proposal": spec.proposal,
                    "value_moves": spec.value_moves,
                    "schedule": spec.schedule,
                    "tolerance": spec.tolerance,
                    "threads": spec.threads,
                    "budget": budget_json(spec.budget),
                    "converged": s.converged,
                    "drift": s.drift,
                    "annealed_energy": s.energy,
                    "annealer_revision": ANNEALER_REVISION,
                });
                if let serde_json::Value::Object(map) = fields {
                    extra.extend(map);
                }
            }
            Method::VoidAndCluster => {
                extra.insert("vac_sigma".into(), serde_json::json!(spec.vac_sigma));
            }
            Method::White => {}
        }
        extra.insert(
            "energy_bound".into(),
            serde_json::json!(energy.neglected_bound + energy.rounding_bound),
        );
        if !run.tool.is_empty() {
            extra.insert("tool".into(), run.tool.clone().into());
        }
        if !run.edits.is_empty() {
            extra.insert("edits".into(), serde_json::json!(run.edits));
        }
        Ok(sidecar)
    }

    /// The run description this sidecar records, to make its mask again bit for bit. Values
    /// the sidecar holds override [`GenerateSpec::default`]'s. Refused, naming the reason:
    /// no method (an imported mask), a run edited while it ran, a time budget (its length
    /// depends on the machine), an anneal stopped before its schedule's end, or a field that
    /// does not parse.
    pub fn spec(&self) -> Result<GenerateSpec> {
        let refuse = |field: &'static str, value: &dyn std::fmt::Display, why: &str| {
            Err(Error::invalid(field, value.to_string(), why.to_string()))
        };
        let Some(method) = &self.method else {
            return refuse(
                "method",
                &"none",
                "this sidecar records no generation (an imported mask?), so its mask cannot be made again",
            );
        };
        let method = match method.as_str() {
            "anneal" => Method::Anneal,
            "void-and-cluster" => Method::VoidAndCluster,
            "white" => Method::White,
            other => return refuse("method", &other, "is not anneal, void-and-cluster or white"),
        };
        if let Some(edits) = self.extra.get("edits") {
            let words: Vec<String> = match edits {
                serde_json::Value::Array(items) => items
                    .iter()
                    .map(|e| e.as_str().map_or_else(|| e.to_string(), str::to_owned))
                    .collect(),
                other => vec![other.to_string()],
            };
            if !words.is_empty() {
                return refuse(
                    "edits",
                    &words.join("; "),
                    "the run was changed while it ran, so no run description makes this mask again",
                );
            }
        }
        let mut spec = GenerateSpec {
            width: self.width,
            height: self.height,
            dim: self.dim,
            method,
            ..GenerateSpec::default()
        };
        if let Some(seed) = self.seed {
            spec.seed = seed;
        }
        if let Some(params) = self.params {
            spec.params = params;
        }
        match method {
            Method::Anneal => {
                spec.init = self.init.unwrap_or_default();
                spec.proposal = self.field::<Proposal>("proposal")?.unwrap_or(spec.proposal);
                spec.value_moves = self
                    .field::<ValueMoves>("value_moves")?
                    .unwrap_or(spec.value_moves);
                spec.schedule = self.field::<Schedule>("schedule")?.unwrap_or(spec.schedule);
                spec.tolerance = self.field::<f64>("tolerance")?.unwrap_or(spec.tolerance);
                spec.threads = self.field::<usize>("threads")?.unwrap_or(spec.threads);
                spec.budget = self.budget()?;
                if let Some(revision) = self.field::<u32>("annealer_revision")? {
                    if revision != ANNEALER_REVISION {
                        return refuse(
                            "annealer_revision",
                            &revision,
                            &format!(
                                "this build anneals with revision {ANNEALER_REVISION}, whose swaps differ, so it cannot make this mask again bit for bit"
                            ),
                        );
                    }
                }
                if spec.budget.is_none() && self.field::<bool>("converged")? == Some(false) {
                    return refuse(
                        "converged",
                        &false,
                        "the run stopped before its schedule's end, so the description would make another mask",
                    );
                }
            }
            Method::VoidAndCluster => {
                spec.vac_sigma = self.field::<f64>("vac_sigma")?.unwrap_or(spec.vac_sigma);
            }
            Method::White => {}
        }
        Ok(spec)
    }

    /// A caution for `generate --from` when an anneal's sidecar records no annealer revision
    /// (written before sidecars recorded it): the mask made again matches the file only if
    /// this build's revision made it. `None` for other sidecars.
    pub fn revision_caution(&self) -> Option<String> {
        (self.method.as_deref() == Some("anneal") && !self.extra.contains_key("annealer_revision"))
            .then(|| {
                format!(
                    "the sidecar records no annealer revision (sidecars before 25 December 2026): \
                     this build's annealer is revision {ANNEALER_REVISION}, and the mask it makes \
                     matches the file only if that revision made it"
                )
            })
    }

    /// `extra[name]` parsed as `T`, `None` when absent.
    fn field<T: DeserializeOwned>(&self, name: &'static str) -> Result<Option<T>> {
        match self.extra.get(name) {
            None => Ok(None),
            Some(value) => serde_json::from_value(value.clone())
                .map(Some)
                .map_err(|e| {
                    Error::invalid(name, value.to_string(), format!("does not parse: {e}"))
                }),
        }
    }

    fn budget(&self) -> Result<Option<Budget>> {
        let Some(value) = self.extra.get("budget") else {
            return Ok(None);
        };
        if value.as_str() == Some("schedule") {
            return Ok(None);
        }
        if let Some(n) = value.get("swaps").and_then(serde_json::Value::as_u64) {
            return Ok(Some(Budget::Swaps(n)));
        }
        if let Some(s) = value.get("seconds") {
            return Err(Error::invalid(
                "budget",
                format!("{{\"seconds\": {s}}}"),
                "a time budget's length depends on the machine's speed, so the mask cannot be made again bit for bit",
            ));
        }
        Err(Error::invalid(
            "budget",
            value.to_string(),
            "is not \"schedule\", {\"swaps\": n} or {\"seconds\": s}",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::{generate_with_progress, Init};

    fn round_trip(spec: GenerateSpec) -> GenerateSpec {
        let g = generate_with_progress(&spec, |_| {}).unwrap();
        let run = RunRecord {
            stats: g.stats,
            accepted: g.accepted,
            seconds: g.seconds,
            tool: "test".into(),
            edits: Vec::new(),
        };
        let sidecar = Sidecar::for_run(&g.mask, &spec, &run).unwrap();
        let text = sidecar.to_json().unwrap();
        Sidecar::from_json(&text, std::path::Path::new("m.json"))
            .unwrap()
            .spec()
            .unwrap()
    }

    #[test]
    fn every_method_and_budget_reads_back_as_the_same_description() {
        let small = GenerateSpec {
            width: 16,
            height: 12,
            dim: 2,
            seed: 9,
            threads: 2,
            schedule: Schedule::default().with_swaps_per_pixel(4.0),
            ..GenerateSpec::default()
        };
        let cases = [
            small,
            GenerateSpec {
                budget: Some(Budget::Swaps(3000)),
                init: Init::White,
                proposal: Proposal::Global,
                ..small
            },
            GenerateSpec {
                schedule: Schedule::Greedy {
                    swaps_per_pixel: 2.0,
                },
                value_moves: ValueMoves {
                    fraction: 0.0,
                    ..ValueMoves::default()
                },
                ..small
            },
            GenerateSpec {
                method: Method::White,
                ..small
            },
            GenerateSpec {
                method: Method::VoidAndCluster,
                dim: 1,
                vac_sigma: 1.7,
                ..small
            },
        ];
        for spec in cases {
            let back = round_trip(spec);
            // Baselines record what they use; the annealer's settings stay at the defaults.
            let baseline = GenerateSpec {
                width: spec.width,
                height: spec.height,
                dim: spec.dim,
                method: spec.method,
                seed: spec.seed,
                params: spec.params,
                ..GenerateSpec::default()
            };
            let expected = match spec.method {
                Method::Anneal => spec,
                Method::White => baseline,
                Method::VoidAndCluster => GenerateSpec {
                    vac_sigma: spec.vac_sigma,
                    ..baseline
                },
            };
            assert_eq!(back, expected, "{:?}", spec.method);
        }
    }

    /// An 8×8 d = 1 mask, the default anneal's description of it, and a run record of that
    /// anneal ended at its schedule's end.
    fn small_finished_run() -> (Mask, GenerateSpec, RunRecord) {
        let mask = Mask::white(8, 8, 1, 1).unwrap();
        let spec = GenerateSpec {
            width: 8,
            height: 8,
            dim: 1,
            ..GenerateSpec::default()
        };
        let finished = RunRecord {
            stats: StepStats {
                converged: true,
                ..StepStats::default()
            },
            ..RunRecord::default()
        };
        (mask, spec, finished)
    }

    #[test]
    fn edited_unfinished_timed_and_imported_runs_are_refused_by_name() {
        let (mask, spec, finished) = small_finished_run();
        let edited = RunRecord {
            edits: vec!["sigma_i changed to 3 after 100 attempts".into()],
            ..finished.clone()
        };
        let e = Sidecar::for_run(&mask, &spec, &edited)
            .unwrap()
            .spec()
            .unwrap_err()
            .to_string();
        assert!(e.contains("edits") && e.contains("sigma_i changed"), "{e}");
        let unfinished = RunRecord::default();
        let e = Sidecar::for_run(&mask, &spec, &unfinished)
            .unwrap()
            .spec()
            .unwrap_err()
            .to_string();
        assert!(e.contains("converged"), "{e}");
        let timed = GenerateSpec {
            budget: Some(Budget::Seconds(2.0)),
            ..spec
        };
        let e = Sidecar::for_run(&mask, &timed, &finished)
            .unwrap()
            .spec()
            .unwrap_err()
            .to_string();
        assert!(e.contains("budget") && e.contains("time budget"), "{e}");
        let e = Sidecar::for_mask(&mask).spec().unwrap_err().to_string();
        assert!(e.contains("method"), "{e}");
        let mut bad = Sidecar::for_run(&mask, &spec, &finished).unwrap();
        bad.extra
            .insert("schedule".into(), serde_json::json!("geometric cooling"));
        let e = bad.spec().unwrap_err().to_string();
        assert!(e.contains("schedule"), "{e}");
    }

    #[test]
    fn an_anneal_records_its_revision_and_another_revisions_sidecar_is_refused() {
        let (mask, spec, finished) = small_finished_run();
        let mut sidecar = Sidecar::for_run(&mask, &spec, &finished).unwrap();
        assert_eq!(
            sidecar.extra.get("annealer_revision"),
            Some(&serde_json::json!(ANNEALER_REVISION))
        );
        assert_eq!(sidecar.spec().unwrap(), spec);
        assert_eq!(sidecar.revision_caution(), None);
        // Another revision's swaps: refused by name, both revisions said.
        let older = ANNEALER_REVISION - 1;
        sidecar
            .extra
            .insert("annealer_revision".into(), serde_json::json!(older));
        let e = sidecar.spec().unwrap_err().to_string();
        assert!(
            e.contains("annealer_revision")
                && e.contains(&older.to_string())
                && e.contains(&format!("revision {ANNEALER_REVISION}")),
            "{e}"
        );
        // None recorded (an older sidecar): read back, with a caution that names this build's.
        sidecar.extra.remove("annealer_revision");
        assert_eq!(sidecar.spec().unwrap(), spec);
        let caution = sidecar.revision_caution().unwrap();
        assert!(
            caution.contains(&format!("revision {ANNEALER_REVISION}")),
            "{caution}"
        );
        // Baselines have no annealer and no caution.
        let white = GenerateSpec {
            method: Method::White,
            ..spec
        };
        let baseline = Sidecar::for_run(&mask, &white, &finished).unwrap();
        assert!(!baseline.extra.contains_key("annealer_revision"));
        assert_eq!(baseline.revision_caution(), None);
    }
}
