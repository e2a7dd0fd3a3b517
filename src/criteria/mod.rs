//! Injury criteria: pure functions over sampled channels (no rapier, no GPU), and the `Report`
//! that evaluates a run against the limit sets in `assets/criteria/`.
//!
//! Each criterion filters its inputs with the channel frequency class its standard prescribes
//! (`filter::cfc_filter`) before computing; the class is recorded in the report row.

pub mod clip;
pub mod filter;
pub mod hic;
pub mod limbs;
pub mod neck;

use serde::Serialize;

use filter::{Cfc, cfc_filter};

use crate::channels::{Axis, Channel, ContactForce, Frame, Load, UPPER_NECK_CELL};

pub use crate::units::G0;

/// Uniformly sampled channels by name (SI units, SeatLab's channel names and frames).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChannelTable {
    /// Sample period.
    pub dt_s: f64,
    /// Time of the first sample.
    pub t0_s: f64,
    /// Channel names.
    pub names: Vec<String>,
    /// One column per channel.
    pub columns: Vec<Vec<f64>>,
}

impl ChannelTable {
    /// Column by name.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|i| self.columns[i].as_slice())
    }

    /// A channel by its identifier, filtered at `cfc` (see [`ChannelTable::filtered`]).
    fn channel(&self, channel: Channel<'_>, cfc: Cfc) -> Option<Vec<f64>> {
        self.filtered(&channel.to_string(), cfc)
    }

    /// A channel filtered at `cfc`; None when it is missing or sampled too coarsely for the class.
    fn filtered(&self, name: &str, cfc: Cfc) -> Option<Vec<f64>> {
        if !cfc.accepts_dt(self.dt_s) {
            return None;
        }
        self.get(name).map(|c| cfc_filter(c, self.dt_s, cfc))
    }

    /// Channels filtered at `cfc` together (see [`filter::cfc_filter_all`]); None when one is
    /// missing or the class is refused, as [`ChannelTable::filtered`].
    fn channels<const N: usize>(&self, channels: [Channel<'_>; N], cfc: Cfc) -> Option<[Vec<f64>; N]> {
        let names = channels.map(|c| c.to_string());
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        self.filtered_all(&names, cfc)?.try_into().ok()
    }

    /// The named channels that exist, filtered at `cfc` together, with their names.
    fn filtered_present<'n>(&self, names: &[&'n str], cfc: Cfc) -> Vec<(&'n str, Vec<f64>)> {
        if !cfc.accepts_dt(self.dt_s) {
            return Vec::new();
        }
        let present: Vec<(&'n str, &[f64])> = names.iter().filter_map(|&n| Some((n, self.get(n)?))).collect();
        let columns: Vec<&[f64]> = present.iter().map(|p| p.1).collect();
        present.iter().map(|p| p.0).zip(filter::cfc_filter_all(&columns, self.dt_s, cfc)).collect()
    }

    /// Every named channel filtered at `cfc`, together; None when one is missing or the class is refused.
    fn filtered_all(&self, names: &[&str], cfc: Cfc) -> Option<Vec<Vec<f64>>> {
        if !cfc.accepts_dt(self.dt_s) {
            return None;
        }
        let columns: Option<Vec<&[f64]>> = names.iter().map(|n| self.get(n)).collect();
        Some(filter::cfc_filter_all(&columns?, self.dt_s, cfc))
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether the table holds no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Impact direction, which decides the limit sets a run is held against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Impact {
    /// Frontal (FMVSS 208, UN R94/R137, GB 24406).
    Frontal,
    /// Rear (FMVSS 202a, Euro NCAP whiplash).
    Rear,
}

impl Impact {
    /// Key used in the limit tables.
    pub fn key(self) -> &'static str {
        match self {
            Self::Frontal => "frontal",
            Self::Rear => "rear",
        }
    }
}

/// Which dummy's limits and intercepts apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Dummy {
    /// Hybrid III 5th female.
    F05,
    /// Hybrid III 50th male.
    M50,
    /// Hybrid III 95th male.
    M95,
}

impl Dummy {
    /// Key used in the limit tables.
    pub fn key(self) -> &'static str {
        match self {
            Self::F05 => "05F",
            Self::M50 => "50M",
            Self::M95 => "95M",
        }
    }

    /// Nij intercepts (FMVSS 208; 95M unverified). SeatLab's upper-neck loads are already at the
    /// occipital condyles, so the load-cell offset is 0 here.
    pub fn nij_intercepts(self) -> neck::NijIntercepts {
        let (t, c, f, e) = match self {
            Self::M50 => (6806.0, 6160.0, 310.0, 135.0),
            Self::F05 => (4287.0, 3880.0, 155.0, 67.0),
            Self::M95 => (8216.0, 7440.0, 539.0, 234.0),
        };
        neck::NijIntercepts {
            fz_tension_n: t,
            fz_compression_n: c,
            my_flexion_nm: f,
            my_extension_nm: e,
            condyle_offset_m: 0.0,
        }
    }

    /// Viscous Criterion scale factor and deformation constant D_const, m (Euro NCAP TB021 via
    /// pyisomme `calculate_vc`, criteria.md 6 [V]).
    pub fn vc_constants(self) -> (f64, f64) {
        match self {
            Self::M50 => (1.3, 0.229),
            Self::F05 => (1.3, 0.187),
            Self::M95 => (1.3, 0.254),
        }
    }
}

/// One limit of a limit set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Limit {
    /// Limit set, e.g. `FMVSS 208`.
    pub limit_set: String,
    /// Criterion key.
    pub criterion: String,
    /// Dummy key.
    pub dummy: String,
    /// Impact the set applies to (`frontal` or `rear`).
    pub impact: String,
    /// Value.
    pub limit: f64,
    /// `VERIFIED` or `UNVERIFIED`.
    pub status: String,
    /// Where it comes from.
    pub source: String,
}

/// A force-versus-cumulative-duration limit curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LimitCurve {
    /// Limit set.
    pub limit_set: String,
    /// Criterion key.
    pub criterion: String,
    /// Dummy key.
    pub dummy: String,
    /// (duration s, level N).
    pub points: Vec<(f64, f64)>,
    /// Status.
    pub status: String,
}

/// All limit sets shipped in `assets/criteria/`.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitSets {
    /// Scalar limits.
    pub limits: Vec<Limit>,
    /// Curves.
    pub curves: Vec<LimitCurve>,
}

/// Data rows of a shipped limits table (our own asset: a malformed one is caught by the tests).
fn csv_rows(text: &str) -> impl Iterator<Item = Vec<String>> {
    crate::csv_io::records(text, true).unwrap_or_default().into_iter().map(|(_, f)| f)
}

impl LimitSets {
    /// The shipped limit sets (embedded at build time from `assets/criteria/`).
    pub fn shipped() -> Self {
        let limits = csv_rows(include_str!("../../assets/criteria/limits.csv"))
            .filter_map(|f| {
                Some(Limit {
                    limit_set: f.first()?.clone(),
                    criterion: f.get(1)?.clone(),
                    dummy: f.get(2)?.clone(),
                    impact: f.get(3)?.clone(),
                    limit: f.get(4)?.parse().ok()?,
                    status: f.get(6)?.clone(),
                    source: f.get(7).cloned().unwrap_or_default(),
                })
            })
            .collect();
        let mut curves: Vec<LimitCurve> = Vec::new();
        for f in csv_rows(include_str!("../../assets/criteria/limit_curves.csv")) {
            let (Some(set), Some(crit), Some(dummy)) = (f.first(), f.get(1), f.get(2)) else { continue };
            let (Some(d), Some(l)) =
                (f.get(3).and_then(|v| v.parse::<f64>().ok()), f.get(4).and_then(|v| v.parse::<f64>().ok()))
            else {
                continue;
            };
            match curves.iter_mut().find(|c| &c.limit_set == set && &c.criterion == crit && &c.dummy == dummy) {
                Some(c) => c.points.push((d * 1e-3, l)),
                None => curves.push(LimitCurve {
                    limit_set: set.clone(),
                    criterion: crit.clone(),
                    dummy: dummy.clone(),
                    points: vec![(d * 1e-3, l)],
                    status: f.get(5).cloned().unwrap_or_default(),
                }),
            }
        }
        Self { limits, curves }
    }
}

/// One row of the report: a criterion's value and, where a limit applies, the verdict.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriterionResult {
    /// Criterion key (e.g. `hic15`).
    pub criterion: String,
    /// Value.
    pub value: f64,
    /// Unit.
    pub unit: String,
    /// Time of the value (or window start), s.
    pub t_s: Option<f64>,
    /// Window end where the criterion has a window (HIC), s.
    pub t2_s: Option<f64>,
    /// Filter class applied to the inputs.
    pub cfc: Option<f64>,
    /// Limit set of this row.
    pub limit_set: Option<String>,
    /// Limit value.
    pub limit: Option<f64>,
    /// Verdict.
    pub pass: Option<bool>,
    /// (limit − value) / limit; negative fails.
    pub margin: Option<f64>,
    /// Status of the limit (`VERIFIED` / `UNVERIFIED`).
    pub limit_status: Option<String>,
    /// Notes (inputs, definition variant).
    pub note: String,
}

impl CriterionResult {
    /// The criterion with the part or side it is for where it repeats (`belt_force lap`,
    /// `femur_compression_duration L`).
    pub fn display_name(&self) -> String {
        if self.criterion == "belt_force" {
            return format!("belt_force {}", self.note);
        }
        match self.note.split_once(" femur;") {
            Some((side, _)) if self.criterion.starts_with("femur") => format!("{} {side}", self.criterion),
            _ => self.criterion.clone(),
        }
    }

    /// Whether the row's limit was read in its source (rows without a limit count as verified).
    pub fn limit_verified(&self) -> bool {
        self.limit.is_none() || self.limit_status.as_deref() == Some("VERIFIED")
    }
}

/// The criteria of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Dummy the limits were taken for.
    pub dummy: Dummy,
    /// Impact the limit sets were chosen for.
    pub impact: Impact,
    /// Rows.
    pub rows: Vec<CriterionResult>,
    /// Criteria not evaluated, with the reason.
    pub not_evaluated: Vec<(String, String)>,
}

struct Value {
    key: &'static str,
    value: f64,
    unit: &'static str,
    t_s: Option<f64>,
    t2_s: Option<f64>,
    cfc: Option<Cfc>,
    note: String,
}

fn val(key: &'static str, value: f64, unit: &'static str, t_s: Option<f64>, cfc: Option<Cfc>, note: &str) -> Value {
    Value { key, value, unit, t_s, t2_s: None, cfc, note: note.to_owned() }
}

fn peak(x: &[f64], dt: f64, t0: f64) -> (f64, f64) {
    x.iter()
        .enumerate()
        .fold((f64::NEG_INFINITY, t0), |(m, t), (k, &v)| if v > m { (v, t0 + k as f64 * dt) } else { (m, t) })
}

/// Resultant of a body's filtered local accelerations, g.
fn resultant_g(table: &ChannelTable, body: &str, cfc: Cfc) -> Option<Vec<f64>> {
    let acc = |axis| Channel::Acc { body, frame: Frame::Sae, axis };
    let [x, y, z] = table.channels([acc(Axis::X), acc(Axis::Y), acc(Axis::Z)], cfc)?;
    Some(x.iter().zip(&y).zip(&z).map(|((a, b), c)| (a * a + b * b + c * c).sqrt() / G0).collect())
}

/// Evaluates every criterion the channels allow, against every limit of `dummy` for `impact`.
pub fn evaluate(table: &ChannelTable, dummy: Dummy, impact: Impact, limits: &LimitSets) -> Report {
    let mut e = Eval {
        table,
        dummy,
        impact,
        limits,
        dt: table.dt_s,
        t0: table.t0_s,
        values: Vec::new(),
        not_evaluated: Vec::new(),
        rows: Vec::new(),
    };
    sample_rate_checks(&mut e);
    head_and_chest(&mut e);
    neck(&mut e);
    legs(&mut e);
    head_contact_kinematics_and_belts(&mut e);
    rows_against_limits(&mut e);
    Report { dummy, impact, rows: e.rows, not_evaluated: e.not_evaluated }
}

/// What one evaluation has found so far.
struct Eval<'a> {
    table: &'a ChannelTable,
    dummy: Dummy,
    impact: Impact,
    limits: &'a LimitSets,
    dt: f64,
    t0: f64,
    values: Vec<Value>,
    not_evaluated: Vec<(String, String)>,
    rows: Vec<CriterionResult>,
}

/// Classes the sample rate cannot carry are listed as not evaluated.
fn sample_rate_checks(e: &mut Eval<'_>) {
    let dt = e.dt;
    for cfc in [Cfc::C1000, Cfc::C600, Cfc::C180, Cfc::C60] {
        if !cfc.accepts_dt(dt) {
            e.not_evaluated.push((
                format!("every CFC {} criterion", cfc.value()),
                format!(
                    "sample period {:.3} ms: CFC {} needs at least {:.0} Hz (at most {:.3} ms)",
                    dt * 1e3,
                    cfc.value(),
                    cfc.min_sample_rate_hz(),
                    1e3 / cfc.min_sample_rate_hz()
                ),
            ));
        }
    }
}

/// HIC15/36 and the 3 ms clips of head and chest.
fn head_and_chest(e: &mut Eval<'_>) {
    let (table, dt, t0) = (e.table, e.dt, e.t0);
    if let Some(head) = resultant_g(table, "head", Cfc::C1000) {
        for (key, w) in [("hic15", 0.015), ("hic36", 0.036)] {
            let h = hic::hic(&head, dt, t0, w);
            e.values.push(Value {
                key,
                value: h.value,
                unit: "-",
                t_s: Some(h.t1_s),
                t2_s: Some(h.t2_s),
                cfc: Some(Cfc::C1000),
                note: "resultant head CG acceleration in g, exact search over sample pairs".into(),
            });
        }
        let c = clip::cumulative_level(&head, dt, 0.003);
        e.values.push(val("head_3ms", c, "g", None, Some(Cfc::C1000), "cumulative 3 ms (regulatory)"));
        let s = clip::continuous_level(&head, dt, 0.003);
        e.values.push(val("head_3ms_continuous", s, "g", None, Some(Cfc::C1000), "continuous 3 ms window"));
    }
    if let Some(chest) = resultant_g(table, "thorax", Cfc::C180) {
        let c = clip::cumulative_level(&chest, dt, 0.003);
        e.values.push(val("chest_3ms", c, "g", None, Some(Cfc::C180), "cumulative 3 ms, thorax CG (regulatory)"));
        let s = clip::continuous_level(&chest, dt, 0.003);
        e.values.push(val("chest_3ms_continuous", s, "g", None, Some(Cfc::C180), "continuous 3 ms window"));
    }
    // The chest potentiometer (J211: negative in compression), CFC 180.
    if let Some(dx) = table.channel(Channel::ChestDeflection, Cfc::C180) {
        let compression: Vec<f64> = dx.iter().map(|v| -v).collect();
        let (v, t) = peak(&compression, dt, t0);
        e.values.push(val(
            "chest_deflection",
            v * 1e3,
            "mm",
            Some(t),
            Some(Cfc::C180),
            "sternum relative to the spine, compression",
        ));
        let (sf, d_const) = e.dummy.vc_constants();
        let series = limbs::viscous_criterion_series(&compression, dt, sf, d_const);
        let (v, t) = peak(&series, dt, t0);
        e.values.push(val(
            "viscous_criterion",
            v.max(0.0),
            "m/s",
            Some(t),
            Some(Cfc::C180),
            &format!("max SF·V·D/D_const, SF {sf}, D_const {d_const} m, five-point V"),
        ));
    }
}

/// Distinct Nij peaks are at least this far apart.
const NIJ_PEAK_SEPARATION_S: f64 = 0.010;

/// And the Nij history dips below this fraction of the lower peak between them.
const NIJ_PEAK_DIP: f64 = 0.75;

/// Upper-neck Nij, Nkm, forces and moments, and the duration checks.
fn neck(e: &mut Eval<'_>) {
    let (table, dummy, impact, limits, dt, t0) = (e.table, e.dummy, e.impact, e.limits, e.dt, e.t0);
    // The upper-neck load cell in J211 polarity: Fz > 0 tension, My > 0 flexion.
    let cell = |load, axis| Channel::LoadCell { cell: UPPER_NECK_CELL, load, axis };
    let force = |axis| cell(Load::Force, axis);
    if let Some([fx, fz, my]) = table.channels([force(Axis::X), force(Axis::Z), cell(Load::Moment, Axis::Y)], Cfc::C600)
    {
        let n = neck::nij(&fz, &fx, &my, &dummy.nij_intercepts(), dt, t0);
        e.values.push(val(
            "nij",
            n.max,
            "-",
            Some(n.t_s),
            Some(Cfc::C600),
            &format!(
                "mode {} (NTE {:.3}, NTF {:.3}, NCE {:.3}, NCF {:.3}); loads at the occipital condyles",
                n.mode, n.nte, n.ntf, n.nce, n.ncf
            ),
        ));
        // Seed 001 reads two Nij peaks (pretensioner, then the head into the airbag).
        let series = neck::nij_series(&fz, &fx, &my, &dummy.nij_intercepts());
        let peaks = neck::distinct_peaks(&series, dt, t0, NIJ_PEAK_SEPARATION_S, NIJ_PEAK_DIP);
        for ((key, ordinal), (t, v)) in [("nij_first_peak", "first"), ("nij_second_peak", "second")].iter().zip(&peaks)
        {
            e.values.push(val(
                key,
                *v,
                "-",
                Some(*t),
                Some(Cfc::C600),
                &format!("{ordinal} of the two largest distinct Nij peaks (≥ 10 ms apart, a dip below 75 % between)"),
            ));
        }
        let (v, t, mode) = neck::nkm(&fx, &my, 845.0, 88.1, 47.5, dt, t0);
        e.values.push(val("nkm", v, "-", Some(t), Some(Cfc::C600), &format!("mode {mode}; intercepts [GK]")));
        let ext: Vec<f64> = my.iter().map(|v| -v).collect();
        let (v, t) = peak(&ext, dt, t0);
        e.values.push(val("neck_extension", v, "N*m", Some(t), Some(Cfc::C600), "upper neck, occipital condyles"));
        let (v, t) = peak(&my, dt, t0);
        e.values.push(val("neck_flexion", v, "N*m", Some(t), Some(Cfc::C600), "upper neck, occipital condyles"));
    }
    if let Some([fx, fz]) = table.channels([force(Axis::X), force(Axis::Z)], Cfc::C1000) {
        let tension: Vec<f64> = fz.clone();
        let compression: Vec<f64> = fz.iter().map(|v| -v).collect();
        let shear: Vec<f64> = fx.iter().map(|v| v.abs()).collect();
        let (v, t) = peak(&tension, dt, t0);
        e.values.push(val("neck_tension", v, "N", Some(t), Some(Cfc::C1000), "upper neck Fz"));
        let (v, t) = peak(&compression, dt, t0);
        e.values.push(val("neck_compression", v, "N", Some(t), Some(Cfc::C1000), "upper neck Fz"));
        let (v, t) = peak(&shear, dt, t0);
        e.values.push(val("neck_shear", v, "N", Some(t), Some(Cfc::C1000), "upper neck |Fx|"));
        for (key, signal) in [("neck_tension_duration", &tension), ("neck_shear_duration", &shear)] {
            for c in limits
                .curves
                .iter()
                .filter(|c| c.criterion == key && c.dummy == dummy.key() && impact == Impact::Frontal)
            {
                let d = limbs::duration_check(signal, dt, &c.points);
                e.rows.push(curve_row(key, c, &d, Cfc::C1000));
            }
        }
    }
}

/// Femur and tibia axial forces and duration checks; what the rigid model lacks.
fn legs(e: &mut Eval<'_>) {
    let (table, dummy, impact, limits, dt, t0) = (e.table, e.dummy, e.impact, e.limits, e.dt, e.t0);
    let mut femur_worst: Option<(f64, f64)> = None;
    let axial_forces = |bone: &str| {
        let names: Vec<String> = ["L", "R"]
            .iter()
            .map(|side| {
                Channel::LoadCell { cell: &format!("{side}_{bone}"), load: Load::Force, axis: Axis::Z }.to_string()
            })
            .collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let filtered = table.filtered_present(&names, Cfc::C600);
        filtered.into_iter().map(|(name, f)| (if name == names[0] { "L" } else { "R" }, f)).collect::<Vec<_>>()
    };
    for (side, axial) in axial_forces("femur") {
        let comp: Vec<f64> = axial.iter().map(|v| -v).collect();
        let (v, t) = peak(&comp, dt, t0);
        if femur_worst.is_none_or(|w| v > w.0) {
            femur_worst = Some((v, t));
        }
        for c in limits.curves.iter().filter(|c| {
            c.criterion == "femur_compression_duration" && c.dummy == dummy.key() && impact == Impact::Frontal
        }) {
            let d = limbs::duration_check(&comp, dt, &c.points);
            let mut row = curve_row("femur_compression_duration", c, &d, Cfc::C600);
            row.note = format!("{side} femur; {}", row.note);
            e.rows.push(row);
        }
    }
    if let Some((v, t)) = femur_worst {
        e.values.push(val("femur_compression", v, "N", Some(t), Some(Cfc::C600), "worse of L/R, mid-shaft section"));
    }
    let tibia: Option<(f64, f64)> = axial_forces("tibia")
        .into_iter()
        .map(|(_, a)| peak(&a.iter().map(|v| -v).collect::<Vec<_>>(), dt, t0))
        .fold(None, |acc, p| if acc.is_none_or(|a: (f64, f64)| p.0 > a.0) { Some(p) } else { acc });
    if let Some((v, t)) = tibia {
        e.values.push(val("tibia_compression", v, "N", Some(t), Some(Cfc::C600), "worse of L/R, mid-shaft section"));
    }
    e.not_evaluated.push((
        "tibia_index".into(),
        "needs tibia bending moments; SeatLab reports tibia axial force only (limbs::tibia_index is tested)".into(),
    ));
}

/// Head–headrest contact and NIC, T1, BrIC, head excursion and rotation, belt forces.
fn head_contact_kinematics_and_belts(e: &mut Eval<'_>) {
    let (table, dt, t0) = (e.table, e.dt, e.t0);
    // Head–headrest contact (T-HRC) and NIC over it.
    let contact =
        table.get(&Channel::Contact { plate: "headrest", segment: "head", force: ContactForce::Normal }.to_string());
    let contact_span = contact.and_then(|c| {
        let first = c.iter().position(|&f| f > 0.0)?;
        let last = c.iter().rposition(|&f| f > 0.0)?;
        Some((first, last))
    });
    match contact_span {
        Some((a, b)) => {
            e.values.push(val(
                "headrest_contact_time",
                (t0 + a as f64 * dt) * 1e3,
                "ms",
                Some(t0 + a as f64 * dt),
                None,
                "first head–headrest contact (T-HRC start)",
            ));
            e.values.push(val(
                "headrest_contact_duration",
                (b - a + 1) as f64 * dt * 1e3,
                "ms",
                Some(t0 + b as f64 * dt),
                None,
                "first to last contact sample",
            ));
        }
        None if contact.is_some() => {
            e.not_evaluated.push(("headrest_contact_time".into(), "the head never touched the headrest".into()))
        }
        None => e.not_evaluated.push(("headrest_contact_time".into(), "no headrest in the scene".into())),
    }
    if let Some([t1, hx]) = table.channels(
        [
            Channel::Acc { body: "t1", frame: Frame::Sae, axis: Axis::X },
            Channel::Acc { body: "head", frame: Frame::Sae, axis: Axis::X },
        ],
        Cfc::C60,
    ) {
        let (until, note) = match contact_span {
            Some((_, b)) => (b + 1, "over 0 … end of head-restraint contact"),
            None => (t1.len(), "over the whole run (no head-restraint contact)"),
        };
        let (v, t) = neck::nic(&t1, &hx, dt, t0, until);
        e.values.push(val("nic", v, "m^2/s^2", Some(t), Some(Cfc::C60), note));
        let (v, t) = peak(&t1.iter().map(|a| a.abs() / G0).collect::<Vec<_>>(), dt, t0);
        e.values.push(val("t1_acc_x", v, "g", Some(t), Some(Cfc::C60), "|T1 x| acceleration, thorax frame"));
    }
    let w = |axis| Channel::AngVel { body: "head", axis };
    if let Some([wx, wy, wz]) = table.channels([w(Axis::X), w(Axis::Y), w(Axis::Z)], Cfc::C60) {
        let b = limbs::bric(&wx, &wy, &wz, [66.30, 53.80, 41.50]);
        e.values.push(val("bric", b, "-", None, Some(Cfc::C60), "critical ω 66.30/53.80/41.50 rad/s (MPS, pyisomme)"));
    }
    if let Some(x) = table.get(&Channel::Disp { body: "head", axis: Axis::X }.to_string()) {
        let (v, t) = peak(x, dt, t0);
        e.values.push(val("head_excursion_forward", v * 1e3, "mm", Some(t), None, "head CG, vehicle frame"));
    }
    if let Some(ry) = table.get(&Channel::HeadRotRelThorax(Axis::Y).to_string()) {
        let (v, t) = peak(&ry.iter().map(|r| -r.to_degrees()).collect::<Vec<_>>(), dt, t0);
        e.values.push(val("head_rotation_rearward", v, "deg", Some(t), None, "head relative to thorax, extension"));
        let (v, t) = peak(&ry.iter().map(|r| r.to_degrees()).collect::<Vec<_>>(), dt, t0);
        e.values.push(val("head_rotation_forward", v, "deg", Some(t), None, "head relative to thorax, flexion"));
    }
    let belts: Vec<&str> = table
        .names
        .iter()
        .filter(|name| name.starts_with("belt.") && matches!(Channel::parse(name), Some(Channel::BeltTension { .. })))
        .map(String::as_str)
        .collect();
    for (name, f) in table.filtered_present(&belts, Cfc::C60) {
        if let Some(Channel::BeltTension { belt, part }) = Channel::parse(name) {
            let part = format!("{belt}.{part}");
            let (v, t) = peak(&f, dt, t0);
            e.values.push(Value {
                key: "belt_force",
                value: v,
                unit: "N",
                t_s: Some(t),
                t2_s: None,
                cfc: Some(Cfc::C60),
                note: part,
            });
        }
    }
}

/// Every value against every applicable limit (a row without a limit where none applies).
fn rows_against_limits(e: &mut Eval<'_>) {
    let (limits, dummy, impact) = (e.limits, e.dummy, e.impact);
    for v in std::mem::take(&mut e.values) {
        let base = CriterionResult {
            criterion: v.key.to_owned(),
            value: v.value,
            unit: v.unit.to_owned(),
            t_s: v.t_s,
            t2_s: v.t2_s,
            cfc: v.cfc.map(Cfc::value),
            limit_set: None,
            limit: None,
            pass: None,
            margin: None,
            limit_status: None,
            note: v.note,
        };
        let applicable: Vec<&Limit> = limits
            .limits
            .iter()
            .filter(|l| l.criterion == v.key && l.dummy == dummy.key() && l.impact == impact.key())
            .collect();
        if applicable.is_empty() {
            e.rows.push(base.clone());
        }
        for l in applicable {
            e.rows.push(CriterionResult {
                limit_set: Some(l.limit_set.clone()),
                limit: Some(l.limit),
                pass: Some(v.value <= l.limit),
                margin: Some((l.limit - v.value) / l.limit),
                limit_status: Some(l.status.clone()),
                ..base.clone()
            });
        }
    }
}

fn curve_row(key: &str, c: &LimitCurve, d: &limbs::DurationCheck, cfc: Cfc) -> CriterionResult {
    let limit = d.level + d.margin;
    CriterionResult {
        criterion: key.to_owned(),
        value: d.level,
        unit: "N".into(),
        t_s: None,
        t2_s: None,
        cfc: Some(cfc.value()),
        limit_set: Some(c.limit_set.clone()),
        limit: Some(limit),
        pass: Some(d.margin >= 0.0),
        margin: Some(d.margin / limit),
        limit_status: Some(c.status.clone()),
        note: format!("force exceeded for a cumulative {:.1} ms (tightest point of the curve)", d.at_duration_s * 1e3),
    }
}

impl Report {
    /// The report as a terminal table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<28} {:>11} {:<8} {:>9} {:<32} {:>9} {:>5} {:>8}\n",
            "criterion", "value", "unit", "t [ms]", "limit set", "limit", "pass", "margin"
        );
        for r in &self.rows {
            let t = r.t_s.map_or(String::new(), |t| format!("{:.1}", t * 1e3));
            let (set, lim, pass, margin) = match (&r.limit_set, r.limit, r.pass, r.margin) {
                (Some(set), Some(l), Some(p), Some(m)) => {
                    let mark = if r.limit_status.as_deref() == Some("VERIFIED") { "" } else { "*" };
                    (
                        format!("{set}{mark}"),
                        format!("{l:.4}"),
                        if p { "yes" } else { "NO" },
                        format!("{:+.1}%", m * 100.0),
                    )
                }
                _ => (String::new(), String::new(), "", String::new()),
            };
            let name = r.display_name();
            s.push_str(&format!(
                "{name:<28} {:>11.4} {:<8} {t:>9} {set:<32} {lim:>9} {pass:>5} {margin:>8}\n",
                r.value, r.unit
            ));
        }
        s.push_str("* limit not verified in a source read (see assets/criteria/limits.csv)\n");
        for (k, why) in &self.not_evaluated {
            s.push_str(&format!("not evaluated: {k}: {why}\n"));
        }
        s
    }
}
