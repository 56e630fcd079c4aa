//! Regenerate the data sets shipped in `data/` (see `jkrdem::study::fit::synth`) and
//! the synthetic oblique-impact set in `studies/data/`
//! (`jkrdem::study::fit::tangential::synth`): `cargo run --release --example make_data`.
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("data");
    for (name, text) in jkrdem::study::fit::synth::render_shipped(&dir)? {
        jkrdem::io::write_atomic(&dir.join(&name), text.as_bytes())?;
        println!("wrote data/{name}");
    }
    let dir = root.join("studies/data");
    for (name, text) in jkrdem::study::fit::tangential::synth::render_shipped()? {
        jkrdem::io::write_atomic(&dir.join(&name), text.as_bytes())?;
        println!("wrote studies/data/{name}");
    }
    Ok(())
}
