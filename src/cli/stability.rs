//! `bluenoise stability`: runs the numerical-stability sweep ([`crate::tooling::stability`])
//! and prints its markdown table, or writes it into a markdown file between generated-section
//! marks.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Context};

use crate::tooling::stability::{
    markdown_table, run_case, splice_generated, summary, Outcome, Plan,
};

/// Arguments of `bluenoise stability`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Markdown file to write the results into (e.g. docs/stability.md). Only the generated
    /// section between its marks is replaced; other sections are kept. Without it the table
    /// is printed.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The small plan the tests run (16×16 for 64×64, no large masks, 10⁴ swaps per case).
    #[arg(long)]
    pub quick: bool,
    /// Most swap attempts per case (default: the plan's, 10⁶ full, 10⁴ quick).
    #[arg(long)]
    pub swaps: Option<u64>,
    /// Most kernel terms the swaps of one case may cost (default: the plan's, 4·10⁷ full).
    #[arg(long)]
    pub work_limit: Option<u64>,
}

/// Runs `bluenoise stability`. Fails (after writing the results) if any check failed.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut plan = if args.quick {
        Plan::quick()
    } else {
        Plan::full()
    };
    if args.swaps.is_some() || args.work_limit.is_some() {
        let first = plan.cases.first().copied();
        let swaps = args.swaps.or(first.map(|c| c.swaps)).unwrap_or(0);
        let work = args.work_limit.or(first.map(|c| c.work_limit)).unwrap_or(0);
        plan = plan.with_budget(swaps, work);
    }
    let total = plan.cases.len();
    let mut results = Vec::with_capacity(total);
    let mut stderr = std::io::stderr();
    for (i, case) in plan.cases.iter().enumerate() {
        let r = run_case(case);
        let status = match &r.outcome {
            Outcome::Pass => "ok",
            Outcome::Rejected(_) => "rejected",
            Outcome::Degenerate(_) => "degenerate",
            Outcome::Fail(_) => "FAIL",
        };
        // Progress only: a failed write to stderr must not stop the sweep.
        let _ = writeln!(
            stderr,
            "[{:>3}/{total}] {:<8} {:>7} d={} {:<8} σ_i={:<6} σ_s={:<6} {:>7.2}s  {status}",
            i + 1,
            case.group,
            case.size(),
            case.dim,
            case.params.sample_distance,
            case.params.sigma_image,
            case.params.sigma_sample,
            r.seconds
        );
        results.push(r);
    }
    let s = summary(&results);
    let command = if args.quick {
        "bluenoise stability --quick"
    } else {
        "bluenoise stability"
    };
    let mut out_flag = args
        .out
        .as_ref()
        .map(|p| format!(" --out {}", p.display()))
        .unwrap_or_default();
    if let Some(n) = args.swaps {
        out_flag.push_str(&format!(" --swaps {n}"));
    }
    if let Some(n) = args.work_limit {
        out_flag.push_str(&format!(" --work-limit {n}"));
    }
    let generated = format!(
        "Made by `{command}{out_flag}` (plan `{}`; release build: `cargo run --release \
         --no-default-features -- stability{}{out_flag}`).\n\n\
         **{} cases: {} passed, {} rejected with a specific error, {} degenerate, {} failed. \
         Worst drift {:.2e} (limit {:.0e}); {} swap attempts; {:.0} s of case time.**\n\n{}",
        plan.name,
        if args.quick { " --quick" } else { "" },
        s.cases,
        s.passed,
        s.rejected,
        s.degenerate,
        s.failed,
        s.worst_drift,
        crate::tooling::stability::DRIFT_LIMIT,
        s.swaps,
        s.seconds,
        markdown_table(&results)
    );
    match &args.out {
        Some(path) => {
            let old = match std::fs::read_to_string(path) {
                Ok(text) => text,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    "# Numerical stability\n".to_string()
                }
                Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
            };
            let doc = splice_generated(&old, &generated);
            crate::io::write_atomic(path, doc.as_bytes(), true)
                .with_context(|| format!("writing {}", path.display()))?;
            eprintln!("wrote {}", path.display());
        }
        None => println!("{generated}"),
    }
    if s.failed > 0 {
        bail!(
            "{} of {} stability cases failed (see the table)",
            s.failed,
            s.cases
        );
    }
    Ok(())
}
