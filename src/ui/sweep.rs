//! The sweep results viewer: a window with the runs' table, a scatter of any criterion against any parameter, and the correlation matrix as a heat-map; a click on a row or a point loads that run.

use egui::{Color32, RichText};

use super::{AppState, hover_readout, value_text};

/// Colour of a Pearson r: blue for −1, white for 0, red for +1; grey when undefined.
pub fn r_colour(r: Option<f64>) -> Color32 {
    let Some(r) = r.filter(|r| r.is_finite()) else { return Color32::from_gray(110) };
    let t = r.clamp(-1.0, 1.0).abs() as f32;
    let mix = |a: u8, b: u8| (f32::from(a) + (f32::from(b) - f32::from(a)) * t).round() as u8;
    if r >= 0.0 {
        Color32::from_rgb(mix(245, 200), mix(245, 40), mix(245, 40))
    } else {
        Color32::from_rgb(mix(245, 40), mix(245, 90), mix(245, 210))
    }
}

/// Draws the viewer window while a sweep is open.
pub fn sweep_window(ctx: &egui::Context, app: &mut AppState) {
    let Some(view) = app.sweep.as_ref() else { return };
    let mut open = true;
    let mut load: Option<usize> = None;
    let title = format!("Sweep {}", view.table.name);
    let (mut x, mut y) = (view.x_parameter, view.y_criterion);
    egui::Window::new(title)
        .open(&mut open)
        // Tall enough for the three sections in a 900 px window; it scrolls in a smaller one.
        .default_size([640.0, (ctx.content_rect().height() - 60.0).clamp(300.0, 800.0)])
        .vscroll(true)
        .show(ctx, |ui| {
            let t = &view.table;
            let failed = t.rows.iter().filter(|r| r.status != "ok").count();
            ui.label(format!(
                "{}: {} of {} runs ({failed} failed), {} parameters, {} criteria",
                view.dir.display(),
                t.rows.len(),
                t.total_runs,
                t.parameters.len(),
                view.criteria.len()
            ));
            if view.loading() {
                ui.label(RichText::new("reading the sweep file (a click on a run waits for it)...").italics());
            } else if let Some(e) = view.plan_error() {
                ui.colored_label(Color32::from_rgb(220, 80, 60), RichText::new(e).small());
            }
            if t.parameters.is_empty() || view.criteria.is_empty() {
                return;
            }
            egui::CollapsingHeader::new("Scatter").default_open(true).show(ui, |ui| {
                egui::ComboBox::from_label("parameter (x)").selected_text(t.parameters[x].as_str()).show_ui(ui, |ui| {
                    for (i, p) in t.parameters.iter().enumerate() {
                        ui.selectable_value(&mut x, i, p.as_str());
                    }
                });
                egui::ComboBox::from_label("criterion (y)").selected_text(view.criteria[y].as_str()).show_ui(ui, |ui| {
                    for (i, c) in view.criteria.iter().enumerate() {
                        ui.selectable_value(&mut y, i, c.as_str());
                    }
                });
                let r = view.r[x][y];
                ui.label(format!("Pearson r = {} over the runs that succeeded", r.map_or("—".into(), |r| format!("{r:+.3}"))));
                let pts = view.scatter(x, y);
                let mut clicked_at = None;
                egui_plot::Plot::new("sweep_scatter")
                    .height(220.0)
                    .x_axis_label(t.parameters[x].as_str())
                    .y_axis_label(view.criteria[y].as_str())
                    .allow_scroll(false)
                    .label_formatter(hover_readout)
                    .show(ui, |pu| {
                        if pu.response().clicked() {
                            clicked_at = pu.pointer_coordinate();
                        }
                        let all: Vec<[f64; 2]> = pts.iter().map(|p| [p.0, p.1]).collect();
                        pu.points(egui_plot::Points::new("runs", all).radius(3.5));
                        if let Some(sel) = view.selected {
                            let s: Vec<[f64; 2]> = pts.iter().filter(|p| p.2 == sel).map(|p| [p.0, p.1]).collect();
                            pu.points(
                                egui_plot::Points::new(format!("run {sel}"), s)
                                    .radius(6.0)
                                    .color(Color32::from_rgb(250, 200, 40)),
                            );
                        }
                        // A click loads the nearest run, in screen distance.
                        if let Some(c) = clicked_at {
                            let at = pu.screen_from_plot(c);
                            load = pts
                                .iter()
                                .map(|p| ((pu.screen_from_plot(egui_plot::PlotPoint::new(p.0, p.1)) - at).length(), p.2))
                                .filter(|(d, _)| *d < 12.0)
                                .min_by(|a, b| a.0.total_cmp(&b.0))
                                .map(|(_, i)| i);
                        }
                    });
            });
            egui::CollapsingHeader::new("Correlation heat-map").default_open(true).show(ui, |ui| {
                ui.label(
                    RichText::new("Pearson r of each parameter (row) with each criterion (column): blue −1, white 0, red +1; a click plots it")
                        .small(),
                );
                egui::ScrollArea::horizontal().id_salt("sweep_heat").show(ui, |ui| {
                    egui::Grid::new("sweep_heatmap").spacing([2.0, 2.0]).show(ui, |ui| {
                        for (pi, p) in t.parameters.iter().enumerate() {
                            ui.label(RichText::new(p).small());
                            for (ci, c) in view.criteria.iter().enumerate() {
                                let r = view.r[pi][ci];
                                let (rect, resp) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::click());
                                ui.painter().rect_filled(rect, 1.0, r_colour(r));
                                if (pi, ci) == (x, y) {
                                    ui.painter().rect_stroke(
                                        rect,
                                        1.0,
                                        egui::Stroke::new(2.0, ui.visuals().strong_text_color()),
                                        egui::StrokeKind::Inside,
                                    );
                                }
                                let resp = resp.on_hover_text(format!(
                                    "{p} × {c}: r = {}",
                                    r.map_or("— (constant)".into(), |r| format!("{r:+.3}"))
                                ));
                                if resp.clicked() {
                                    (x, y) = (pi, ci);
                                }
                            }
                            ui.end_row();
                        }
                    });
                });
            });
            egui::CollapsingHeader::new("Runs").default_open(true).show(ui, |ui| {
                ui.label(RichText::new("a click on a run loads it (its recording when the sweep recorded one)").small());
                // Solid scroll bars: a floating one would lie over the last row.
                ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
                egui::ScrollArea::both().id_salt("sweep_rows").max_height(220.0).show(ui, |ui| {
                    egui::Grid::new("sweep_table").striped(true).show(ui, |ui| {
                        ui.label(RichText::new("run").strong());
                        for p in &t.parameters {
                            ui.label(RichText::new(p).strong());
                        }
                        ui.label(RichText::new("status").strong());
                        for c in &view.criteria {
                            ui.label(RichText::new(c).strong());
                        }
                        ui.end_row();
                        for row in &t.rows {
                            let selected = view.selected == Some(row.index);
                            let rr = ui.selectable_label(selected, format!("run {}", row.index));
                            if rr.clicked() {
                                load = Some(row.index);
                            }
                            for v in &row.values {
                                ui.label(value_text(*v));
                            }
                            if row.fails.is_empty() {
                                ui.label(&row.status);
                            } else {
                                ui.colored_label(Color32::from_rgb(220, 60, 50), format!("{} FAIL", row.fails.len()))
                                    .on_hover_text(row.fails.join("\n"));
                            }
                            for c in &view.criteria {
                                ui.label(row.criteria.get(c).map(|v| value_text(*v)).unwrap_or_default());
                            }
                            ui.end_row();
                        }
                    });
                });
            });
        });
    if let Some(v) = app.sweep.as_mut() {
        (v.x_parameter, v.y_criterion) = (x, y);
    }
    if let Some(i) = load {
        let _ = app.open_sweep_run(i);
    }
    if !open {
        app.sweep = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r_colours_run_from_blue_through_white_to_red() {
        assert_eq!(r_colour(Some(0.0)), Color32::from_rgb(245, 245, 245));
        assert_eq!(r_colour(Some(1.0)), Color32::from_rgb(200, 40, 40));
        assert_eq!(r_colour(Some(-1.0)), Color32::from_rgb(40, 90, 210));
        assert_eq!(r_colour(None), Color32::from_gray(110));
        let half = r_colour(Some(0.5));
        assert!(half.r() > half.g() && half.g() > 40 && half.g() < 245, "{half:?}");
    }
}
