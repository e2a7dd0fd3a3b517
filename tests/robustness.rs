//! What a user (or a fuzzer) feeds SeatLab never crashes it or costs them data: damaged recordings, oversized sweeps, coarse steps, bad output paths, exit codes.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use common::root;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_seatlab"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seatlab-robust-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("{e}"));
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn default_text() -> String {
    std::fs::read_to_string(root().join("scenes/frontal_50m_3pt.ron")).unwrap_or_else(|e| panic!("{e}"))
}

/// A real recording of the default scene (recorded once).
fn recording() -> &'static PathBuf {
    static REC: OnceLock<PathBuf> = OnceLock::new();
    REC.get_or_init(|| {
        let d = tmp("recording");
        let mcap = d.join("run.mcap");
        let o = bin()
            .args(["run", "--quiet", "--out"])
            .arg(d.join("out"))
            .arg("--record")
            .arg(&mcap)
            .arg(root().join("scenes/frontal_50m_3pt.ron"))
            .output()
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(o.status.success(), "{}", stderr(&o));
        mcap
    })
}

fn record(op: u8, body: &[u8]) -> Vec<u8> {
    let mut v = vec![op];
    v.extend_from_slice(&(body.len() as u64).to_le_bytes());
    v.extend_from_slice(body);
    v
}

fn string(s: &[u8]) -> Vec<u8> {
    let mut v = (s.len() as u32).to_le_bytes().to_vec();
    v.extend_from_slice(s);
    v
}

/// The 123-byte reproducer: a chunk whose inner Schema record claims `len` bytes.
fn huge_inner_record(len: u64) -> Vec<u8> {
    let mut inner = vec![3u8];
    inner.extend_from_slice(&len.to_le_bytes());
    inner.extend_from_slice(&[0; 16]);
    let mut compressed = Vec::new();
    {
        let mut enc = lz4::EncoderBuilder::new().build(&mut compressed).unwrap_or_else(|e| panic!("{e}"));
        std::io::Write::write_all(&mut enc, &inner).unwrap_or_else(|e| panic!("{e}"));
        let (_, r) = enc.finish();
        r.unwrap_or_else(|e| panic!("{e}"));
    }
    let mut chunk = Vec::new();
    for v in [0u64, 0, inner.len() as u64] {
        chunk.extend_from_slice(&v.to_le_bytes());
    }
    chunk.extend_from_slice(&0u32.to_le_bytes());
    chunk.extend(string(b"lz4"));
    chunk.extend_from_slice(&(compressed.len() as u64).to_le_bytes());
    chunk.extend(compressed);
    let mut header = string(b"");
    header.extend(string(b"min"));
    let mut f = mcap::MAGIC.to_vec();
    f.extend(record(1, &header));
    f.extend(record(6, &chunk));
    f
}

#[test]
fn a_record_claiming_exabytes_is_an_error_naming_file_and_offset() {
    let d = tmp("huge");
    for len in [1u64 << 62, 0xffff_ffff_ffff_fff0] {
        let f = d.join("min.mcap");
        std::fs::write(&f, huge_inner_record(len)).unwrap_or_else(|e| panic!("{e}"));
        let mut commands = vec![
            vec!["recover".into(), f.clone(), "-o".into(), d.join("fixed.mcap")],
            vec!["inspect".into(), f.clone()],
        ];
        if cfg!(feature = "gui") {
            commands.push(vec!["replay".into(), f.clone(), "--at".into(), "1ms".into(), "-o".into(), d.join("x.png")]);
        }
        for args in commands {
            let o = bin().args(&args).output().unwrap_or_else(|e| panic!("{e}"));
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
            assert!(e.contains("min.mcap") && e.contains("at byte 28"), "{args:?}: {e}");
            assert!(!e.contains("panicked") && !e.contains("memory allocation"), "{e}");
        }
        assert!(!d.join("fixed.mcap").exists(), "nothing recovered, nothing written");
    }
}

/// Byte ranges of the chunk records of a recording (opcode 0x06), in file order.
fn chunk_ranges(bytes: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut pos = 8;
    while pos + 9 <= bytes.len() {
        let op = bytes[pos];
        let mut len = [0u8; 8];
        len.copy_from_slice(&bytes[pos + 1..pos + 9]);
        let end = pos + 9 + u64::from_le_bytes(len) as usize;
        if op == 6 {
            out.push(pos..end);
        }
        if op == 0x0f {
            break;
        }
        pos = end;
    }
    out
}

#[test]
fn recover_skips_a_damaged_chunk_and_keeps_every_intact_one_after_it() {
    let bytes = std::fs::read(recording()).unwrap_or_else(|e| panic!("{e}"));
    let whole =
        seatlab::record::Recording::from_bytes(Path::new("run.mcap"), bytes.clone()).unwrap_or_else(|e| panic!("{e}"));
    assert!(whole.recovery().is_none());
    let total: u64 = whole.topics().iter().map(|t| t.messages).sum();
    let chunks = chunk_ranges(&bytes);
    assert!(chunks.len() >= 4, "{} chunks", chunks.len());
    // Damage the payload of a chunk in the middle (past its header), then cut the file inside the
    // last chunk: both are lost, everything else is kept.
    let mut bad = bytes.clone();
    let c = chunks[chunks.len() / 2].clone();
    bad[c.start + 100 + (c.end - c.start) / 2] ^= 0xff;
    let last = chunks[chunks.len() - 1].clone();
    bad.truncate(last.start + (last.end - last.start) / 2);
    let (fixed, r) = seatlab::record::recover_bytes(Path::new("bad.mcap"), &bad).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.chunks, chunks.len() - 2, "{r}");
    assert_eq!(r.chunks_lost, 2, "{r}");
    assert!(!r.clean_end);
    let fixed =
        seatlab::record::Recording::from_bytes(Path::new("fixed.mcap"), fixed).unwrap_or_else(|e| panic!("{e}"));
    assert!(fixed.recovery().is_none(), "the recovered file is complete");
    let kept: u64 = fixed.topics().iter().map(|t| t.messages).sum();
    assert_eq!(kept, r.messages as u64);
    assert!(kept < total && kept > total / 2, "kept {kept} of {total}");
    assert!(fixed.scene_ron().is_some(), "the scene attachment (written first) survives");
    // The messages after the damaged chunk are there: the last recorded pose is late in the run.
    assert!(fixed.duration_s() > 0.5 * whole.duration_s(), "{} s", fixed.duration_s());
    // Opening the damaged file directly reads the same intact chunks.
    let direct = seatlab::record::Recording::from_bytes(Path::new("bad.mcap"), bad).unwrap_or_else(|e| panic!("{e}"));
    let rec = direct.recovery().unwrap_or_else(|| panic!("damage reported"));
    assert_eq!(rec.messages, r.messages);
    assert!(rec.to_string().contains("at byte"), "{rec}");
}

#[test]
fn recover_exits_2_when_nothing_survives_and_reports_kept_and_lost() {
    let d = tmp("recover-cli");
    let bytes = std::fs::read(recording()).unwrap_or_else(|e| panic!("{e}"));
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..200]).unwrap_or_else(|e| panic!("{e}"));
    let o = bin().arg("recover").arg(&cut).arg("-o").arg(d.join("out.mcap")).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("nothing could be recovered"), "{}", stderr(&o));
    let half = d.join("half.mcap");
    std::fs::write(&half, &bytes[..bytes.len() / 2]).unwrap_or_else(|e| panic!("{e}"));
    let o =
        bin().arg("recover").arg(&half).arg("-o").arg(d.join("out.mcap")).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("kept") && said.contains("lost 1 chunks"), "{said}");
    // An unwritable output is the user's path: exit 2, before reading anything.
    let o = bin().arg("recover").arg(&half).args(["-o", "/proc/x/out.mcap"]).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("/proc/x/out.mcap"), "{}", stderr(&o));
}

#[test]
fn single_byte_flips_never_crash_the_reader() {
    let bytes = std::fs::read(recording()).unwrap_or_else(|e| panic!("{e}"));
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    for _ in 0..60 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let mut b = bytes.clone();
        let i = 8 + (x % (b.len() as u64 - 8)) as usize;
        b[i] ^= (x >> 56) as u8 | 1;
        let p = Path::new("flip.mcap");
        let _ = seatlab::record::recover_bytes(p, &b);
        match seatlab::record::Recording::from_bytes(p, b) {
            Ok(rec) => {
                let _ = rec.frame_at(0.05);
                let _ = rec.channel_table();
                let _ = rec.events();
            }
            Err(e) => assert!(e.to_string().starts_with("flip.mcap: "), "{e}"),
        }
    }
}

fn sweep_file(d: &Path, blocks: &str) -> PathBuf {
    let base = root().join("scenes/frontal_50m_3pt.ron");
    let f = d.join("s.sweep.ron");
    std::fs::write(&f, format!("(name: \"big\", base: \"{}\", blocks: [{blocks}])", base.display()))
        .unwrap_or_else(|e| panic!("{e}"));
    f
}

#[test]
fn oversized_sweeps_are_refused_by_their_run_count_before_anything_is_allocated() {
    let d = tmp("sweep-big");
    let p = "path: \"seat.backrest_angle_deg\"";
    for (blocks, count) in [
        (
            format!(
                "(design: LatinHypercube(runs: 100000000000, seed: 1), parameters: [({p}, values: Uniform(min: 20.0, max: 30.0))])"
            ),
            "100000000000 runs",
        ),
        (
            format!(
                "(design: Factorial, parameters: [({p}, values: Range(start: 20.0, end: 30.0, steps: 4294967296))])"
            ),
            "4294967296 runs",
        ),
        (
            format!(
                "(design: Factorial, parameters: [({p}, values: Range(start: 20.0, end: 30.0, steps: 18446744073709551615))])"
            ),
            "18446744073709551615 runs",
        ),
        (
            format!(
                "(design: Factorial, parameters: [({p}, values: Range(start: 20.0, end: 30.0, steps: 50000)), \
                 (path: \"seat.cushion_angle_deg\", values: Range(start: 10.0, end: 15.0, steps: 50000)), \
                 (path: \"belts[0].stiffness_scale\", values: Range(start: 0.5, end: 1.5, steps: 50000))])"
            ),
            "125000000000000 runs",
        ),
    ] {
        let f = sweep_file(&d, &blocks);
        let start = std::time::Instant::now();
        let o = bin().arg("sweep").arg(&f).arg("--out").arg(d.join("out")).output().unwrap_or_else(|e| panic!("{e}"));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(count) && e.contains("at most 100000"), "{e}");
        assert!(start.elapsed().as_secs() < 30, "refused at once");
    }
    // Positional arguments to a design get a message about named fields, not only RON's.
    let f = sweep_file(
        &d,
        &format!("(design: LatinHypercube(1000000000, 1), parameters: [({p}, values: Uniform(min: 20.0, max: 30.0))])"),
    );
    let o = bin().arg("sweep").arg(&f).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("LatinHypercube(runs: 100, seed: 1)"), "{}", stderr(&o));
}

#[test]
fn criteria_agree_across_accepted_steps_and_a_coarser_step_is_refused() {
    let d = tmp("dt");
    let mut hic = Vec::new();
    for dt in ["0.05", "0.1", "0.2"] {
        let text = default_text().replacen("dt_ms: 0.1,", &format!("dt_ms: {dt},"), 1);
        assert!(text.contains(&format!("dt_ms: {dt},")));
        let scene =
            seatlab::scene::Scene::from_ron_str(&text, &root().join("scenes/x.ron")).unwrap_or_else(|e| panic!("{e}"));
        let r = seatlab::run::run_scene(&scene, &root().join("scenes/x.ron"), &Default::default(), |_, _| {})
            .unwrap_or_else(|e| panic!("{e}"));
        let c = r.criteria.unwrap_or_else(|| panic!("criteria"));
        let h = c.rows.iter().find(|r| r.criterion == "hic15").map(|r| r.value).unwrap_or_else(|| panic!("hic15"));
        assert!(c.not_evaluated.iter().all(|(k, _)| !k.contains("CFC")), "{:?}", c.not_evaluated);
        hic.push(h);
    }
    // Different steps are different simulations; the stated tolerance is 15 % of the 0.1 ms value.
    for (dt, h) in ["0.05", "0.2"].iter().zip([hic[0], hic[2]]) {
        assert!((h - hic[1]).abs() <= 0.15 * hic[1], "HIC15 at dt {dt} ms = {h}, at 0.1 ms = {}", hic[1]);
    }
    let text = default_text().replacen("dt_ms: 0.1,", "dt_ms: 0.25,", 1);
    let f = d.join("coarse.ron");
    std::fs::write(&f, text).unwrap_or_else(|e| panic!("{e}"));
    for cmd in ["check", "run"] {
        let o = bin().arg(cmd).arg(&f).output().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("simulation.dt_ms") && stderr(&o).contains("[0.001, 0.2]"), "{}", stderr(&o));
    }
    // A table sampled too coarsely (not from a scene) is reported, never over-filtered.
    let table = seatlab::criteria::ChannelTable {
        dt_s: 5e-4,
        t0_s: 0.0,
        names: ["x", "y", "z"].iter().map(|a| format!("head.acc.sae.{a}")).collect(),
        columns: vec![vec![100.0; 400]; 3],
    };
    let r = seatlab::criteria::evaluate(
        &table,
        seatlab::criteria::Dummy::M50,
        seatlab::criteria::Impact::Frontal,
        &seatlab::criteria::LimitSets::shipped(),
    );
    assert!(r.rows.iter().all(|r| r.criterion != "hic15"), "no HIC from a 2 kHz record");
    assert!(
        r.not_evaluated.iter().any(|(k, why)| k.contains("CFC 1000") && why.contains("5000 Hz")),
        "{:?}",
        r.not_evaluated
    );
}

#[test]
fn a_bad_output_path_is_refused_before_simulating_and_earlier_outputs_stay_whole() {
    let d = tmp("outputs");
    let out = d.join("out");
    let scene = root().join("scenes/frontal_50m_3pt.ron");
    let o = bin().args(["run", "--quiet", "--out"]).arg(&out).arg(&scene).output().unwrap_or_else(|e| panic!("{e}"));
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read(out.join("channels.csv")).unwrap_or_else(|e| panic!("{e}"));
    let report = std::fs::read(out.join("report.json")).unwrap_or_else(|e| panic!("{e}"));
    for extra in [["--record", "/proc/x.mcap"], ["--iso-mme", "/proc/iso"]] {
        let start = std::time::Instant::now();
        let o = bin()
            .args(["run", "--quiet", "--out"])
            .arg(&out)
            .args(extra)
            .arg(&scene)
            .output()
            .unwrap_or_else(|e| panic!("{e}"));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(extra[1]) && !e.contains("samples before the error"), "{e}");
        assert!(start.elapsed().as_secs_f64() < 2.0, "refused before settling");
        assert_eq!(std::fs::read(out.join("channels.csv")).ok().as_deref(), Some(&csv[..]), "channels.csv untouched");
        assert_eq!(std::fs::read(out.join("report.json")).ok().as_deref(), Some(&report[..]), "report.json untouched");
    }
    let left: Vec<String> = std::fs::read_dir(&out)
        .unwrap_or_else(|e| panic!("{e}"))
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.starts_with(".seatlab-staging") || n.contains(".tmp-"))
        .collect();
    assert!(left.is_empty(), "no temporary files left: {left:?}");
}

#[test]
fn reusing_an_output_folder_removes_only_seatlabs_stale_files() {
    let d = tmp("stale");
    let iso = d.join("iso");
    let out = d.join("out");
    let run = |scene: &Path| {
        let o = bin()
            .args(["run", "--quiet", "--out"])
            .arg(&out)
            .arg("--iso-mme")
            .arg(&iso)
            .arg(scene)
            .output()
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let list = |dir: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .map(|r| r.filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned())).collect())
            .unwrap_or_default();
        v.sort();
        v
    };
    // The bench scene exports more coded channels than the lone-occupant 4-point scene.
    run(&root().join("scenes/rear_bench_2x50m.ron"));
    let many = list(&iso.join("Channel")).len();
    std::fs::write(iso.join("Channel/notes.txt"), "mine").unwrap_or_else(|e| panic!("{e}"));
    run(&root().join("scenes/frontal_50m_4pt.ron"));
    let files = list(&iso.join("Channel"));
    assert!(files.len() < many, "{} files after, {many} before", files.len());
    assert!(files.contains(&"notes.txt".to_owned()), "a user's file is left alone: {files:?}");
    let chn = files.iter().find(|f| f.ends_with(".chn")).cloned().unwrap_or_default();
    let text = std::fs::read_to_string(iso.join("Channel").join(&chn)).unwrap_or_default();
    let declared = text.lines().find_map(|l| l.strip_prefix("Number of channels")).unwrap_or_default();
    let declared: usize = declared.trim_start_matches([' ', ':']).trim().parse().unwrap_or(0);
    assert_eq!(
        files
            .iter()
            .filter(|f| f.rsplit('.').next().is_some_and(|e| e.len() == 3 && e.chars().all(|c| c.is_ascii_digit())))
            .count(),
        declared
    );
}

#[test]
fn check_refuses_what_run_refuses() {
    let d = tmp("check");
    let text =
        std::fs::read_to_string(root().join("scenes/seed000_05f_viscoelastic.ron")).unwrap_or_else(|e| panic!("{e}"));
    let bad = text.replacen("Body(segment: \"pelvis\", y_mm: 110.0", "Body(segment: \"pelvis\", y_mm: 330.0", 1);
    assert_ne!(bad, text, "the scene has a pelvis belt point at y_mm: 110.0");
    let f = d.join("belt.ron");
    std::fs::write(&f, &bad).unwrap_or_else(|e| panic!("{e}"));
    let o = bin().arg("check").arg(&f).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("lies outside segment"), "{}", stderr(&o));
    // A sweep that moves a belt point off the pelvis is refused up front too.
    let base = root().join("scenes/seed000_05f_viscoelastic.ron");
    let sw = d.join("belt.sweep.ron");
    let b = "(design: List, parameters: [(path: \"belts[1].path[1].Body.y_mm\", values: List([110.0, 330.0]))])";
    std::fs::write(&sw, format!("(name: \"b\", base: \"{}\", blocks: [{b}])", base.display()))
        .unwrap_or_else(|e| panic!("{e}"));
    let o = bin().arg("sweep").arg(&sw).arg("--out").arg(d.join("o")).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("run 1") && stderr(&o).contains("lies outside segment"), "{}", stderr(&o));
}

#[test]
fn exit_codes_follow_one_rule_and_quoted_values_are_cut() {
    let d = tmp("codes");
    let o = bin().args(["sweep", "/nonexistent/x.sweep.ron"]).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(2), "a missing input file is the user's input: {}", stderr(&o));
    let long = "x".repeat(100_000);
    let text = default_text().replacen("name: \"", &format!("name: \"{long}"), 1);
    let text = text.replacen("backrest_angle_deg: 25.0", &format!("backrest_angle_deg: {}", "9".repeat(50_000)), 1);
    let f = d.join("long.ron");
    std::fs::write(&f, text).unwrap_or_else(|e| panic!("{e}"));
    let o = bin().arg("check").arg(&f).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).len() < 2000, "message of {} bytes", stderr(&o).len());
    let f = d.join("p.sweep.ron");
    let b = format!("(design: List, parameters: [(path: \"{long}\", values: List([1.0]))])");
    let base = root().join("scenes/frontal_50m_3pt.ron");
    std::fs::write(&f, format!("(name: \"b\", base: \"{}\", blocks: [{b}])", base.display()))
        .unwrap_or_else(|e| panic!("{e}"));
    let o = bin().arg("sweep").arg(&f).output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).len() < 2000 && stderr(&o).contains("more characters"),
        "{}",
        &stderr(&o)[..stderr(&o).len().min(3000)]
    );
}

#[test]
fn a_belt_on_a_segment_without_an_occupant_is_refused_not_a_panic() {
    // Found by the scene fuzzer: the occupant list emptied, the belts left on `pelvis`.
    let bytes = std::fs::read(root().join("tests/data/fuzz_regressions/scene/belt_without_occupant.ron"))
        .unwrap_or_else(|e| panic!("{e}"));
    let bare = String::from_utf8_lossy(&bytes);
    let e = seatlab::scene::Scene::from_ron_str(&bare, Path::new("bare.ron")).err().map(|e| e.to_string());
    assert!(e.as_deref().is_some_and(|m| m.contains("bare.ron") && m.contains("segment")), "{e:?}");
}
