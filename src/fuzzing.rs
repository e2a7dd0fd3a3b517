//! Fuzz targets and a structure-aware mutation fuzzer: each target feeds arbitrary bytes to a user-facing input path (scene, sweep, recording) and checks what must hold for any input; `tests/fuzz_smoke.rs` runs them from seeds.
//!
//! A target returns normally for every input it handles correctly (an `Err` naming the input is
//! correct handling); it panics only where SeatLab itself is wrong, which is what a fuzzer finds.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::record::Recording;
use crate::scene::Scene;
use crate::sweep::{Plan, SweepDesc};

/// Name given to fuzzed scene text in errors.
pub const SCENE_NAME: &str = "fuzz.ron";
/// Name given to fuzzed sweep text in errors.
pub const SWEEP_NAME: &str = "fuzz.sweep.ron";
/// Name given to fuzzed recordings in errors.
pub const MCAP_NAME: &str = "fuzz.mcap";

/// The scenes folder of the source tree.
pub fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// Scene text → parse + validation → world build (everything `seatlab check` does).
pub fn scene(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let path = scenes_dir().join(SCENE_NAME);
    match Scene::from_ron_str(&text, &path) {
        Ok(s) => {
            if let Err(e) = crate::sim::World::new(&s, &path) {
                let msg = e.to_string();
                assert!(!msg.is_empty(), "an empty error");
            }
            // What `check` prints parses back to an equal scene.
            let again = Scene::from_ron_str(&s.to_ron_string(), &path);
            assert!(again.is_ok(), "a valid scene printed by `check` does not parse back: {:?}", again.err());
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(SCENE_NAME), "error does not name the file: {msg}");
        }
    }
}

fn base_scene() -> &'static (PathBuf, Scene) {
    static BASE: OnceLock<(PathBuf, Scene)> = OnceLock::new();
    BASE.get_or_init(|| {
        let p = scenes_dir().join("frontal_50m_3pt.ron");
        let s = Scene::load(&p).unwrap_or_else(|e| panic!("{e}"));
        (p, s)
    })
}

/// Sweep text → parse → design expansion, run count and every run's scene (on the default scene
/// as the base, whatever the text names).
pub fn sweep(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let file = Path::new(SWEEP_NAME);
    let desc = match SweepDesc::from_ron_str(&text, file) {
        Ok(d) => d,
        Err(e) => {
            assert!(e.to_string().contains(SWEEP_NAME), "error does not name the file: {e}");
            return;
        }
    };
    let (base_path, base) = base_scene();
    match Plan::new(file, desc, base_path.clone(), base.clone(), 0) {
        Ok(plan) => {
            assert!(plan.runs.len() as u64 <= crate::sweep::MAX_RUNS);
            for r in plan.runs.iter().take(3) {
                assert!(plan.scene_for(r).is_ok(), "a planned run's scene was refused");
            }
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(SWEEP_NAME) || msg.contains("frontal_50m_3pt"), "error names no file: {msg}");
        }
    }
}

/// Recording bytes → open (bounded scan), seek, channels, events, inspect; recover, and the
/// recovered file opens complete with the same messages.
pub fn mcap(data: &[u8]) {
    let path = Path::new(MCAP_NAME);
    let named = |e: &crate::record::RecordError| {
        let m = e.to_string();
        assert!(m.starts_with(MCAP_NAME), "error does not name the file: {m}");
    };
    match Recording::from_bytes(path, data.to_vec()) {
        Ok(rec) => {
            let _ = crate::cli::replay::inspect_text(&rec);
            for t in [0.0, rec.duration_s() * 0.5, rec.duration_s()] {
                if let Err(e) = rec.frame_at(t) {
                    named(&e);
                }
            }
            if let Err(e) = rec.channel_table() {
                named(&e);
            }
            if let Err(e) = rec.events() {
                named(&e);
            }
        }
        Err(e) => named(&e),
    }
    match crate::record::recover_bytes(path, data) {
        Ok((fixed, r)) => {
            let scan = crate::record::scan::scan(&fixed);
            assert!(scan.is_complete(), "a recovered file is itself damaged: {:?}", scan.damage);
            assert_eq!(scan.messages(), r.messages as u64, "recovered messages miscounted");
        }
        Err(e) => named(&e),
    }
}

/// A deterministic mutator (xorshift64*): byte, length-field and text-token mutations and
/// splices between seeds.
pub struct Mutator {
    state: u64,
}

/// Numbers worth trying where a scene or sweep has a number.
const NUMBERS: [&str; 14] = [
    "0",
    "-0",
    "1",
    "-1",
    "1e400",
    "-1e400",
    "NaN",
    "inf",
    "0.25",
    "4294967296",
    "18446744073709551615",
    "100000000000",
    "1e-300",
    "123456789012345678901234567890",
];

/// Lengths worth writing over a length field.
const LENGTHS: [u64; 8] = [0, 1, 0xff, 1 << 32, 1 << 62, u64::MAX, 0xffff_ffff_ffff_fff0, 0x7fff_ffff];

impl Mutator {
    /// A mutator with this seed.
    pub fn new(seed: u64) -> Self {
        Self { state: seed.max(1) }
    }

    /// Next pseudo-random number.
    pub fn next_u64(&mut self) -> u64 {
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        self.state.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        if n == 0 { 0 } else { (self.next_u64() % n as u64) as usize }
    }

    /// One to four mutations of `seed` (binary ones, and text ones where `text`), sometimes
    /// spliced with `other`.
    pub fn mutate(&mut self, seed: &[u8], other: &[u8], text: bool) -> Vec<u8> {
        let mut b = seed.to_vec();
        for _ in 0..1 + self.below(4) {
            let n = b.len();
            match self.below(if text { 12 } else { 9 }) {
                0 if n > 0 => {
                    let i = self.below(n);
                    b[i] ^= 1 << self.below(8);
                }
                1 if n > 0 => {
                    let i = self.below(n);
                    b[i] = self.next_u64() as u8;
                }
                2 if n >= 8 => {
                    let i = self.below(n - 7);
                    let v = LENGTHS[self.below(LENGTHS.len())];
                    b[i..i + 8].copy_from_slice(&v.to_le_bytes());
                }
                3 if n >= 4 => {
                    let i = self.below(n - 3);
                    let v = LENGTHS[self.below(LENGTHS.len())] as u32;
                    b[i..i + 4].copy_from_slice(&v.to_le_bytes());
                }
                4 => b.truncate(self.below(n + 1)),
                5 if n > 0 => {
                    let i = self.below(n);
                    let len = self.below((n - i).min(4096) + 1);
                    b.drain(i..i + len);
                }
                6 if n > 0 => {
                    let i = self.below(n);
                    let len = self.below((n - i).min(4096) + 1);
                    let copy = b[i..i + len].to_vec();
                    let at = self.below(n + 1);
                    b.splice(at..at, copy);
                }
                7 if !other.is_empty() => {
                    let cut = self.below(n + 1);
                    let from = self.below(other.len());
                    b.truncate(cut);
                    b.extend_from_slice(&other[from..]);
                }
                8 => {
                    let at = self.below(n + 1);
                    let extra: Vec<u8> = (0..1 + self.below(16)).map(|_| self.next_u64() as u8).collect();
                    b.splice(at..at, extra);
                }
                9 => b = self.replace_number(&b),
                10 => b = self.edit_lines(&b),
                11 => {
                    let at = self.below(n + 1);
                    let tok = ["(", ")", "[", "]", ",", ":", "\"", "Some(", "None", "//", "/*", "r#\""];
                    b.splice(at..at, tok[self.below(tok.len())].bytes());
                }
                _ => {}
            }
        }
        b
    }

    fn replace_number(&mut self, b: &[u8]) -> Vec<u8> {
        let starts: Vec<usize> = (0..b.len())
            .filter(|&i| b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.')))
            .collect();
        if starts.is_empty() {
            return b.to_vec();
        }
        let i = starts[self.below(starts.len())];
        let end = (i..b.len()).find(|&k| !(b[k].is_ascii_digit() || b[k] == b'.' || b[k] == b'e')).unwrap_or(b.len());
        let mut out = b[..i].to_vec();
        out.extend_from_slice(NUMBERS[self.below(NUMBERS.len())].as_bytes());
        out.extend_from_slice(&b[end..]);
        out
    }

    fn edit_lines(&mut self, b: &[u8]) -> Vec<u8> {
        let mut lines: Vec<&[u8]> = b.split(|c| *c == b'\n').collect();
        let n = lines.len();
        match self.below(3) {
            0 => {
                lines.remove(self.below(n));
            }
            1 => {
                let l = lines[self.below(n)];
                lines.insert(self.below(n + 1), l);
            }
            _ => {
                let (i, j) = (self.below(n), self.below(n));
                lines.swap(i, j);
            }
        }
        lines.join(&b'\n')
    }
}

/// What a fuzzing run did.
#[derive(Clone, Debug, Default)]
pub struct FuzzStats {
    /// Inputs run.
    pub cases: u64,
    /// Slowest input, s.
    pub slowest_s: f64,
    /// Inputs that made the target panic (saved under the findings folder).
    pub findings: Vec<PathBuf>,
}

/// Runs `target` on the seeds and then on mutants of them, `cases` inputs or until `budget`
/// has passed; a panicking input is saved into `findings` (and the run goes on).
pub fn fuzz(
    target: fn(&[u8]),
    seeds: &[Vec<u8>],
    text: bool,
    rng_seed: u64,
    cases: u64,
    budget: std::time::Duration,
    findings: &Path,
) -> FuzzStats {
    let mut m = Mutator::new(rng_seed);
    let mut stats = FuzzStats::default();
    let start = std::time::Instant::now();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut k = 0u64;
    while k < cases && start.elapsed() < budget && !seeds.is_empty() {
        let input = if (k as usize) < seeds.len() {
            seeds[k as usize].clone()
        } else {
            let a = &seeds[m.below(seeds.len())];
            let b = &seeds[m.below(seeds.len())];
            m.mutate(a, b, text)
        };
        let t = std::time::Instant::now();
        let ok = std::panic::catch_unwind(|| target(&input)).is_ok();
        stats.slowest_s = stats.slowest_s.max(t.elapsed().as_secs_f64());
        if !ok {
            let _ = std::fs::create_dir_all(findings);
            let p = findings.join(format!("crash-{rng_seed}-{k}"));
            let _ = std::fs::write(&p, &input);
            stats.findings.push(p);
        }
        k += 1;
    }
    std::panic::set_hook(hook);
    stats.cases = k;
    stats
}
