//! Profiling aid: times the exact stage of insphere and power_insphere on near-cospherical input.
use monge_predicates::families::{tuple, Family, SplitMix64};
use std::time::Instant;

fn main() {
    let mut rng = SplitMix64::new(3);
    let family = match std::env::args().nth(1).as_deref() {
        Some("exact") => Family::ExactlyDegenerate,
        Some("nudge") => Family::OneUlpNudge,
        Some("extreme") => Family::ExtremeScale,
        _ => Family::NearDegenerate,
    };
    let ins: Vec<Vec<f64>> = (0..20000).map(|_| tuple(&mut rng, family, 5, 3, false)).collect();
    let pow: Vec<Vec<f64>> = (0..20000).map(|_| tuple(&mut rng, family, 5, 3, true)).collect();
    let p3 = |t: &[f64], i: usize| [t[3 * i], t[3 * i + 1], t[3 * i + 2]];
    let p4 = |t: &[f64], i: usize| [t[4 * i], t[4 * i + 1], t[4 * i + 2], t[4 * i + 3]];
    for _ in 0..5 {
        let s = Instant::now();
        let mut acc = 0;
        for t in &ins {
            acc += monge_predicates::insphere(p3(t, 0), p3(t, 1), p3(t, 2), p3(t, 3), p3(t, 4)).to_i32();
        }
        let a = s.elapsed().as_nanos() as f64 / ins.len() as f64;
        let s = Instant::now();
        for t in &pow {
            acc += monge_predicates::power_insphere(p4(t, 0), p4(t, 1), p4(t, 2), p4(t, 3), p4(t, 4)).to_i32();
        }
        let b = s.elapsed().as_nanos() as f64 / pow.len() as f64;
        println!("insphere {a:.0} ns, power_insphere {b:.0} ns ({acc})");
    }
}
