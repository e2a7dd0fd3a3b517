//! The headless layers (`scene/`, `sim/`, `criteria/`, `record/`, `anthropometry/`) use no GPU or window crate.

use std::path::Path;

fn scan(dir: &Path, bad: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            scan(&p, bad);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            for (n, line) in text.lines().enumerate() {
                for krate in ["wgpu", "egui", "winit", "eframe"] {
                    let uses = line.contains(&format!("{krate}::")) || line.contains(&format!("use {krate}"));
                    if uses {
                        bad.push(format!("{}:{}: {}", p.display(), n + 1, line.trim()));
                    }
                }
            }
        }
    }
}

#[test]
fn headless_layers_use_no_gpu_or_window_crates() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut bad = Vec::new();
    for layer in ["scene", "sim", "criteria", "record", "anthropometry"] {
        scan(&src.join(layer), &mut bad);
    }
    for file in ["run.rs", "lib.rs"] {
        let text = std::fs::read_to_string(src.join(file)).unwrap_or_default();
        assert!(!text.contains("wgpu::") && !text.contains("egui::"), "{file} uses a GPU crate");
    }
    assert!(bad.is_empty(), "GPU/window crates in headless layers:\n{}", bad.join("\n"));
    assert!(src.join("sim").is_dir() && src.join("scene").is_dir(), "layers exist");
}
