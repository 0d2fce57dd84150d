//! `cargo xtask fuzz [--seconds N] [--seed S]`: a bounded, deterministic
//! mutation fuzzer for the two decoders that read untrusted files, the CSV
//! reader of demonstrations and the model decoders (MessagePack, JSON).
//!
//! A seeded generator (xorshift64*) picks a corpus entry (good files, files
//! with every documented defect, a learned model), mutates it (byte flips,
//! inserted tokens such as `NaN`, `\r\n` or a MessagePack length prefix of
//! 2^32 - 1, deletions, duplications, truncations, splices) or makes random
//! bytes, and feeds it to the decoder under `std::panic::catch_unwind`. A
//! panic fails the task and writes the input to
//! `target/fuzz-crashes/`. Accepted inputs are checked too: a trajectory
//! must be finite and strictly increasing in time, a model must reproduce
//! without panicking, and a few accepted CSV files are learned from. The
//! same seed gives the same sequence of inputs; only how far it gets
//! depends on the time budget.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, bail};
use cyclic_dmp::signal::{CsvOptions, Trajectory};
use cyclic_dmp::{Learner, LearnerConfig, Model, ReproductionSpec, Scheme};

const HELP: &str = "\
Fuzz the CSV reader and the model decoders for a bounded time.

Usage: cargo xtask fuzz [--seconds N] [--seed S]

Options:
  --seconds N   time budget in seconds (default 30)
  --seed S      generator seed (default 1); the same seed gives the same inputs

A panic fails the task; the input is written to target/fuzz-crashes/.
";

/// Share of the time budget spent learning from accepted CSV inputs.
const LEARN_SHARE: f64 = 0.2;

/// Strings that break parsers, inserted whole by the mutator.
const TOKENS: &[&[u8]] = &[
    b",",
    b"\n",
    b"\r\n",
    b"\r",
    b"\"",
    b"\xef\xbb\xbf",
    b"t",
    b"t,",
    b"NaN",
    b"inf",
    b"-inf",
    b"1e999",
    b"-0",
    b"0.01",
    b"1e-320",
    b"99999999999999999999",
    b" ",
    b"\0",
    b"\xff",
    b"{",
    b"}",
    b"[",
    b"]",
    b"null",
    b"\"format_version\": 1",
    b"\"dofs\": []",
    // MessagePack: array32, map32, str32, bin32 with a 2^32 - 1 length.
    b"\xdd\xff\xff\xff\xff",
    b"\xdf\xff\xff\xff\xff",
    b"\xdb\xff\xff\xff\xff",
    b"\xc6\xff\xff\xff\xff",
    // MessagePack float64 NaN, +inf, 1e300; uint64 max; negative fixint.
    b"\xcb\x7f\xf8\x00\x00\x00\x00\x00\x00",
    b"\xcb\x7f\xf0\x00\x00\x00\x00\x00\x00",
    b"\xcb\x7e\x37\xe4\x3c\x88\x00\x75\x9c",
    b"\xcf\xff\xff\xff\xff\xff\xff\xff\xff",
    b"\xff",
];

/// Which decoder an input goes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Target {
    Csv,
    Msgpack,
    Json,
}

impl Target {
    const ALL: [Self; 3] = [Self::Csv, Self::Msgpack, Self::Json];

    fn name(self) -> &'static str {
        match self {
            Self::Csv => "csv",
            Self::Msgpack => "msgpack",
            Self::Json => "json",
        }
    }
}

/// xorshift64*: small, fast, and the same on every machine.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        // splitmix64 of the seed, so that seeds 0 and 1 both start well.
        let mut z = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        Self((z ^ (z >> 31)) | 1)
    }

    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn byte(&mut self) -> u8 {
        (self.next() >> 56) as u8
    }
}

/// Counts of one target.
#[derive(Debug, Default, Clone, Copy)]
struct Tally {
    inputs: u64,
    accepted: u64,
}

pub(crate) fn run(root: &Path, args: &[String]) -> Result<()> {
    let Some((seconds, seed)) = parse_args(args)? else {
        print!("{HELP}");
        return Ok(());
    };
    let corpus = Corpus::build(root)?;
    let crashes = root.join("target/fuzz-crashes");
    let panic_message: Arc<Mutex<Option<String>>> = Arc::default();
    let hook_message = Arc::clone(&panic_message);
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if let Ok(mut m) = hook_message.lock() {
            *m = Some(info.to_string());
        }
    }));
    let outcome = fuzz(&corpus, seconds, seed, &panic_message);
    std::panic::set_hook(default_hook);
    let mut report = outcome?;
    println!("{}", report.summary(seconds));
    match report.crash.take() {
        None => Ok(()),
        Some((target, input, message)) => {
            std::fs::create_dir_all(&crashes)
                .with_context(|| format!("creating {}", crashes.display()))?;
            let path = crashes.join(format!("{}-{:016x}.bin", target.name(), fnv(&input)));
            std::fs::write(&path, &input).with_context(|| format!("writing {}", path.display()))?;
            bail!(
                "the {} decoder failed on input #{} (seed {seed}): {message}; input written to {}",
                target.name(),
                report.total(),
                path.display()
            )
        }
    }
}

fn parse_args(args: &[String]) -> Result<Option<(f64, u64)>> {
    let (mut seconds, mut seed) = (30.0, 1);
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--seconds" => {
                let v = it.next().context("--seconds needs a value")?;
                seconds = v
                    .parse()
                    .ok()
                    .filter(|s: &f64| s.is_finite() && *s > 0.0)
                    .with_context(|| format!("--seconds {v}: expected a positive number"))?;
            }
            "--seed" => {
                let v = it.next().context("--seed needs a value")?;
                seed = v
                    .parse()
                    .with_context(|| format!("--seed {v}: expected an unsigned integer"))?;
            }
            "--help" | "-h" => return Ok(None),
            other => bail!("unknown option `{other}`\n\n{HELP}"),
        }
    }
    Ok(Some((seconds, seed)))
}

/// Seed inputs of every target.
struct Corpus {
    csv: Vec<Vec<u8>>,
    msgpack: Vec<Vec<u8>>,
    json: Vec<Vec<u8>>,
}

impl Corpus {
    fn build(root: &Path) -> Result<Self> {
        let mut csv: Vec<Vec<u8>> = [
            "t,x,y\n0,1,2\n0.01,1.5,2.5\n0.02,2,3\n0.03,2.5,3.5\n",
            "\u{feff}t,x\r\n0,1\r\n0.01,2\r\n0.02,1\r\n0.03,2\r\n",
            "t,x\n0,1\n0.02,1\n0.01,1\n0.03,1\n",
            "t,x,x\n0,1,1\n",
            "t,x\n0,NaN\n0.01,inf\n",
            "t,x\n0,1\n0.01,1,2\n",
            "t,x\n",
            "",
        ]
        .iter()
        .map(|s| s.as_bytes().to_vec())
        .collect();
        // The head of a real demonstration: long enough to learn from.
        let demo = root.join("fixtures/painting/demo_01.csv");
        let text = std::fs::read_to_string(&demo)
            .with_context(|| format!("reading {}", demo.display()))?;
        let head: String = text.lines().take(900).flat_map(|l| [l, "\n"]).collect();
        csv.push(head.into_bytes());
        // A model learned from a synthetic cosine (quick even unoptimised).
        let t: Vec<f64> = (0..1000).map(|j| f64::from(j) * 0.01).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| 0.5 + 0.1 * (std::f64::consts::TAU * t / 2.0).cos())
            .collect();
        let y: Vec<f64> = t.iter().map(|t| 0.2 + 0.01 * t).collect();
        let tr = Trajectory::from_slices("seed", &t, &[("x", &x), ("y", &y)])?;
        let cfg = LearnerConfig::default();
        let model = Learner::new(cfg)?.fit(&[tr])?;
        let msgpack = vec![model.to_msgpack()?];
        let json = vec![model.to_json()?.into_bytes()];
        Ok(Self { csv, msgpack, json })
    }

    fn of(&self, target: Target) -> &[Vec<u8>] {
        match target {
            Target::Csv => &self.csv,
            Target::Msgpack => &self.msgpack,
            Target::Json => &self.json,
        }
    }
}

/// What a run did.
struct Report {
    tallies: [Tally; 3],
    learned: u64,
    elapsed: Duration,
    crash: Option<(Target, Vec<u8>, String)>,
}

impl Report {
    fn total(&self) -> u64 {
        self.tallies.iter().map(|t| t.inputs).sum()
    }

    fn summary(&self, budget: f64) -> String {
        let secs = self.elapsed.as_secs_f64();
        let parts: Vec<String> = Target::ALL
            .iter()
            .zip(&self.tallies)
            .map(|(t, n)| {
                format!(
                    "{} {} inputs ({:.0}/s, {} accepted)",
                    t.name(),
                    n.inputs,
                    n.inputs as f64 / secs,
                    n.accepted
                )
            })
            .collect();
        format!(
            "fuzz: {secs:.1} s of {budget} s: {}; {} accepted CSV files learned from; {}",
            parts.join(", "),
            self.learned,
            if self.crash.is_some() {
                "1 failure"
            } else {
                "no failures"
            }
        )
    }
}

fn fuzz(
    corpus: &Corpus,
    seconds: f64,
    seed: u64,
    panic_message: &Mutex<Option<String>>,
) -> Result<Report> {
    let mut rng = Rng::new(seed);
    let start = Instant::now();
    let budget = Duration::from_secs_f64(seconds);
    let mut report = Report {
        tallies: [Tally::default(); 3],
        learned: 0,
        elapsed: Duration::ZERO,
        crash: None,
    };
    let mut learning = Duration::ZERO;
    let spec = ReproductionSpec {
        duration: Some(0.5),
        dt: Some(0.01),
        ..Default::default()
    };
    let learner = Learner::new(LearnerConfig::default())?;
    let mut k: u64 = 0;
    while start.elapsed() < budget {
        let target = Target::ALL[(k % 3) as usize];
        k += 1;
        let input = make_input(&mut rng, corpus.of(target), corpus);
        // Learning is slow; it gets at most its share of the time so far.
        let may_learn = learning.as_secs_f64() < LEARN_SHARE * start.elapsed().as_secs_f64();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            check(target, &input, &spec, may_learn.then_some(&learner))
        }));
        let tally = &mut report.tallies[target as usize];
        tally.inputs += 1;
        match outcome {
            Ok(Checked::Rejected) => {}
            Ok(Checked::Accepted) => tally.accepted += 1,
            Ok(Checked::Learned(spent)) => {
                tally.accepted += 1;
                report.learned += 1;
                learning += spent;
            }
            Ok(Checked::Broken(what)) => {
                report.crash = Some((target, input, what));
                break;
            }
            Err(_) => {
                let message = panic_message
                    .lock()
                    .ok()
                    .and_then(|mut m| m.take())
                    .unwrap_or_else(|| "(no message)".into());
                report.crash = Some((target, input, message));
                break;
            }
        }
    }
    report.elapsed = start.elapsed();
    Ok(report)
}

/// What one input did.
enum Checked {
    Rejected,
    Accepted,
    /// Accepted, and learned from in this long.
    Learned(Duration),
    /// Accepted, but the result breaks an invariant.
    Broken(String),
}

fn check(
    target: Target,
    input: &[u8],
    spec: &ReproductionSpec,
    learner: Option<&Learner>,
) -> Checked {
    match target {
        Target::Csv => {
            let Ok(tr) = Trajectory::from_csv_reader(input, "fuzz.csv", &CsvOptions::default())
            else {
                return Checked::Rejected;
            };
            if let Some(broken) = broken_trajectory(&tr) {
                return Checked::Broken(broken);
            }
            match learner {
                Some(l) if tr.len() >= 200 => {
                    let started = Instant::now();
                    if let Ok(m) = l.fit(std::slice::from_ref(&tr)) {
                        let _ = m.reproduce(spec);
                    }
                    Checked::Learned(started.elapsed())
                }
                _ => Checked::Accepted,
            }
        }
        Target::Msgpack | Target::Json => {
            let model = if target == Target::Msgpack {
                Model::from_msgpack(input, "fuzz.msgpack")
            } else {
                match std::str::from_utf8(input) {
                    Ok(text) => Model::from_json(text, "fuzz.json"),
                    Err(_) => return Checked::Rejected,
                }
            };
            let Ok(model) = model else {
                return Checked::Rejected;
            };
            for scheme in [Scheme::Damped, Scheme::Switching] {
                let spec = ReproductionSpec {
                    scheme,
                    ..spec.clone()
                };
                let _ = model.reproduce(&spec);
            }
            Checked::Accepted
        }
    }
}

/// Why an accepted trajectory is not what the type promises, if it is not.
fn broken_trajectory(tr: &Trajectory) -> Option<String> {
    if tr.t().iter().any(|t| !t.is_finite()) || tr.t().windows(2).any(|w| w[1] <= w[0]) {
        return Some("accepted a trajectory whose time is not finite and increasing".into());
    }
    let columns_ok = (0..tr.n_coordinates()).all(|i| {
        tr.column(i)
            .is_some_and(|c| c.len() == tr.len() && c.iter().all(|v| v.is_finite()))
    });
    (!columns_ok).then(|| "accepted a non-finite or ragged trajectory".into())
}

/// A corpus entry mutated one to eight times, or (one time in sixteen)
/// random bytes.
fn make_input(rng: &mut Rng, seeds: &[Vec<u8>], corpus: &Corpus) -> Vec<u8> {
    if rng.below(16) == 0 {
        let n = rng.below(512);
        return (0..n).map(|_| rng.byte()).collect();
    }
    let mut data = seeds[rng.below(seeds.len())].clone();
    for _ in 0..=rng.below(8) {
        mutate(rng, &mut data, corpus);
    }
    data
}

fn mutate(rng: &mut Rng, data: &mut Vec<u8>, corpus: &Corpus) {
    let len = data.len();
    let at = if len == 0 { 0 } else { rng.below(len + 1) };
    match rng.below(8) {
        0 if len > 0 => {
            let i = rng.below(len);
            data[i] ^= 1 << rng.below(8);
        }
        1 if len > 0 => {
            let i = rng.below(len);
            data[i] = rng.byte();
        }
        2 | 3 => {
            let token = TOKENS[rng.below(TOKENS.len())];
            data.splice(at..at, token.iter().copied());
        }
        4 if len > 0 => {
            let end = (at + 1 + rng.below(64)).min(len);
            data.drain(at.min(len - 1)..end);
        }
        5 if len > 0 => {
            let from = rng.below(len);
            let end = (from + 1 + rng.below(128)).min(len);
            let piece = data[from..end].to_vec();
            data.splice(at..at, piece);
        }
        6 => data.truncate(at),
        _ => {
            // Splice in a piece of another target's corpus.
            let pool = match rng.below(3) {
                0 => &corpus.csv,
                1 => &corpus.msgpack,
                _ => &corpus.json,
            };
            let other = &pool[rng.below(pool.len())];
            if !other.is_empty() {
                let from = rng.below(other.len());
                let end = (from + 1 + rng.below(256)).min(other.len());
                data.splice(at..at, other[from..end].iter().copied());
            }
        }
    }
}

/// FNV-1a, to name crash files by their content.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}
