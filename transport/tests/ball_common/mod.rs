//! Shared by the ball-map tests: the folded tets of a map recounted independently of the library, by the exact
//! `orient3d` of each image tet.

/// Image tets of `tets` under `positions` that are not positively oriented (exact).
pub fn exact_folds(tets: &[[u32; 4]], positions: &[[f64; 3]]) -> usize {
    tets.iter()
        .filter(|t| {
            let [a, b, c, d] = t.map(|v| positions[v as usize]);
            monge_predicates::orient3d(a, b, c, d) != monge_predicates::Sign::Negative
        })
        .count()
}
