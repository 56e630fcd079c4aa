use jkrdem::dem::Team;
fn main() {
    Team::scope(2, |team| {
        for _ in 0..3 {
            let t = std::time::Instant::now();
            let n = 200_000;
            for _ in 0..n {
                team.run(2, &|_| {});
            }
            println!("run: {:.3} us per call", t.elapsed().as_secs_f64() / n as f64 * 1e6);
            let t = std::time::Instant::now();
            for _ in 0..n {
                let v: Vec<usize> = vec![0, 1];
                let _ = team.map(v, |x| x + 1);
            }
            println!("map: {:.3} us per call", t.elapsed().as_secs_f64() / n as f64 * 1e6);
        }
    });
}
