//! Deterministic input families for testing, fuzz seeds, benchmarks and the `monge predicates` self-check
//! (feature `oracle`): uniform input, near-degenerate input (points on a line, plane, circle or sphere computed in
//! floating point), exactly degenerate dyadic input (integer lattices, circles and spheres scaled by `2^k`, points
//! orthogonal to one dyadic sphere with weight `|p - c|^2 - R`) with their 1-ulp nudges, all at extreme scales.

/// SplitMix64: a tiny deterministic generator, so the families do not depend on a random-number crate.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform integer in `[lo, hi]`.
    pub fn int(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next_u64() % ((hi - lo + 1) as u64)) as i64
    }
    /// A standard normal sample (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = self.unit().max(1e-300);
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// How a family's tuples relate to the degenerate configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Coordinates uniform in `[0, 1)`; weights (if any) uniform in `[0, 1e-3)`.
    Uniform,
    /// On a line/plane/circle/sphere up to floating-point rounding of the construction.
    NearDegenerate,
    /// Exactly degenerate dyadic configurations (the exact value is zero).
    ExactlyDegenerate,
    /// Exactly degenerate configurations with the last point (or its weight) moved by one ulp.
    OneUlpNudge,
    /// Exactly degenerate configurations scaled by `2^k` for large `|k|` (exactness kept where no underflow).
    ExtremeScale,
}

impl Family {
    /// All families, in report order.
    pub const ALL: [Family; 5] =
        [Family::Uniform, Family::NearDegenerate, Family::ExactlyDegenerate, Family::OneUlpNudge, Family::ExtremeScale];

    /// A short stable name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Uniform => "uniform",
            Family::NearDegenerate => "near_degenerate",
            Family::ExactlyDegenerate => "exactly_degenerate",
            Family::OneUlpNudge => "one_ulp_nudge",
            Family::ExtremeScale => "extreme_scale",
        }
    }
}

fn nudge(x: f64, up: bool) -> f64 {
    if up {
        x.next_up()
    } else {
        x.next_down()
    }
}

/// A random exact integer point on the sphere of squared radius `r2` (found by search), or on the circle when
/// `dim == 2`; the representations of 5^2 * 13^2 = 4225 and of 65^2 = 4225 are plentiful.
fn lattice_sphere_point(rng: &mut SplitMix64, dim: usize) -> [i64; 3] {
    const R2: i64 = 4225;
    loop {
        let x = rng.int(-65, 65);
        let y = rng.int(-65, 65);
        let rest = R2 - x * x - y * y;
        if rest < 0 {
            continue;
        }
        if dim == 2 {
            if rest == 0 {
                return [x, y, 0];
            }
            // On the circle x^2 + y^2 = R2 only.
            let s = (R2 - x * x) as f64;
            let yy = s.sqrt() as i64;
            if yy * yy == R2 - x * x {
                return [x, if rng.next_u64() % 2 == 0 { yy } else { -yy }, 0];
            }
            continue;
        }
        let z = (rest as f64).sqrt() as i64;
        if z * z == rest {
            return [x, y, if rng.next_u64() % 2 == 0 { z } else { -z }];
        }
    }
}

/// One tuple of `n` points with `dim` coordinates (plus a weight when `weighted`) from `family`.
/// The points are flattened: `n * (dim + weighted)` values.
pub fn tuple(rng: &mut SplitMix64, family: Family, n: usize, dim: usize, weighted: bool) -> Vec<f64> {
    let width = dim + usize::from(weighted);
    let lifted = n == dim + 2; // in-circle/in-sphere shaped (else orientation shaped: n == dim + 1)
    let mut out = vec![0.0; n * width];
    match family {
        Family::Uniform => {
            for (i, v) in out.iter_mut().enumerate() {
                *v = if weighted && i % width == dim { 1e-3 * rng.unit() } else { rng.unit() };
            }
        }
        Family::NearDegenerate => {
            let centre: Vec<f64> = (0..dim).map(|_| rng.unit()).collect();
            let radius = 0.1 + rng.unit();
            let normal: Vec<f64> = (0..dim).map(|_| rng.normal()).collect();
            for i in 0..n {
                let mut dir: Vec<f64> = (0..dim).map(|_| rng.normal()).collect();
                if weighted {
                    // Weighted points orthogonal to the sphere (centre, radius) up to rounding.
                    let p: Vec<f64> = dir.iter().zip(&centre).map(|(d, c)| c + 0.5 * d).collect();
                    let d2: f64 = p.iter().zip(&centre).map(|(x, c)| (x - c) * (x - c)).sum();
                    out[i * width..i * width + dim].copy_from_slice(&p);
                    out[i * width + dim] = d2 - radius * radius;
                    continue;
                }
                if lifted {
                    let len = dir.iter().map(|x| x * x).sum::<f64>().sqrt();
                    for d in dir.iter_mut() {
                        *d *= radius / len;
                    }
                } else {
                    // On the hyperplane through `centre` orthogonal to `normal`, up to rounding.
                    let nn: f64 = normal.iter().map(|x| x * x).sum();
                    let dn: f64 = dir.iter().zip(&normal).map(|(a, b)| a * b).sum();
                    for (d, m) in dir.iter_mut().zip(&normal) {
                        *d -= dn / nn * m;
                    }
                }
                for c in 0..dim {
                    out[i * width + c] = centre[c] + dir[c];
                }
            }
        }
        Family::ExactlyDegenerate | Family::OneUlpNudge | Family::ExtremeScale => {
            let scale_exp = match family {
                // Weights scale by 2^(2k): keep them finite and normal.
                Family::ExtremeScale if weighted => rng.int(400, 500) * if rng.next_u64() % 2 == 0 { 1 } else { -1 },
                // Down to subnormal coordinates (integers below 2^11 times 2^-1070 are still exact).
                Family::ExtremeScale => {
                    if rng.next_u64() % 2 == 0 {
                        rng.int(400, 1000)
                    } else {
                        -rng.int(400, 1070)
                    }
                }
                _ => rng.int(-20, 20),
            } as i32;
            let scale = 2f64.powi(scale_exp.clamp(-1000, 1000)) * 2f64.powi(scale_exp - scale_exp.clamp(-1000, 1000));
            let offset: Vec<i64> = (0..dim).map(|_| rng.int(-1000, 1000)).collect();
            let plane = [rng.int(-5, 5), rng.int(-5, 5)];
            let power_radius = rng.int(0, 5000);
            for i in 0..n {
                let p: [i64; 3] = if lifted && weighted {
                    [rng.int(-100, 100), rng.int(-100, 100), if dim == 3 { rng.int(-100, 100) } else { 0 }]
                } else if lifted {
                    lattice_sphere_point(rng, dim)
                } else {
                    // A lattice line (2D) or plane (3D) through the origin.
                    let (u, v) = (rng.int(-100, 100), rng.int(-100, 100));
                    if dim == 2 {
                        [u, plane[0] * u, 0]
                    } else {
                        [u, v, plane[0] * u + plane[1] * v]
                    }
                };
                for c in 0..dim {
                    out[i * width + c] = ((p[c] + offset[c]) as f64) * scale;
                }
                if weighted {
                    // Orthogonal to the sphere centred at `offset` with squared radius `power_radius`.
                    let d2: i64 = p[..dim].iter().map(|x| x * x).sum();
                    out[i * width + dim] = ((d2 - power_radius) as f64) * scale * scale;
                }
            }
            if family == Family::OneUlpNudge {
                let last = (n - 1) * width + if weighted { dim } else { rng.int(0, dim as i64 - 1) as usize };
                out[last] = nudge(out[last], rng.next_u64() % 2 == 0);
            }
        }
    }
    out
}
