//! The cost-against-iteration curves of the paper's Figures 6.4 (projected gradient) and 6.5 (FISTA): VOMT run
//! for a fixed number of outer iterations without Algorithm 5.1's stopping rule, and the first FISTA iteration whose
//! cost reaches the projected gradient's last cost.
//!
//! `cargo run --release -p monge-transport --example vomt_curves -- MESH [OUTER=200] [VSEM_PER_PROJECTION=5] [CAP]`
//! (`CAP`: the step cap `s` of `BallOptions::step_cap`, `alpha <= s / L`; none by default).

use monge_geometry::{io::read_mesh, mesh::Mesh};
use monge_transport::volume::{map_to_ball, BallMethod, BallOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: vomt_curves MESH [OUTER=200] [VSEM_PER_PROJECTION=5] [CAP]");
        std::process::exit(2);
    };
    let outer: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(200);
    let k: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(5);
    let step_cap: Option<f64> = args.get(4).and_then(|a| a.parse().ok());
    let mesh = match read_mesh(std::path::Path::new(path)) {
        Ok(Mesh::Volume(m)) => m,
        Ok(_) => {
            eprintln!("{path}: not a tet mesh");
            std::process::exit(1);
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let curve = |fista: bool| {
        let opts = BallOptions {
            method: BallMethod::Vomt,
            fista,
            vomt_iterations: outer,
            vsem_iterations: k,
            stop_on_rise: false,
            step_cap,
            ..Default::default()
        };
        let r = map_to_ball(&mesh, &opts).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(1)
        });
        let costs: Vec<f64> = r.history.iter().filter(|h| h.stage == "vomt").map(|h| h.transport_cost).collect();
        let stds: Vec<f64> = r.history.iter().filter(|h| h.stage == "vomt").map(|h| h.stretch_std).collect();
        (costs, stds, r.history.last().map_or(0.0, |h| h.seconds))
    };
    let (pg, pg_std, pg_s) = curve(false);
    let (fi, fi_std, fi_s) = curve(true);
    println!("iteration  pg_cost  pg_stretch_std  fista_cost  fista_stretch_std");
    for m in 0..pg.len().max(fi.len()) {
        let cell = |v: &[f64], m: usize| v.get(m).map_or("-".to_string(), |x| format!("{x:.6}"));
        println!("{m} {} {} {} {}", cell(&pg, m), cell(&pg_std, m), cell(&fi, m), cell(&fi_std, m));
    }
    let last = *pg.last().unwrap();
    let min_pg = pg.iter().cloned().fold(f64::INFINITY, f64::min);
    let reach = fi.iter().position(|&c| c <= last);
    eprintln!(
        "{path}: {outer} outer iterations, {k} VSEM steps per projection; PG last cost {last:.6} (min {min_pg:.6}, \
         {pg_s:.1} s); FISTA min {:.6} ({fi_s:.1} s); FISTA reaches PG's last cost at iteration {}",
        fi.iter().cloned().fold(f64::INFINITY, f64::min),
        reach.map_or("never".to_string(), |m| m.to_string())
    );
}
