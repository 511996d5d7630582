use monge_geometry::bvh::TriangleBvh;
use monge_geometry::mesh::TriMesh;
use monge_geometry::restricted::{LaguerreDiagram, SimplexSoup};
use monge_geometry::triangulation::hilbert_order;
use std::time::Instant;
fn main() {
    let mesh = TriMesh::torus(120, 48);
    let soup = SimplexSoup::from_tri_mesh(&mesh).unwrap();
    let text = std::fs::read_to_string("/tmp/tor/quantized_points.txt").unwrap();
    let raw: Vec<[f64; 3]> = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()).map(|l| {
        let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect(); [v[0], v[1], v[2]] }).collect();
    let sites: Vec<[f64; 3]> = hilbert_order(&raw).iter().map(|&k| raw[k as usize]).collect();
    let bvh = TriangleBvh::new(&mesh);
    let psi: Vec<f64> = sites.iter().map(|&p| -bvh.closest_point(p).unwrap().dist2).collect();
    let d = LaguerreDiagram::new(&soup, &sites, &psi).unwrap();
    let mut times = Vec::new();
    let mut total = 0.0;
    for _ in 0..31 {
        let t = Instant::now();
        let c = d.integrate();
        times.push(t.elapsed().as_secs_f64());
        total += c.mass.iter().sum::<f64>();
    }
    #[cfg(any())]
    {}
    let c: Vec<usize> = monge_geometry::restricted::CNT.iter().map(|x| x.load(std::sync::atomic::Ordering::Relaxed) / 31).collect();
    println!("{c:?}");
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("integrate median {:.4} min {:.4} ({total:.3})", times[15], times[0]);
}
