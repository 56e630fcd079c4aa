use jkrdem::contact::BreakRule;
use jkrdem::scene::impact::{scaled_impact, Integrator};
fn main() {
    let rule = BreakRule::Marshall;
    let vc0 = (2.0 * rule.scaled_pull_off_work()).sqrt();
    for &h in &[0.4, 0.2, 0.1, 0.05, 0.025] {
        let integ = Integrator { step: h, max_steps: 10_000_000 };
        let mut maxerr: f64 = 0.0;
        let mut st = 0u64;
        let mut n = 0;
        for i in 0..200 {
            let v = vc0 * 1.05 * (1000f64).powf(i as f64 / 199.0);
            let r = scaled_impact(0.0, rule, v, &integ).unwrap();
            let ex = (1.0 - (vc0 / v).powi(2)).sqrt();
            maxerr = maxerr.max((r.e - ex).abs());
            st += r.steps;
            n += 1;
        }
        // damped: reference at h/16
        let fine = Integrator { step: h / 16.0, max_steps: 100_000_000 };
        let mut maxd: f64 = 0.0;
        let mut std = 0;
        for i in 0..100 {
            let v = vc0 * 1.5 * (1000f64).powf(i as f64 / 99.0);
            for &a in &[0.3, 1.0] {
                let r = scaled_impact(a, rule, v, &integ).unwrap();
                let rf = scaled_impact(a, rule, v, &fine).unwrap();
                maxd = maxd.max((r.e - rf.e).abs());
                std += r.steps;
            }
        }
        println!(
            "h={h} undamped maxerr={maxerr:.3e} steps/imp={} damped maxerr={maxd:.3e} steps={}",
            st / n,
            std / 200
        );
    }
    let integ = Integrator::default();
    let t = std::time::Instant::now();
    let mut s = 0.0;
    let n = 100000;
    for i in 0..n {
        let v = vc0 * 0.5 * (200f64).powf(i as f64 / n as f64);
        s += scaled_impact(0.3, rule, v, &integ).unwrap().e;
    }
    let el = t.elapsed().as_secs_f64();
    println!("{} impacts/s  (sum {s})", n as f64 / el);
}
