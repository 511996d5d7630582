//! Profiling aid: instruction counts of the filtered predicates on uniform input (`perf stat -e instructions`).
use monge_predicates::families::{tuple, Family, SplitMix64};

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "power_insphere".into());
    let mut rng = SplitMix64::new(5);
    let w = which.starts_with("power");
    let width = if w { 4 } else { 3 };
    let tuples: Vec<Vec<f64>> = (0..100_000).map(|_| tuple(&mut rng, Family::Uniform, 5, 3, w)).collect();
    let mut acc = 0i64;
    let reps: usize = std::env::args().nth(2).and_then(|r| r.parse().ok()).unwrap_or(50);
    for _ in 0..reps {
        for t in &tuples {
            let p = |i: usize| -> [f64; 4] { std::array::from_fn(|c| if c < width { t[i * width + c] } else { 0.0 }) };
            let q = |i: usize| -> [f64; 3] { std::array::from_fn(|c| t[i * width + c]) };
            acc += match which.as_str() {
                "power_insphere" => monge_predicates::power_insphere(p(0), p(1), p(2), p(3), p(4)),
                "insphere" => monge_predicates::insphere(q(0), q(1), q(2), q(3), q(4)),
                "orient3d" => monge_predicates::orient3d(q(0), q(1), q(2), q(3)),
                _ => monge_predicates::Sign::of_f64(p(0)[0] + q(4)[1]),
            }
            .to_i32() as i64;
        }
    }
    println!("{acc}");
}
