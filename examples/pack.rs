//! Run a packing study: `cargo run --release --example pack -- STUDY.toml OUTDIR`.
use jkrdem::io::{OutputDir, Provenance};
use jkrdem::scene::packing::{run_packing, PackingSpec};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: pack STUDY.toml OUTDIR");
        std::process::exit(2);
    }
    let text = std::fs::read_to_string(&args[1]).expect("cannot read the study");
    let spec = match PackingSpec::from_toml(&text) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(e.exit_code());
        }
    };
    let out = OutputDir::create(&args[2]).expect("output folder");
    let prov = Provenance::new(
        "packing",
        serde_json::to_value(&spec).unwrap_or_default(),
        serde_json::json!({}),
        vec![spec.deposition.seed],
    );
    match run_packing(&spec, &out, &prov, true) {
        Ok(s) => println!(
            "phi = {:.4} (voronoi {:.4}), Z = {:.3} (no rattlers {:.3}), Ad = {:.4}, settled {}, steps {}, {:.3e} particle-steps/s, packed window {:.3e} particle-steps/s",
            s.packing_fraction, s.packing_fraction_voronoi, s.coordination_number, s.coordination_number_no_rattlers,
            s.adhesion_number, s.settled, s.steps, s.particle_steps_per_s, s.packed_particle_steps_per_s
        ),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(e.exit_code());
        }
    }
}
