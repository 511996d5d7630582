use monge_transport::spacetime::bb::{solve_bb, BbOptions};
use monge_transport::spacetime::descent::Problem;
use monge_transport::spacetime::Density;
fn main() {
    let n = 32;
    let g0 = Density::gaussian(&[n, n], &[0.35, 0.4], &[0.08, 0.06]).unwrap();
    let g1 = Density::gaussian(&[n, n], &[0.65, 0.6], &[0.06, 0.09]).unwrap();
    let p = Problem::new(&g0, &g1, 32, None).unwrap();
    let t = std::time::Instant::now();
    let a = solve_bb(&p, &BbOptions { iterations: 200, ..Default::default() }).unwrap();
    println!("{:.2} s, w2 {}", t.elapsed().as_secs_f64(), a.w2_squared);
}
