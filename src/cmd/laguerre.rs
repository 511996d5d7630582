//! `monge laguerre --mesh MESH --sites SITES [--weights PSI] [--out DIR] [--json]`: the restricted Laguerre cells
//! of weighted sites on a surface or volume mesh (simplex-soup paper, Section 6.1), with per-site masses and
//! centroids, and a picture of the pieces coloured by owner.

use super::CliError;
use monge_geometry::io::read_mesh;
use monge_geometry::mesh::Mesh;
use monge_geometry::restricted::{LaguerreDiagram, Pieces, SimplexSoup};
use monge_geometry::triangulation::read_points_file;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `monge laguerre`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The source mesh (triangles: a surface or soup; tetrahedra: a volume), any format the mesh layer reads.
    #[arg(long)]
    pub mesh: PathBuf,
    /// Text file with one site per line, `x y z`.
    #[arg(long)]
    pub sites: PathBuf,
    /// Text file with one weight psi per line (cell i: |x - y_i|^2 + psi_i minimal); all zero by default.
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Write `cells.txt` (per site: mass and centroid) and `pieces.ply` (the pieces coloured by owner) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object on stdout instead of the summary on stderr.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Report {
    n_sites: usize,
    n_pieces: usize,
    total_mass: f64,
    masses: Vec<f64>,
    centroids: Vec<Option<[f64; 3]>>,
    seconds: f64,
}

/// Run `monge laguerre`.
pub fn run(args: Args) -> Result<(), CliError> {
    let mesh = read_mesh(&args.mesh)?;
    let soup = match &mesh {
        Mesh::Surface(m) => SimplexSoup::from_tri_mesh(m),
        Mesh::Volume(m) => SimplexSoup::from_tet_mesh(m),
    }
    .map_err(|e| CliError::Input(format!("{}: {e}", args.mesh.display())))?;
    let sites = read_points_file(&args.sites).map_err(|e| CliError::Input(e.to_string()))?;
    if sites.weights.is_some() {
        return Err(CliError::Input(format!(
            "{}: sites are `x y z` lines; give weights with --weights",
            args.sites.display()
        )));
    }
    let psi = match &args.weights {
        Some(path) => read_weights(path, sites.points.len())?,
        None => vec![0.0; sites.points.len()],
    };
    let outputs = match &args.out {
        Some(dir) => Some(prepare_out(dir, &["cells.txt", "pieces.ply"], args.force)?),
        None => None,
    };

    let start = Instant::now();
    let diagram = LaguerreDiagram::new(&soup, &sites.points, &psi)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.sites.display())))?;
    let cells = diagram.integrate();
    let seconds = start.elapsed().as_secs_f64();
    let pieces = diagram.pieces();

    let n = sites.points.len();
    let centroids: Vec<Option<[f64; 3]>> = (0..n).map(|i| cells.centroid(i)).collect();
    if let Some(files) = &outputs {
        write_cells(&files[0], &cells.mass, &centroids)?;
        write_pieces_ply(&files[1], &pieces)?;
    }
    let report = Report {
        n_sites: n,
        n_pieces: pieces.pieces.len(),
        total_mass: cells.mass.iter().sum(),
        masses: cells.mass.clone(),
        centroids,
        seconds,
    };
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        let empty = cells.mass.iter().filter(|&&m| m == 0.0).count();
        eprintln!(
            "{} sites on {} simplices: {} pieces, total mass {:.12e} (soup {:.12e}), {} empty cells, {} interfaces, {:.3} s",
            n,
            soup.len(),
            report.n_pieces,
            report.total_mass,
            soup.total_mass(),
            empty,
            cells.hessian.len(),
            seconds
        );
        if let (Some(dir), Some(_)) = (&args.out, &outputs) {
            eprintln!("wrote {}/cells.txt and {}/pieces.ply", dir.display(), dir.display());
        }
    }
    Ok(())
}

/// One weight per line (blank lines and `#` comments skipped), exactly one per site.
fn read_weights(path: &Path, expected: usize) -> Result<Vec<f64>, CliError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| CliError::Io { path: path.display().to_string(), source })?;
    let mut psi = Vec::with_capacity(expected);
    for (k, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let value: f64 =
            line.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                CliError::Input(format!("{}:{}: `{line}` is not a finite number", path.display(), k + 1))
            })?;
        psi.push(value);
    }
    if psi.len() != expected {
        return Err(CliError::Input(format!("{}: {} weights for {expected} sites", path.display(), psi.len())));
    }
    Ok(psi)
}

/// Creates `dir` if needed and returns the output paths, refusing to overwrite existing files without `force`.
pub(crate) fn prepare_out(dir: &Path, names: &[&str], force: bool) -> Result<Vec<PathBuf>, CliError> {
    std::fs::create_dir_all(dir).map_err(|source| CliError::Io { path: dir.display().to_string(), source })?;
    let paths: Vec<PathBuf> = names.iter().map(|n| dir.join(n)).collect();
    if !force {
        if let Some(p) = paths.iter().find(|p| p.exists()) {
            return Err(CliError::InvalidArgument(format!("{} exists (use --force to overwrite)", p.display())));
        }
    }
    Ok(paths)
}

fn write_cells(path: &Path, mass: &[f64], centroids: &[Option<[f64; 3]>]) -> Result<(), CliError> {
    let io = |source| CliError::Io { path: path.display().to_string(), source };
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    writeln!(w, "# mass cx cy cz (one line per site; an empty cell has no centroid: nan)").map_err(io)?;
    for (m, c) in mass.iter().zip(centroids) {
        let c = c.unwrap_or([f64::NAN; 3]);
        writeln!(w, "{m:.17e} {:.17e} {:.17e} {:.17e}", c[0], c[1], c[2]).map_err(io)?;
    }
    w.flush().map_err(io)
}

/// A colour per owner that neighbours are unlikely to share (a hash of the index onto bright RGB).
pub(crate) fn owner_colour(owner: u32) -> [u8; 3] {
    let h = owner.wrapping_mul(2_654_435_761);
    [64 + (h >> 24) as u8 % 192, 64 + (h >> 16) as u8 % 192, 64 + (h >> 8) as u8 % 192]
}

/// The pieces as an ASCII PLY of polygons with per-face colour and owner (MeshLab and ParaView read it).
pub(crate) fn write_pieces_ply(path: &Path, pieces: &Pieces) -> Result<(), CliError> {
    let io = |source| CliError::Io { path: path.display().to_string(), source };
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let faces: Vec<(u32, &Vec<[f64; 3]>)> =
        pieces.pieces.iter().flat_map(|p| p.faces.iter().map(move |f| (p.owner, f))).collect();
    let vertices: usize = faces.iter().map(|f| f.1.len()).sum();
    write!(
        w,
        "ply\nformat ascii 1.0\ncomment restricted Laguerre pieces, coloured by owner site\nelement vertex {vertices}\n\
         property double x\nproperty double y\nproperty double z\nelement face {}\nproperty list uchar int vertex_indices\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\nproperty int owner\nend_header\n",
        faces.len()
    )
    .map_err(io)?;
    for (_, f) in &faces {
        for p in f.iter() {
            writeln!(w, "{} {} {}", p[0], p[1], p[2]).map_err(io)?;
        }
    }
    let mut next = 0usize;
    for (owner, f) in &faces {
        write!(w, "{}", f.len()).map_err(io)?;
        for k in 0..f.len() {
            write!(w, " {}", next + k).map_err(io)?;
        }
        next += f.len();
        let c = owner_colour(*owner);
        writeln!(w, " {} {} {} {owner}", c[0], c[1], c[2]).map_err(io)?;
    }
    w.flush().map_err(io)
}
