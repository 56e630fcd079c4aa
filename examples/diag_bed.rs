//! Diagnostic of the peer scene (docs/history/performance-log.md, "The lift-off with the seed's rolling law"):
//! integrate the cloud of a `cloud_fraction` study and print, every EVERY steps, the
//! bed's centre of mass [d], its vertical velocity [U0], the lowest centre [d], the
//! number of wall contacts and the kinetic energies (translation, translation minus
//! the centre-of-mass part, rotation) per `N 0.5 m U0^2`:
//! `diag_bed STUDY.toml STEPS EVERY`.
use jkrdem::dem::Engine;
use jkrdem::scene::packing::cloud::rsa_cloud;
use jkrdem::scene::packing::deposit::engine_config;
use jkrdem::study::packing::PackingStudy;
use nalgebra::Vector3;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let spec = PackingStudy::from_toml(&std::fs::read_to_string(&a[1]).unwrap(), &a[1]).unwrap();
    let steps: u64 = a[2].parse().unwrap();
    let every: u64 = a[3].parse().unwrap();
    let cfg = engine_config(&spec).unwrap();
    let mut e = Engine::new(cfg).unwrap();
    let r = cfg.particle.radius;
    let d = &spec.deposition;
    for p in rsa_cloud(d.count, r, cfg.width, d.cloud_fraction.unwrap(), d.seed).unwrap() {
        e.add(p, Vector3::new(0.0, 0.0, -d.velocity), r).unwrap();
    }
    let n = e.len() as f64;
    let m = e.mass(0);
    let e_ref = 0.5 * m * d.velocity * d.velocity;
    println!("t step zcom/d vzcom/U0 zmin/d nwall ke_trans ke_internal ke_rot");
    for s in 0..=steps {
        if s % every == 0 {
            let zc = e.positions().iter().map(|x| x.z).sum::<f64>() / n;
            let vz = e.velocities().iter().map(|v| v.z).sum::<f64>() / n;
            let zmin = e.positions().iter().map(|x| x.z).fold(f64::INFINITY, f64::min);
            let (_, nw) = e.contact_count();
            let ket = e.translational_energy();
            let ker = e.kinetic_energy() - ket;
            let kecom = 0.5 * n * m * vz * vz;
            println!(
                "{:.4e} {} {:.4} {:.4e} {:.4} {} {:.3e} {:.3e} {:.3e}",
                e.time(),
                e.steps(),
                zc / (2.0 * r),
                vz / d.velocity,
                zmin / (2.0 * r),
                nw,
                ket / (n * e_ref),
                (ket - kecom) / (n * e_ref),
                ker / (n * e_ref)
            );
        }
        e.step().unwrap();
    }
}
