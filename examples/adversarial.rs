//! The adversarial sweep of issue 11 (the generator and the checks of `tests/suite/sweep.rs`)
//! for any number of queries: random shapes of every topology in 2D to 5D at scales from 1e-150
//! to 1e150, queried at and next to vertices, facets and ridges, on facet extensions, far away
//! and around, for the family and every classic construction, in f64 and f32. It prints a
//! progress line while it runs, then the counts per construction and class of point, and the
//! first failures (with the case to rerun).
//!
//! ```sh
//! cargo run --release --example adversarial                   # 10^7 queries, all cores
//! cargo run --release --example adversarial -- --queries 100000 --threads 1
//! cargo run --release --example adversarial -- --kinds 8,15   # only these constructions
//! cargo run --release --example adversarial -- --kinds 8 --case 1234   # rerun one case
//! ```
//!
//! Kinds are numbered as `Kind::ALL` lists them (`--list` prints them). The exit status is 1
//! if any query failed.

#[path = "../tests/suite/common.rs"]
mod common;
#[path = "../tests/suite/sweep.rs"]
mod sweep;

use std::io::Write;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;
use sweep::{Kind, Plan};

fn main() {
    let mut plan = Plan::new(&Kind::ALL, 10_000_000);
    plan.threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || {
            args.next()
                .unwrap_or_else(|| usage(&format!("{arg} needs a value")))
        };
        match arg.as_str() {
            "--queries" => plan.queries = parse(&value()),
            "--threads" => plan.threads = parse::<usize>(&value()).max(1),
            "--seed" => plan.seed = parse(&value()),
            "--case" => plan.only_case = Some(parse(&value())),
            "--kinds" => {
                plan.kinds = value()
                    .split(',')
                    .map(|k| {
                        let i: usize = parse(k);
                        *Kind::ALL
                            .get(i)
                            .unwrap_or_else(|| usage(&format!("no kind {i}")))
                    })
                    .collect()
            }
            "--list" => {
                for (i, k) in Kind::ALL.iter().enumerate() {
                    println!("{i:2}  {k}");
                }
                return;
            }
            _ => usage(&format!("unknown argument {arg}")),
        }
    }
    let start = Instant::now();
    let last = AtomicU64::new(0);
    let total = plan.queries;
    let progress = |done: u64| {
        // About one line per second (the threads report after each case).
        let seconds = start.elapsed().as_secs();
        if last.swap(seconds, Ordering::Relaxed) != seconds {
            eprint!(
                "\r{done} / {total} queries ({:.0}%), {seconds} s",
                100.0 * done as f64 / total as f64
            );
            let _ = std::io::stderr().flush();
        }
    };
    let report = sweep::run(&plan, &progress);
    eprintln!("\r{:70}", "");
    println!(
        "{} queries in {:.1} s ({} threads, seed {:#x})\n",
        report.queries,
        start.elapsed().as_secs_f64(),
        plan.threads,
        plan.seed
    );
    print!("{}", report.table());
    if report.failed() > 0 {
        println!("\nfirst failures:\n{}", report.failure_lines());
        std::process::exit(1);
    }
}

fn parse<T: std::str::FromStr>(s: &str) -> T {
    s.parse()
        .unwrap_or_else(|_| usage(&format!("cannot read {s:?}")))
}

fn usage(msg: &str) -> ! {
    eprintln!(
        "{msg}\nusage: adversarial [--queries N] [--threads N] [--seed N] [--kinds i,j,...] [--case N] [--list]"
    );
    std::process::exit(2)
}
