//! The evacuation example of the space-time paper (Section 4.2, Figures 3–4) under grid refinement, against its
//! closed form.
//!
//! `NT=9 ITERS=1500 cargo run --release -p monge-transport --example evacuation_study -- [N ...]` (grid sizes,
//! default 32 64; `NT` time cells, default `2 (N / 8) + 1`; `ITERS` Douglas–Rachford iterations, default 1000).
//!
//! Measured here (NT=9, ITERS=1500): W2^2 +35.6% and +13.3% of the closed form at 32^2 and 64^2 (at 64^2 within
//! 0.2% of the discrete nearest-cell projection), peak rise 10.8 and 18.5 in the paper's units, and 85% and 101%
//! of the hole's mass gained within two cells of its circle; 64^2 took about 3 minutes per hole.
//!
//! Uniform unit mass on the disk of radius `R = 0.4`, a hole of radius `a = 0.1` imposed at `t = 1/2`, solved by
//! the `t = 1/2` reflection with Solver A (proximal splitting, a converging reference). The final density is free
//! with support `K = disk \ hole`, so it is the `W2` projection of `rho0` on measures supported in `K`: every
//! point of the hole goes to its nearest point of `K`, the hole's circle. Hence `W2^2 = a^4 / (6 R^2)` and the hole's
//! whole mass `a^2 / R^2` ends on the circle, a singular measure: the peak density grows without bound under
//! refinement (like `1 / h` in the limit), and the piling is the same all round the hole, wherever the hole is
//! (the asymmetry of the paper's Figure 4, right, is not in the exact answer).
use monge_transport::spacetime::bb::{solve_bb, BbOptions};
use monge_transport::spacetime::descent::reflected_problem;
use monge_transport::spacetime::Density;
use std::time::Instant;

fn main() {
    let sizes: Vec<usize> = std::env::args().skip(1).map(|s| s.parse().expect("grid sizes")).collect::<Vec<_>>();
    let sizes = if sizes.is_empty() { vec![32, 64] } else { sizes };
    let iterations: usize = std::env::var("ITERS").ok().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let (big_r, a) = (0.4f64, 0.1f64);
    let exact = a.powi(4) / (6.0 * big_r * big_r);
    println!("closed form: W2^2 = a^4/(6 R^2) = {exact:.5e}, hole mass a^2/R^2 = {:.4}", a * a / (big_r * big_r));
    for &n in &sizes {
        let nt = std::env::var("NT").ok().and_then(|s| s.parse().ok()).unwrap_or(2 * (n / 8) + 1);
        let rho = Density::ball(&[n, n], &[0.5, 0.5], big_r).unwrap();
        let d2 = |x: &[f64], c: [f64; 2]| (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2);
        let allowed: Vec<bool> = (0..n * n).map(|i| d2(&rho.centre(i), [0.5, 0.5]) < big_r * big_r).collect();
        let dv = 1.0 / (n * n) as f64;
        let u = rho.values.iter().cloned().fold(0.0, f64::max);
        for (name, hc) in [("centre", [0.5, 0.5]), ("near boundary", [0.5, 0.76])] {
            let hole: Vec<bool> = (0..n * n).map(|i| allowed[i] && d2(&rho.centre(i), hc) < a * a).collect();
            let fin: Vec<bool> = (0..n * n).map(|i| allowed[i] && !hole[i]).collect();
            // The discrete projection: each hole cell's mass to the nearest centre of K.
            let kept: Vec<Vec<f64>> = (0..n * n).filter(|&i| fin[i]).map(|i| rho.centre(i)).collect();
            let projection: f64 = (0..n * n)
                .filter(|&i| hole[i])
                .map(|i| {
                    let x = rho.centre(i);
                    rho.values[i] * dv * kept.iter().map(|y| d2(y, [x[0], x[1]])).fold(f64::INFINITY, f64::min)
                })
                .sum();
            let hole_mass: f64 = (0..n * n).filter(|&i| hole[i]).map(|i| rho.values[i] * dv).sum();
            let p = reflected_problem(&rho, nt, &allowed, &fin).unwrap();
            let t = Instant::now();
            let s = solve_bb(&p, &BbOptions { iterations, ..Default::default() }).unwrap();
            let mid = s.density_at(0.5);
            let peak = mid.iter().cloned().fold(0.0, f64::max);
            // Mass gained within two cells of the hole's circle, on its lower and upper halves.
            let h = 1.0 / n as f64;
            let (mut low, mut up, mut far) = (0.0, 0.0, 0.0);
            for i in 0..n * n {
                if !fin[i] {
                    continue;
                }
                let x = rho.centre(i);
                let gain = (mid[i] - rho.values[i]) * dv;
                if d2(&x, hc).sqrt() < a + 2.0 * h {
                    if x[1] < hc[1] {
                        low += gain
                    } else {
                        up += gain
                    }
                } else {
                    far += gain;
                }
            }
            println!(
                "{n:>4}^2 x {nt:>3} {name:>13}: W2^2 {:.5e} (closed form {:+.1}%, discrete projection {:.5e}), \
                 peak rise {:.2} (paper units, x h = {:.3}), rim gain {:.4} of hole mass {:.4} (lower {:.4}, \
                 upper {:.4}), gain farther out {:+.4}, coupling {:.1e}, {:.1} s",
                s.w2_squared / 4.0,
                100.0 * (s.w2_squared / 4.0 - exact) / exact,
                projection,
                3.0 * (peak - u) / u,
                3.0 * (peak - u) / u * h,
                low + up,
                hole_mass,
                low,
                up,
                far,
                s.stationarity,
                t.elapsed().as_secs_f64()
            );
        }
    }
}
