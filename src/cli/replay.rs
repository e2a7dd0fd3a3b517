//! `seatlab inspect` and `seatlab replay`: read a recording, describe it, render from it.

use std::fmt::Write as _;

use crate::record::Recording;

/// A readable description of a recording: metadata, topics, attachments, events, report.
pub fn inspect_text(rec: &Recording) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "recording  {}", rec.path().display());
    if let Some(r) = rec.recovery() {
        let _ = writeln!(s, "damaged    {r}");
    }
    let md = rec.metadata();
    let get = |k: &str| md.get(k).map_or("?", String::as_str);
    let _ = writeln!(s, "scene      {} (hash {})", get("scene_name"), get("scene_hash_fnv1a64"));
    let _ = writeln!(s, "seatlab    {}", get("seatlab_version"));
    let _ = writeln!(
        s,
        "duration   {:.1} ms recorded of {} ms, dt {} ms, {} steps",
        rec.duration_s() * 1e3,
        md.get("duration_s").and_then(|v| v.parse::<f64>().ok()).map_or("?".to_owned(), |v| format!("{:.1}", v * 1e3)),
        rec.dt_s() * 1e3,
        rec.last_step() + 1
    );
    let num = |k: &str| md.get(k).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN);
    let _ = writeln!(
        s,
        "settling   {:.3} s, kinetic energy at t = 0: {:.4} J",
        num("settling_duration_s"),
        num("settled_kinetic_energy_j")
    );
    let _ = writeln!(s, "bodies     {}, channels {}", rec.statics().bodies.len(), rec.channels().count());
    let _ = writeln!(s, "\n{:<20} {:<26} {:<10} {:>9}", "topic", "schema", "encoding", "messages");
    for t in rec.topics() {
        let _ = writeln!(s, "{:<20} {:<26} {:<10} {:>9}", t.topic, t.schema, t.encoding, t.messages);
    }
    let _ = writeln!(s, "\nattachments: {}", rec.attachment_names().join(", "));
    match rec.events() {
        Ok(ev) => {
            let _ = writeln!(s, "\nevents ({}):", ev.len());
            let shown: Vec<_> = ev.iter().filter(|e| e.kind != "contact_start" && e.kind != "contact_end").collect();
            for e in &shown {
                let _ = writeln!(s, "  {:>8.2} ms  {}", e.time_s * 1e3, e.text);
            }
            let contacts = ev.len() - shown.len();
            if contacts > 0 {
                let _ = writeln!(s, "  (+ {contacts} contact start/end events)");
            }
        }
        Err(e) => {
            let _ = writeln!(s, "\nevents: {e}");
        }
    }
    match rec.report_json().and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok()) {
        Some(report) => {
            let _ = writeln!(s, "\nreport:");
            if let Some(err) = report["error"].as_str() {
                let _ = writeln!(s, "  run ended early: {err}");
            }
            for h in report["headline"].as_array().into_iter().flatten() {
                let _ =
                    writeln!(s, "  {:<52} {:>10.2}", h[0].as_str().unwrap_or(""), h[1].as_f64().unwrap_or(f64::NAN));
            }
            for r in report["criteria"]["rows"].as_array().into_iter().flatten() {
                let pass = match r["pass"].as_bool() {
                    Some(true) => "pass",
                    Some(false) => "FAIL",
                    None => "",
                };
                let _ = writeln!(
                    s,
                    "  {:<40} {:>10.3} {:<6} {:<14} {}",
                    r["criterion"].as_str().unwrap_or(""),
                    r["value"].as_f64().unwrap_or(f64::NAN),
                    r["unit"].as_str().unwrap_or(""),
                    r["limit_set"].as_str().unwrap_or(""),
                    pass
                );
            }
        }
        None => {
            let _ = writeln!(s, "\nreport: none (the run did not finish)");
        }
    }
    s
}
