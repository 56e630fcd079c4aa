//! Run a fit study file until the CLI is wired:
//! `cargo run --release --example fit_study -- studies/fit_af_on_si_thornton_ning.toml OUT_DIR`.
use jkrdem::io::{OutputDir, Provenance};
use jkrdem::study::fit::{run_fit_study, summary_text, FitSpec};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = Path::new(args.get(1).ok_or("usage: fit_study STUDY.toml [OUT]")?);
    let out = OutputDir::create(args.get(2).map_or("out_fit", String::as_str))?;
    let spec = FitSpec::read(path)?;
    let text = std::fs::read_to_string(path)?;
    let prov = Provenance::new("fit", serde_json::json!({ "study": text }), serde_json::json!({}), vec![spec.fit.seed]);
    let t = std::time::Instant::now();
    let r = run_fit_study(&spec, path.parent().unwrap_or(Path::new(".")), &out, &prov)?;
    print!("{}", summary_text(&r));
    eprintln!("wall {:.3} s, table {:?}", t.elapsed().as_secs_f64(), r.evaluator.table.as_ref().map(|t| t.error));
    Ok(())
}
