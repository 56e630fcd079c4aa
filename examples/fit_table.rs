//! Build the fit master tables and print their build time, cost and measured error:
//! `cargo run --release --example fit_table`.
use jkrdem::contact::BreakRule;
use jkrdem::study::fit::master::{MasterTable, TableSettings};
fn main() {
    for rule in [BreakRule::Marshall, BreakRule::Lammps] {
        let t = std::time::Instant::now();
        let m = MasterTable::build(rule, TableSettings::default()).unwrap();
        println!(
            "{rule:?} build+check {:.3} s  build_impacts {} check {} err {:?}",
            t.elapsed().as_secs_f64(),
            m.build_impacts,
            m.check_impacts,
            m.error
        );
    }
}
