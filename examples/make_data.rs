//! Regenerate the data sets shipped in `data/` (see `jkrdem::study::fit::synth`):
//! `cargo run --release --example make_data`.
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    for (name, text) in jkrdem::study::fit::synth::render_shipped(&dir)? {
        jkrdem::io::write_atomic(&dir.join(&name), text.as_bytes())?;
        println!("wrote data/{name}");
    }
    Ok(())
}
