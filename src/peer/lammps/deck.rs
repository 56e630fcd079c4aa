//! The files of an export: the include file (`jkrdem.lammps`), the check deck
//! (`in.check_impacts` with its data files), and this model's own answers for the
//! check (`check_expected.csv`).
//!
//! The check runs every contact kind's normal impacts in one LAMMPS run each: for
//! particle-particle, pairs on a lattice (spacing 6 r, never meeting each other)
//! approaching head-on; for particle-wall, particles on a cap of one frozen sphere of
//! radius `1e5 r` (`R* = r / (1 + 1e-5)`), each moving along its own radius. Every
//! impact touches after 20 recommended steps; the run lasts until the slowest
//! release this model predicts, with a 30 % margin. It prints e(v) beside this
//! model's value, and whether each particle is still attached at the end.

use super::coeffs::{hertz_time, neck_time, Mapped};
use super::matching::{law_impact, Matched};
use crate::peer::source::TypedLaw;
use serde::Serialize;
use std::fmt::Write;

/// Frozen wall sphere radius over particle radius.
pub const WALL_SPHERE: f64 = 1e5;
/// Steps (of the recommended size) from the start to the first touch.
pub const TOUCH_STEPS: f64 = 20.0;
/// Recommended step over the Hertz contact time at the top speed (LAMMPS granular
/// practice, 1/50).
pub const HERTZ_FRACTION: f64 = 0.02;
/// Recommended step over the neck time `delta_C / v_s`: the energy error of one late
/// snap-in or break, `F_C v dt`, is then about 0.2 % of the kinetic energy at the
/// sticking velocity (docs/lammps.md).
pub const NECK_FRACTION: f64 = 2e-3;

/// One check impact by this model: `(speed [m/s], e, stuck, contact time [s])`.
pub type Check = (f64, f64, bool, f64);

/// One law's part of the export.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawExport {
    /// The law as read, its label and types.
    pub source: TypedLaw,
    /// The sticking-velocity match, when the law breaks as Marshall's.
    pub matched: Option<Matched>,
    /// The coefficients and the account of each.
    pub mapped: Mapped,
    /// The sticking velocity of the exported law \[m/s\].
    pub sticking_velocity: f64,
    /// The Hertz contact time at the top speed \[s\].
    pub hertz_time: f64,
    /// The neck time `delta_C / v_s` \[s\].
    pub neck_time: f64,
    /// The check's impacts: `(speed [m/s], e, stuck, contact time [s])` by this model.
    pub checks: Vec<Check>,
    /// A wall law whose adhesion is negligible (sticking velocity below
    /// [`FLAT_WALL_FRACTION`] of the top speed) is also written as a flat
    /// `fix wall/gran granular hertz/material` (`floor.lammps`), checked by these impacts.
    pub flat_checks: Vec<Check>,
}

/// A wall whose sticking velocity is below this fraction of the top speed may be
/// written as a flat, non-adhesive `fix wall/gran` (its adhesion dropped).
pub const FLAT_WALL_FRACTION: f64 = 1e-3;

/// Number of check speeds in the sticking bracket (the first rows of each scene).
pub const BRACKET: usize = 40;

/// The check speeds of a law with sticking velocity `v_s`: [`BRACKET`] in
/// (0.98, 1.02) v_s, 0.1 % apart and none at `v_s` itself (the sticking bracket:
/// the midpoint of the fastest stuck and the slowest released one is within 0.05 %
/// of the code's sticking velocity), then 12 log-spaced in [1.05 v_s, top].
///
/// ```
/// let v = jkrdem::peer::lammps::deck::check_speeds(1.0, 10.0);
/// assert_eq!(v.len(), 52);
/// assert!(v[19] < 1.0 && v[20] > 1.0 && (v[51] - 10.0).abs() < 1e-12);
/// ```
pub fn check_speeds(v_s: f64, top: f64) -> Vec<f64> {
    let mut v: Vec<f64> = (0..BRACKET).map(|k| v_s * (0.98 + 0.001 * (k as f64 + 0.5))).collect();
    let (lo, hi) = (1.05 * v_s, top.max(1.5 * v_s));
    v.extend((0..12).map(|k| lo * (hi / lo).powf(k as f64 / 11.0)));
    v
}

/// The largest time step \[s\] an export writes without being forced: `STABLE_FRACTION
/// t_H(top)` over the laws. A velocity-Verlet step on an undamped Hertz contact is
/// unstable above about `t_H / 2` (`2 / omega` at the largest overlap), less with
/// damping; this keeps a margin of about two below that.
pub const STABLE_FRACTION: f64 = 0.2;

/// The stable time step \[s\] of the laws: the smallest `STABLE_FRACTION t_H(top)`.
pub fn stable_step(laws: &[LawExport]) -> f64 {
    laws.iter().map(|l| STABLE_FRACTION * l.hertz_time).fold(f64::INFINITY, f64::min)
}

/// Recommended time step \[s\] of the laws: the smallest of
/// `HERTZ_FRACTION t_H(top)` and `NECK_FRACTION delta_C / v_s` over the laws.
pub fn recommended_step(laws: &[LawExport]) -> f64 {
    laws.iter().map(|l| (HERTZ_FRACTION * l.hertz_time).min(NECK_FRACTION * l.neck_time)).fold(f64::INFINITY, f64::min)
}

/// Fill in the check quantities of a law exported at top speed `top` \[m/s\].
pub fn law_export(
    source: TypedLaw,
    matched: Option<Matched>,
    mapped: Mapped,
    v_s: f64,
    top: f64,
) -> crate::Result<LawExport> {
    let law = exported_law(&source, &matched);
    let checks = check_speeds(v_s, top)
        .into_iter()
        .map(|v| law_impact(&law, v).map(|(e, s, t)| (v, e, s, t)))
        .collect::<crate::Result<Vec<_>>>()?;
    let flat_checks = if source.types == (1, 2) && v_s < FLAT_WALL_FRACTION * top {
        (0..12)
            .map(|k| 0.1 * top * 10f64.powf(k as f64 / 11.0))
            .map(|v| law_impact(&law, v).map(|(e, s, t)| (v, e, s, t)))
            .collect::<crate::Result<Vec<_>>>()?
    } else {
        vec![]
    };
    Ok(LawExport {
        flat_checks,
        hertz_time: hertz_time(&law.pair, top),
        neck_time: neck_time(&law.pair, v_s),
        source,
        matched,
        mapped,
        sticking_velocity: v_s,
        checks,
    })
}

/// The law LAMMPS is given: the source's, with the matched surface energy and the
/// `lammps` rule when matched.
pub fn exported_law(source: &TypedLaw, matched: &Option<Matched>) -> super::coeffs::PairLaw {
    let mut law = source.law;
    if let Some(m) = matched {
        law.pair.surface_energy = m.lammps_surface_energy;
        law.rule = crate::contact::BreakRule::Lammps;
    }
    law
}

/// `{:e}` of a number (shortest round trip).
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// The comments and `pair_coeff` lines of one law.
fn law_block(l: &LawExport) -> String {
    let mut s = String::new();
    let p = &l.source.law.pair;
    let _ = writeln!(
        s,
        "#\n# {} (types {} {}): R* = {} m, m* = {} kg, E* = {} Pa, G* = {} Pa, alpha = {}, sticking velocity {} m/s",
        l.source.label,
        l.source.types.0,
        l.source.types.1,
        num(p.radius),
        num(p.mass),
        num(p.youngs),
        num(p.shear),
        l.source.law.alpha,
        num(l.sticking_velocity)
    );
    if let Some(a) = &l.source.assumed {
        let _ = writeln!(s, "# ASSUMED: {a}");
    }
    if let Some(m) = &l.matched {
        let _ = writeln!(
            s,
            "# MATCHED: this model breaks contacts at -delta_C (Marshall), LAMMPS at the tensile force peak. The surface energy {} J/m^2 is written as {} J/m^2 so that LAMMPS's sticking velocity equals this model's, {} m/s (unchanged it would be {:.4} times lower). Above it e(v) differs by up to {:.4} (at {:.3} v_s; {:.4} at 2 v_s).",
            num(m.surface_energy),
            num(m.lammps_surface_energy),
            num(m.sticking_velocity),
            1.0 / m.unmatched_ratio,
            m.max_restitution_difference,
            m.at_speed_ratio,
            m.difference_at_twice
        );
    }
    for m in &l.mapped.mappings {
        let _ = writeln!(s, "#   {} = {} [{}]: {}", m.keyword, num(m.value), m.fidelity, m.meaning);
    }
    let _ = writeln!(s, "pair_coeff {} {} {}", l.source.types.0, l.source.types.1, l.mapped.coeff.args());
    if l.source.types == (1, 2) {
        s.push_str("# wall bodies never meet each other (frozen): the same numbers\n");
        let _ = writeln!(s, "pair_coeff 2 2 {}", l.mapped.coeff.args());
    }
    s
}

/// The include files: `jkrdem.lammps` (the pair style, the particle-particle law and
/// the time step) and, with a wall law, `wall.lammps` (the particle-wall law for
/// frozen type-2 bodies). `header` lines come first in both, as comments.
pub fn include_files(header: &[String], laws: &[LawExport], dt: f64) -> Vec<(String, String)> {
    let mut s = String::new();
    for h in header {
        let _ = writeln!(s, "# {h}");
    }
    let head = s.clone();
    s.push_str("#\n# Include after the atoms exist (read_data or create_box): include jkrdem.lammps\n");
    s.push_str("# Needs: units si, atom_style sphere. Type 1: the particles (radius and density from your data).\n");
    let wall = laws.iter().find(|l| l.source.types == (1, 2));
    if let Some(w) = wall {
        s.push_str("# The wall: wall.lammps (frozen type-2 bodies: include it after this file)");
        if !w.flat_checks.is_empty() {
            s.push_str(", or floor.lammps (a flat plane, its adhesion dropped)");
        }
        s.push_str(".\n");
    }
    s.push_str("comm_modify vel yes\npair_style granular\n");
    for l in laws.iter().filter(|l| l.source.types == (1, 1)) {
        s.push_str(&law_block(l));
    }
    let _ = writeln!(s, "#\n# TIME STEP: the smaller of {HERTZ_FRACTION} t_H (Hertz contact time at the top speed) and {NECK_FRACTION} delta_C / v_s (a late snap-in or break then costs about 0.2 % of the kinetic energy at the sticking velocity):");
    for l in laws {
        let _ = writeln!(
            s,
            "#   {}: {HERTZ_FRACTION} x {} s, {NECK_FRACTION} x {} s",
            l.source.label,
            num(l.hertz_time),
            num(l.neck_time)
        );
    }
    let _ = writeln!(s, "timestep {}", num(dt));
    let mut files = vec![("jkrdem.lammps".to_string(), s)];
    if let Some(w) = wall {
        let mut t = head;
        t.push_str("#\n# Include after jkrdem.lammps, with 2 atom types: type 2 are the wall bodies, kept still by\n");
        t.push_str("# 'fix freeze' (LAMMPS then takes m* = the particle's mass).\n");
        t.push_str(&law_block(w));
        t.push_str(
            "#\n# WALL: in LAMMPS 29 Sep 2021 'fix wall/gran granular jkr' never releases a particle (its position\n",
        );
        t.push_str(
            "# turns NaN) and takes E* = E / (2 (1 - nu)): no flat adhesive wall can be written for it. Make the\n",
        );
        t.push_str("# wall of frozen type-2 bodies: one sphere of radius >= 1e5 r for impacts (R* = r to 1e-5; what\n");
        t.push_str("# in.check_impacts does), or a frozen layer of type-2 particles for a floor (a rough floor, not\n");
        t.push_str("# the flat wall of jkrdem's packings: docs/lammps.md).\n");
        if !w.flat_checks.is_empty() {
            let _ = writeln!(t, "# This wall's adhesion is negligible (sticking velocity {} m/s): floor.lammps writes it as a flat hertz/material wall/gran.", num(w.sticking_velocity));
        }
        files.push(("wall.lammps".to_string(), t));
    }
    files
}

/// `floor.lammps`: the flat wall `fix` of a wall law with negligible adhesion, for
/// LAMMPS's `fix wall/gran granular hertz/material`, whose modulus convention is
/// `E* = E / (2 (1 - nu))` (not the pair style's `E / (2 (1 - nu^2))`). `None` for
/// an adhesive wall.
pub fn floor_file(laws: &[LawExport]) -> Option<String> {
    let l = laws.iter().find(|l| !l.flat_checks.is_empty())?;
    let c = &l.mapped.coeff;
    let p = &l.source.law.pair;
    let e_w = 2.0 * (1.0 - c.poisson) * p.youngs;
    let args = c.args();
    let after_jkr = args.split_once(" damping ").map(|(_, rest)| rest).unwrap_or("");
    let damp = match c.damping {
        super::coeffs::NormalDamping::Tsuji { restitution } => restitution,
        super::coeffs::NormalDamping::Velocity { eta } => eta,
    };
    let mut s = String::new();
    let _ = writeln!(s, "# A flat floor for the particle-wall law, ADHESION DROPPED: its sticking velocity {} m/s is below {FLAT_WALL_FRACTION} of the top speed.", num(l.sticking_velocity));
    s.push_str("# LAMMPS 29 Sep 2021's wall/gran jkr never releases a particle; hertz/material is the non-adhesive limit of the same law.\n");
    let _ = writeln!(s, "# hertz/material E = 2 (1 - nu) E* = {} Pa (wall/gran's modulus convention), E* = {} Pa; the other numbers as pair_coeff 1 2 in wall.lammps.", num(e_w), num(p.youngs));
    s.push_str("# Include after the atoms exist; set the planes first if needed: variable jkrdem_floor_lo index 0.0 / variable jkrdem_floor_hi index NULL\n");
    s.push_str("variable jkrdem_floor_lo index 0.0\nvariable jkrdem_floor_hi index NULL\n");
    let _ = writeln!(
        s,
        "fix jkrdem_floor all wall/gran granular hertz/material {} {} {} damping {after_jkr} zplane ${{jkrdem_floor_lo}} ${{jkrdem_floor_hi}}",
        num(e_w),
        num(damp),
        c.poisson
    );
    Some(s)
}

/// The flat-floor check block: particles falling on `floor.lammps`'s plane at z = 0.
fn floor_block(l: &LawExport, radius: f64, density: f64, dt: f64) -> (String, String) {
    let r = radius;
    let n = l.flat_checks.len();
    let side = (n as f64).sqrt().ceil() as usize;
    let spacing = 6.0 * r;
    let t_touch = TOUCH_STEPS * dt;
    let mut atoms = String::new();
    let mut vel = String::new();
    for (k, c) in l.flat_checks.iter().enumerate() {
        let (x, y) = ((k % side) as f64 * spacing, (k / side) as f64 * spacing);
        let _ = writeln!(
            atoms,
            "{} 1 {} {} {} {} {}",
            k + 1,
            num(2.0 * r),
            num(density),
            num(x),
            num(y),
            num(r + c.0 * t_touch)
        );
        let _ = writeln!(vel, "{} 0 0 {} 0 0 0", k + 1, num(-c.0));
    }
    let top = spacing * side as f64;
    let data = data_file("flat floor", n, 1, [-spacing, -spacing, -r], [top, top, 40.0 * r], &atoms, &vel);
    let mut deck = String::new();
    let _ = writeln!(deck, "\n# ---- particle-floor (flat, adhesion dropped: floor.lammps): {n} impacts ----");
    deck.push_str("clear\nunits si\natom_style sphere\natom_modify map array\nboundary f f f\nread_data check_floor.data\ninclude jkrdem.lammps\ninclude floor.lammps\ntimestep ${dt}\nfix nve all nve/sphere\n");
    let _ = writeln!(deck, "neighbor {} bin\nneigh_modify delay 0 every 1 check yes\nthermo 0", num(0.2 * r));
    deck.push_str(&timed_run(run_time(&l.flat_checks, dt)));
    let per_atom = "variable i equal ${k}\nvariable vout equal vz[${i}]\nvariable att equal (fz[${i}]!=0.0)\n";
    deck.push_str(&result_loop("particle-floor", "floor", &l.flat_checks, per_atom));
    (deck, data)
}

/// How long a check block runs \[s\]: to the first touch, then 30 % past the slowest
/// release this model predicts, and 40 steps more.
fn run_time(checks: &[Check], dt: f64) -> f64 {
    let t_max = checks.iter().filter(|c| !c.2).map(|c| c.3).fold(0.0, f64::max);
    TOUCH_STEPS * dt + 1.3 * t_max + 40.0 * dt
}

/// A LAMMPS data file (`atom_style sphere`) of `count` atoms of `types` types in the
/// box `lo`-`hi`, with its `Atoms` and `Velocities` lines.
fn data_file(title: &str, count: usize, types: usize, lo: [f64; 3], hi: [f64; 3], atoms: &str, vel: &str) -> String {
    let mut s = format!("{title} check impacts (jkrdem export)\n\n{count} atoms\n{types} atom types\n\n");
    for (a, (lo, hi)) in ["x", "y", "z"].iter().zip(lo.iter().zip(hi.iter())) {
        let _ = writeln!(s, "{} {} {a}lo {a}hi", num(*lo), num(*hi));
    }
    let _ = write!(s, "\nAtoms # sphere\n\n{atoms}\nVelocities\n\n{vel}");
    s
}

/// The loop that prints one `check_impacts.csv` row per impact of `checks`:
/// `per_atom` defines, from the loop index `k`, the atom `i`, its normal rebound
/// velocity `vout` and whether it is still attached `att`.
fn result_loop(label: &str, tag: &str, checks: &[Check], per_atom: &str) -> String {
    let speeds: Vec<String> = checks.iter().map(|c| num(c.0)).collect();
    let expected: Vec<String> = checks.iter().map(|c| format!("{:.10}", c.1)).collect();
    let times: Vec<String> = checks.iter().map(|c| if c.2 { "0".into() } else { num(c.3) }).collect();
    let mut s = String::new();
    let _ = writeln!(s, "variable vin index {}", speeds.join(" "));
    let _ = writeln!(s, "variable ejk index {}", expected.join(" "));
    let _ = writeln!(s, "variable tjk index {}", times.join(" "));
    let _ = writeln!(s, "variable k loop {}", checks.len());
    let _ = writeln!(s, "label next_{tag}");
    s.push_str(per_atom);
    s.push_str("variable tl equal f_tc[${i}]*v_nrun*v_dt\n");
    let _ = writeln!(s, "print \"{label},${{k}},${{vin}},$(v_vout/v_vin*(1-v_att):%.10f),${{ejk}},$(v_att),$(v_tl:%.6e),${{tjk}}\" append check_impacts.csv screen yes");
    let _ = writeln!(s, "next vin\nnext ejk\nnext tjk\nnext k\njump SELF next_{tag}");
    s
}

/// The run of a check block lasting `run` seconds, with each atom's steps in contact
/// counted (`f_tc` times `nrun dt` is its contact time).
fn timed_run(run: f64) -> String {
    format!(
        "variable nrun equal ceil({}/v_dt)\nvariable inc atom (fx!=0.0)||(fy!=0.0)||(fz!=0.0)\nfix tc all ave/atom 1 ${{nrun}} ${{nrun}} v_inc\nrun ${{nrun}}\n",
        num(run)
    )
}

/// The data file of a check block and its run time \[s\]. `wall`: particles on the
/// cap of a frozen sphere (atom 1); else head-on pairs.
fn check_data(l: &LawExport, radius: f64, density: f64, dt: f64, wall: bool) -> (String, f64) {
    let r = radius;
    let n = l.checks.len();
    let side = (n as f64).sqrt().ceil() as usize;
    let spacing = 6.0 * r;
    let t_touch = TOUCH_STEPS * dt;
    let mut atoms = String::new();
    let mut vel = String::new();
    let (count, box_lo, box_hi);
    if wall {
        let rw = WALL_SPHERE * r;
        let _ = writeln!(atoms, "1 2 {} {} 0 0 0", num(2.0 * rw), num(density));
        let _ = writeln!(vel, "1 0 0 0 0 0 0");
        let half = 0.5 * (side as f64 - 1.0) * spacing;
        for (k, c) in l.checks.iter().enumerate() {
            let (x, y) = ((k % side) as f64 * spacing - half, (k / side) as f64 * spacing - half);
            let norm = (x * x + y * y + rw * rw).sqrt();
            let n_hat = [x / norm, y / norm, rw / norm];
            let d = rw + r + c.0 * t_touch;
            let id = k + 2;
            let _ = writeln!(
                atoms,
                "{id} 1 {} {} {} {} {}",
                num(2.0 * r),
                num(density),
                num(d * n_hat[0]),
                num(d * n_hat[1]),
                num(d * n_hat[2])
            );
            let _ =
                writeln!(vel, "{id} {} {} {} 0 0 0", num(-c.0 * n_hat[0]), num(-c.0 * n_hat[1]), num(-c.0 * n_hat[2]));
        }
        count = n + 1;
        let l_box = 1.1 * rw;
        box_lo = [-l_box, -l_box, -1.1 * rw];
        box_hi = [l_box, l_box, rw + 40.0 * r];
    } else {
        for (k, c) in l.checks.iter().enumerate() {
            let (y, z) = ((k % side) as f64 * spacing, (k / side) as f64 * spacing);
            let x = r + 0.5 * c.0 * t_touch;
            let _ =
                writeln!(atoms, "{} 1 {} {} {} {} {}", 2 * k + 1, num(2.0 * r), num(density), num(-x), num(y), num(z));
            let _ =
                writeln!(atoms, "{} 1 {} {} {} {} {}", 2 * k + 2, num(2.0 * r), num(density), num(x), num(y), num(z));
            let _ = writeln!(vel, "{} {} 0 0 0 0 0", 2 * k + 1, num(0.5 * c.0));
            let _ = writeln!(vel, "{} {} 0 0 0 0 0", 2 * k + 2, num(-0.5 * c.0));
        }
        count = 2 * n;
        box_lo = [-40.0 * r, -spacing, -spacing];
        box_hi = [40.0 * r, spacing * side as f64, spacing * side as f64];
    }
    let types = if wall { 2 } else { 1 };
    (data_file(l.source.label, count, types, box_lo, box_hi, &atoms, &vel), run_time(&l.checks, dt))
}

/// Position resolution near the frozen wall sphere's surface \[m\]: one ulp of `1e5 r`.
fn resolution(radius: f64) -> f64 {
    WALL_SPHERE * radius * f64::EPSILON
}

/// Whether the frozen wall sphere can check a wall law: its neck `delta_C` is at
/// least 1e3 times the position resolution there (a 1e-3 relative error in the overlap).
fn sphere_resolves(l: &LawExport, radius: f64) -> bool {
    l.source.law.pair.critical_overlap() >= 1e3 * resolution(radius)
}

/// Whether the check deck runs a law's [`LawExport::checks`]: always for
/// particle-particle; for a wall only where its adhesion is not negligible (then the
/// flat floor checks it) and the wall sphere resolves its neck.
fn checks_run(l: &LawExport, radius: f64) -> bool {
    l.source.types != (1, 2) || (l.flat_checks.is_empty() && sphere_resolves(l, radius))
}

/// The check deck and its data files: `(name, contents)` pairs.
pub fn check_deck(laws: &[LawExport], radius: f64, density: f64, dt: f64) -> Vec<(String, String)> {
    let mut deck = String::new();
    let _ = writeln!(deck, "# in.check_impacts: normal impacts of the exported set in LAMMPS, to compare with jkrdem (check_expected.csv).");
    let _ = writeln!(deck, "# Run in this folder:  lmp -in in.check_impacts        (a smaller step: lmp -var dt 1e-12 -in in.check_impacts)");
    let _ = writeln!(deck, "# Writes check_impacts.csv: scene,k,v_in,e_lammps,e_jkrdem,attached,t_lammps,t_jkrdem (attached = still in contact at the end: stuck, e_lammps then 0; t: contact times [s]).");
    let _ = writeln!(deck, "variable dt index {}", num(dt));
    let _ = writeln!(
        deck,
        "print \"scene,k,v_in,e_lammps,e_jkrdem,attached,t_lammps,t_jkrdem\" file check_impacts.csv screen no"
    );
    let mut files = vec![];
    for l in laws {
        let wall = l.source.types == (1, 2);
        if wall && !l.flat_checks.is_empty() {
            // Negligible adhesion: its neck (delta_C) is below what positions near the
            // 1e5 r sphere resolve; the flat floor block checks this law instead.
            let _ = writeln!(deck, "\n# ---- particle-wall: adhesion negligible, checked on the flat floor below ----");
            continue;
        }
        if wall && !sphere_resolves(l, radius) {
            let _ = writeln!(
                deck,
                "\n# ---- particle-wall: NOT CHECKED: its neck delta_C = {} m is below 1e3 x the position resolution near a 1e5 r sphere ({} m) ----",
                num(l.source.law.pair.critical_overlap()),
                num(resolution(radius))
            );
            continue;
        }
        let tag = if wall { "wall" } else { "pairs" };
        let (data, run) = check_data(l, radius, density, dt, wall);
        let data_name = format!("check_{tag}.data");
        let _ = writeln!(deck, "\n# ---- {}: {} impacts ----", l.source.label, l.checks.len());
        deck.push_str("clear\nunits si\natom_style sphere\natom_modify map array\nboundary f f f\n");
        if !wall {
            deck.push_str("processors 1 * *\n");
        }
        let _ = writeln!(deck, "read_data {data_name}\ninclude jkrdem.lammps");
        if wall {
            deck.push_str("include wall.lammps\n");
        }
        deck.push_str("timestep ${dt}\n");
        if wall {
            deck.push_str(
                "group wall id 1\ngroup part subtract all wall\nfix frz wall freeze\nfix nve part nve/sphere\n",
            );
        } else {
            deck.push_str("fix nve all nve/sphere\n");
        }
        let _ = writeln!(deck, "neighbor {} bin\nneigh_modify delay 0 every 1 check yes\nthermo 0", num(0.2 * radius));
        deck.push_str(&timed_run(run));
        let per_atom = if wall {
            "variable i equal ${k}+1\n\
             variable dist equal sqrt(x[${i}]^2+y[${i}]^2+z[${i}]^2)\n\
             variable vout equal (vx[${i}]*x[${i}]+vy[${i}]*y[${i}]+vz[${i}]*z[${i}])/v_dist\n\
             variable att equal (fx[${i}]!=0.0)||(fy[${i}]!=0.0)||(fz[${i}]!=0.0)\n"
        } else {
            "variable i equal 2*${k}-1\nvariable j equal 2*${k}\nvariable vout equal vx[${j}]-vx[${i}]\nvariable att equal (fx[${i}]!=0.0)\n"
        };
        deck.push_str(&result_loop(l.source.label, tag, &l.checks, per_atom));
        files.push((data_name, data));
    }
    for l in laws.iter().filter(|l| !l.flat_checks.is_empty()) {
        let (block, data) = floor_block(l, radius, density, dt);
        deck.push_str(&block);
        files.push(("check_floor.data".to_string(), data));
    }
    files.insert(0, ("in.check_impacts".to_string(), deck));
    let mut csv = String::from("scene,k,v_in,e_jkrdem,stuck,contact_time\n");
    for l in laws {
        for (k, c) in l.checks.iter().enumerate().filter(|_| checks_run(l, radius)) {
            let _ = writeln!(csv, "{},{},{},{},{},{}", l.source.label, k + 1, c.0, c.1, u8::from(c.2), c.3);
        }
        for (k, c) in l.flat_checks.iter().enumerate() {
            let _ = writeln!(csv, "particle-floor,{},{},{},{},{}", k + 1, c.0, c.1, u8::from(c.2), c.3);
        }
    }
    files.push(("check_expected.csv".to_string(), csv));
    files
}
