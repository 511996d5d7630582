//! Timing and sign comparison of monge's predicates against `robust`, `geometry-predicates` and
//! CGAL (benches/cgal/predicates_bench), on the same input files. Run through
//! benches/compare_predicates.sh, which builds both sides; it can also run alone:
//!
//!   predicates_compare [--dir DIR] [--n N] [--reps R] [--cgal PATH] [--only PRED,PRED...]
//!
//! For every (predicate, input family) it writes DIR/<pred>-<family>.f64 (little-endian f64
//! tuples), has CGAL read it and write its signs, times CGAL's and the Rust implementations'
//! full passes over it in alternation, and prints one table: median ns per call over R full
//! passes of N tuples, ratios, the share left to monge's exact stage, the number of exact zeros,
//! and sign disagreements of monge with CGAL (after mapping CGAL's convention, see
//! `Pred::cgal_to_monge`), `robust` and `geometry-predicates`.
//! It prints figures only; nothing here asserts on time.

mod common;

use std::hint::black_box;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::Instant;

use common::{eval, filter_undecided, generate, write_f64s, Impl, Pred, Tuples};

struct Args {
    dir: PathBuf,
    n: usize,
    reps: usize,
    cgal: Option<PathBuf>,
    only: Option<Vec<String>>,
}

fn parse_args() -> Args {
    let mut a = Args {
        dir: std::env::temp_dir().join("monge-predicates-compare"),
        n: 100_000,
        reps: 15,
        cgal: None,
        only: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut val = |name: &str| {
            it.next()
                .unwrap_or_else(|| die(&format!("{name} needs a value")))
        };
        match arg.as_str() {
            "--dir" => a.dir = PathBuf::from(val("--dir")),
            "--n" => {
                a.n = val("--n")
                    .parse()
                    .unwrap_or_else(|_| die("--n: not a number"))
            }
            "--reps" => {
                a.reps = val("--reps")
                    .parse()
                    .unwrap_or_else(|_| die("--reps: not a number"))
            }
            "--cgal" => a.cgal = Some(PathBuf::from(val("--cgal"))),
            "--only" => a.only = Some(val("--only").split(',').map(str::to_string).collect()),
            // `cargo bench` appends this to the arguments of every bench target.
            "--bench" => {}
            other => die(&format!("unknown argument {other}")),
        }
    }
    if a.n == 0 || a.reps == 0 {
        die("--n and --reps must be positive");
    }
    a
}

fn die(msg: &str) -> ! {
    eprintln!("predicates_compare: {msg}");
    std::process::exit(2)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// CGAL's program in its serving mode: it has loaded the input and written its signs, and times
/// one full pass per request, so that its passes alternate with the Rust ones.
struct Cgal {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
    signs: Vec<i8>,
}

impl Cgal {
    fn start(bin: &Path, pred: Pred, input: &Path) -> Cgal {
        let signs_path = input.with_extension("cgal.i8");
        let mut child = Command::new(bin)
            .arg(pred.name())
            .arg(input)
            .arg("0")
            .arg(&signs_path)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| die(&format!("cannot run {}: {e}", bin.display())));
        let stdin = child.stdin.take().unwrap();
        let stdout = BufReader::new(child.stdout.take().unwrap());
        let mut cgal = Cgal {
            child,
            stdin,
            stdout,
            signs: Vec::new(),
        };
        if cgal.line() != "ready" {
            die(&format!("{} {} did not start", bin.display(), pred.name()));
        }
        cgal.signs = std::fs::read(&signs_path)
            .unwrap_or_else(|e| die(&format!("{}: {e}", signs_path.display())))
            .into_iter()
            .map(|b| b as i8)
            .collect();
        cgal
    }

    fn line(&mut self) -> String {
        let mut l = String::new();
        self.stdout
            .read_line(&mut l)
            .unwrap_or_else(|e| die(&format!("reading from CGAL: {e}")));
        l.trim().to_string()
    }

    /// ns per call of one timed pass.
    fn pass(&mut self) -> f64 {
        writeln!(self.stdin, "t")
            .and_then(|_| self.stdin.flush())
            .unwrap_or_else(|e| die(&format!("CGAL: {e}")));
        let l = self.line();
        l.parse()
            .unwrap_or_else(|_| die(&format!("unexpected CGAL output {l:?}")))
    }

    fn finish(self) {
        let Cgal {
            mut child, stdin, ..
        } = self;
        drop(stdin);
        let _ = child.wait();
    }
}

fn disagreements(a: &[i8], b: &[i8], factor: i8) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|&(&x, &y)| x != factor * y).count()
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown cpu".into());
    format!("{cpu}, load average {}", loadavg())
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

struct Row {
    pred: Pred,
    family: String,
    ns: [Option<f64>; 3],
    cgal_ns: Option<f64>,
    undecided: usize,
    zeros: usize,
    vs_cgal: Option<usize>,
    vs: [Option<usize>; 3],
}

fn fmt_ns(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.1}"))
}

fn fmt_ratio(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) => format!("{:.2}", a / b),
        _ => "-".into(),
    }
}

fn fmt_count(x: Option<usize>) -> String {
    x.map_or("-".into(), |v| v.to_string())
}

fn main() {
    let args = parse_args();
    std::fs::create_dir_all(&args.dir)
        .unwrap_or_else(|e| die(&format!("{}: {e}", args.dir.display())));
    println!("# {}", machine());
    println!(
        "# {} tuples per input, median of {} timed full passes (after one untimed pass); inputs in {}",
        args.n,
        args.reps,
        args.dir.display()
    );

    let mut rows = Vec::new();
    let selected = |p: Pred| match &args.only {
        None => true,
        Some(o) => o.iter().any(|n| n == p.name()),
    };
    for pred in Pred::ALL.into_iter().filter(|&p| selected(p)) {
        for &family in pred.families() {
            let fam = family.name(pred);
            let flat = generate(pred, family, args.n);
            let input = args.dir.join(format!(
                "{}-{}.f64",
                pred.name(),
                fam.replace(",w=0", "-w0")
            ));
            write_f64s(&input, &flat).unwrap_or_else(|e| die(&format!("{}: {e}", input.display())));
            eprintln!("{} / {fam} ...", pred.name());

            let mut cgal = args
                .cgal
                .as_deref()
                .map(|bin| Cgal::start(bin, pred, &input));
            let mut cgal_times = Vec::new();

            let tuples = Tuples::new(pred, &flat);
            let imps: Vec<Impl> = Impl::ALL.into_iter().filter(|i| i.has(pred)).collect();
            let mut signs: Vec<Vec<i8>> = imps.iter().map(|_| vec![0i8; args.n]).collect();
            let mut times: Vec<Vec<f64>> = imps.iter().map(|_| Vec::new()).collect();
            for (k, &imp) in imps.iter().enumerate() {
                eval(pred, imp, &tuples, 0, &mut signs[k]);
            }
            // Implementations (CGAL's process included) alternate within each repetition, so
            // that a change of machine load during the run affects them alike.
            for _ in 0..args.reps {
                if let Some(c) = cgal.as_mut() {
                    cgal_times.push(c.pass());
                }
                for (k, &imp) in imps.iter().enumerate() {
                    let start = Instant::now();
                    eval(pred, imp, black_box(&tuples), 0, &mut signs[k]);
                    black_box(&mut signs[k]);
                    times[k].push(start.elapsed().as_nanos() as f64 / args.n as f64);
                }
            }

            let mut row = Row {
                pred,
                family: fam.to_string(),
                ns: [None; 3],
                cgal_ns: cgal.as_ref().map(|_| median(cgal_times.clone())),
                undecided: filter_undecided(pred, &tuples),
                zeros: signs[0].iter().filter(|&&s| s == 0).count(),
                vs_cgal: cgal
                    .as_ref()
                    .map(|c| disagreements(&signs[0], &c.signs, pred.cgal_to_monge())),
                vs: [None; 3],
            };
            for (k, &imp) in imps.iter().enumerate() {
                let slot = Impl::ALL.iter().position(|&i| i == imp).unwrap();
                row.ns[slot] = Some(median(times[k].clone()));
                row.vs[slot] = Some(disagreements(&signs[0], &signs[k], 1));
            }
            if let Some(c) = cgal {
                c.finish();
            }
            rows.push(row);
        }
    }

    let header = [
        "predicate",
        "input",
        "monge",
        "robust",
        "geo-pred",
        "CGAL",
        "monge/robust",
        "monge/CGAL",
        "exact%",
        "zeros",
        "!=CGAL",
        "!=robust",
        "!=geo-pred",
    ];
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.pred.name().to_string(),
                r.family.clone(),
                fmt_ns(r.ns[0]),
                fmt_ns(r.ns[1]),
                fmt_ns(r.ns[2]),
                fmt_ns(r.cgal_ns),
                fmt_ratio(r.ns[0], r.ns[1]),
                fmt_ratio(r.ns[0], r.cgal_ns),
                format!("{:.1}", 100.0 * r.undecided as f64 / args.n as f64),
                r.zeros.to_string(),
                fmt_count(r.vs_cgal),
                fmt_count(r.vs[1]),
                fmt_count(r.vs[2]),
            ]
        })
        .collect();
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            table
                .iter()
                .map(|r| r[c].len())
                .chain([header[c].len()])
                .max()
                .unwrap()
        })
        .collect();
    let line = |cells: Vec<String>| {
        let s: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(c, v)| {
                if c < 2 {
                    format!("{v:<w$}", w = widths[c])
                } else {
                    format!("{v:>w$}", w = widths[c])
                }
            })
            .collect();
        println!("{}", s.join("  ").trim_end());
    };
    println!("# ns per call (medians); ratios < 1 mean monge is faster; exact%: share of tuples monge's filter");
    println!(
        "# leaves to its exact stage; zeros: exact zero signs; '!=': sign disagreements with monge"
    );
    line(header.iter().map(|s| s.to_string()).collect());
    for r in table {
        line(r);
    }
    let total: usize = rows.iter().filter_map(|r| r.vs_cgal).sum();
    match args.cgal {
        Some(_) => println!("# sign disagreements monge vs CGAL, all inputs: {total}"),
        None => println!("# CGAL not run (no --cgal)"),
    }
    println!("# load average at the end: {}", loadavg());
}
