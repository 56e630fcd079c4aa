//! Bridge to the LAMMPS peer benchmark (benches/pack):
//!
//! - `lammps_bridge cloud N LW PHI0 SEED OUT.data`: the initial cloud of
//!   `in.pack` (as `gen_cloud.py`, r = 5e-6 m, rho = 2500), from jkrdem's own RSA.
//! - `lammps_bridge analyze FINAL.dump PAIRS.dump BOTTOM TOP`: the structure of a
//!   settled LAMMPS bed measured with jkrdem's analysis (same slab, Voronoi, contact
//!   definitions): contacts = pairs with non-zero force (JKR necks included), wall
//!   contacts = particles with z < r (LAMMPS walls are non-adhesive Hertz).
use jkrdem::scene::packing::cloud::rsa_cloud;
use jkrdem::scene::packing::structure::analyze;
use jkrdem::scene::packing::StructureParams;
use nalgebra::Vector3;

fn last_snapshot(path: &str) -> (Vec<String>, Vec<Vec<f64>>, Vec<[f64; 2]>) {
    let text = std::fs::read_to_string(path).expect("cannot read dump");
    let lines: Vec<&str> = text.lines().collect();
    let t = lines.iter().rposition(|l| l.starts_with("ITEM: TIMESTEP")).expect("no snapshot");
    let lines = &lines[t..];
    let i =
        lines.iter().position(|l| l.starts_with("ITEM: ATOMS") || l.starts_with("ITEM: ENTRIES")).expect("no atoms");
    let bounds: Vec<[f64; 2]> = lines[i - 3..i]
        .iter()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1]]
        })
        .collect();
    let cols: Vec<String> = lines[i].split_whitespace().skip(2).map(String::from).collect();
    let data = lines[i + 1..].iter().map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect()).collect();
    (cols, data, bounds)
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    match a.get(1).map(String::as_str) {
        Some("cloud") => {
            let (n, lw, phi0, seed): (usize, f64, f64, u64) =
                (a[2].parse().unwrap(), a[3].parse().unwrap(), a[4].parse().unwrap(), a[5].parse().unwrap());
            let (r, rho) = (5e-6f64, 2500.0);
            let d = 2.0 * r;
            let l = lw * d;
            let hc = n as f64 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) / (phi0 * l * l);
            let ztop = hc + 3.0 * d;
            let pos = rsa_cloud(n, r, l, phi0, seed).expect("cloud");
            let mut s = format!(
                "# RSA cloud N={n} Lw={lw} phi0={phi0} seed={seed} (jkrdem lammps_bridge)\n\n{n} atoms\n1 atom types\n\n0 {l:e} xlo xhi\n0 {l:e} ylo yhi\n0 {ztop:e} zlo zhi\n\nAtoms # sphere\n\n"
            );
            for (i, p) in pos.iter().enumerate() {
                s.push_str(&format!("{} 1 {d:e} {rho} {:.17e} {:.17e} {:.17e}\n", i + 1, p.x, p.y, p.z));
            }
            std::fs::write(&a[6], s).expect("write");
        }
        Some("analyze") => {
            let (cols, atoms, bounds) = last_snapshot(&a[2]);
            let c = |name: &str| cols.iter().position(|x| x == name).unwrap_or_else(|| panic!("no column {name}"));
            let (id, x, y, z, rad) = (c("id"), c("x"), c("y"), c("z"), c("radius"));
            let width = bounds[0][1] - bounds[0][0];
            let mut idx = std::collections::HashMap::new();
            let mut pos = Vec::new();
            let mut r = Vec::new();
            for (k, row) in atoms.iter().enumerate() {
                idx.insert(row[id] as i64, k);
                pos.push(Vector3::new(row[x] - bounds[0][0], row[y] - bounds[1][0], row[z]));
                r.push(row[rad]);
            }
            let (_, pairs, _) = last_snapshot(&a[3]);
            let mut pp = vec![0u32; pos.len()];
            for p in pairs.iter().filter(|p| p[3] != 0.0) {
                pp[idx[&(p[0] as i64)]] += 1;
                pp[idx[&(p[1] as i64)]] += 1;
            }
            let pw: Vec<u32> = pos.iter().zip(&r).map(|(p, ri)| (p.z < *ri) as u32).collect();
            let params = StructureParams {
                bottom_margin: a[4].parse().unwrap(),
                top_margin: a[5].parse().unwrap(),
                ..StructureParams::default()
            };
            let s = analyze(&pos, &r, &pp, &pw, width, &params, None).expect("analyze");
            println!(
                "{{\"packing_fraction\": {}, \"packing_fraction_voronoi\": {}, \"coordination_number\": {}, \"coordination_number_no_rattlers\": {}, \"slab_count\": {}}}",
                s.packing_fraction, s.packing_fraction_voronoi, s.coordination_number, s.coordination_number_no_rattlers, s.slab_count
            );
        }
        Some("analyze-csv") => {
            // jkrdem particles.csv re-analysed: WIDTH [m], BOTTOM, TOP margins [d].
            let t = jkrdem::io::table::read_numeric(std::path::Path::new(&a[2])).expect("csv");
            let c = |n: &str| t.column(n).unwrap_or_else(|| panic!("no column {n}"));
            let pos: Vec<Vector3<f64>> = t.rows.iter().map(|r| Vector3::new(r[c("x")], r[c("y")], r[c("z")])).collect();
            let r: Vec<f64> = t.rows.iter().map(|row| row[c("radius")]).collect();
            let pp: Vec<u32> = t.rows.iter().map(|row| row[c("contacts")] as u32).collect();
            let pw: Vec<u32> = t.rows.iter().map(|row| row[c("wall_contacts")] as u32).collect();
            let params = StructureParams {
                bottom_margin: a[4].parse().unwrap(),
                top_margin: a[5].parse().unwrap(),
                ..StructureParams::default()
            };
            let s = analyze(&pos, &r, &pp, &pw, a[3].parse().unwrap(), &params, None).expect("analyze");
            println!(
                "{{\"packing_fraction\": {}, \"packing_fraction_voronoi\": {}, \"coordination_number\": {}, \"coordination_number_no_rattlers\": {}, \"slab_count\": {}}}",
                s.packing_fraction, s.packing_fraction_voronoi, s.coordination_number, s.coordination_number_no_rattlers, s.slab_count
            );
        }
        _ => {
            eprintln!("usage: lammps_bridge cloud N LW PHI0 SEED OUT.data | analyze FINAL.dump PAIRS.dump BOTTOM TOP");
            std::process::exit(2);
        }
    }
}
