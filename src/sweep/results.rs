//! `results.csv` (one row per run: parameter values, status, every criterion), Pearson
//! correlations, and merging the results of shards.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::SweepError;

/// One run's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultRow {
    /// Run index over the whole sweep.
    pub index: usize,
    /// Block.
    pub block: usize,
    /// Parameter values (in the table's column order).
    pub values: Vec<f64>,
    /// `ok` or the error.
    pub status: String,
    /// Criterion values by column name.
    pub criteria: BTreeMap<String, f64>,
    /// Failed limits, `criterion@limit set`.
    pub fails: Vec<String>,
}

/// The results of a sweep (or of a shard of it).
#[derive(Clone, Debug, PartialEq)]
pub struct ResultsTable {
    /// Sweep name.
    pub name: String,
    /// Hash of the sweep and base scene.
    pub hash: u64,
    /// Runs in the whole sweep.
    pub total_runs: usize,
    /// Parameter paths.
    pub parameters: Vec<String>,
    /// Parameters whose groups get their own correlations.
    pub group_by: Vec<String>,
    /// Rows, by run index.
    pub rows: Vec<ResultRow>,
}

/// Pearson correlation of a parameter with a criterion over a group of runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Correlation {
    /// `all`, or the group's `path=value` pairs.
    pub group: String,
    /// Parameter path.
    pub parameter: String,
    /// Criterion column.
    pub criterion: String,
    /// Pearson r (None when either side is constant).
    pub r: Option<f64>,
    /// Runs used.
    pub n: usize,
}

/// Criterion columns of one report: a criterion evaluated against several limit sets gives one
/// column; one reported for several sides or parts gets the side or part as a suffix.
pub fn criterion_columns(report: &crate::criteria::Report) -> (BTreeMap<String, f64>, Vec<String>) {
    let mut values: BTreeMap<String, f64> = BTreeMap::new();
    let mut first: BTreeMap<&str, f64> = BTreeMap::new();
    let mut fails = Vec::new();
    for (i, row) in report.rows.iter().enumerate() {
        let base = format!("{} [{}]", row.criterion, row.unit);
        let key = match first.get(row.criterion.as_str()) {
            Some(v) if v.to_bits() != row.value.to_bits() => {
                let label = row.note.split(';').next().unwrap_or("").trim();
                if !label.is_empty() && label.len() <= 24 { format!("{base} {label}") } else { format!("{base} #{i}") }
            }
            Some(_) => base,
            None => {
                first.insert(row.criterion.as_str(), row.value);
                let label = row.note.split(';').next().unwrap_or("").trim();
                let more = report
                    .rows
                    .iter()
                    .any(|r| r.criterion == row.criterion && r.value.to_bits() != row.value.to_bits());
                if more && !label.is_empty() && label.len() <= 24 { format!("{base} {label}") } else { base }
            }
        };
        values.entry(key).or_insert(row.value);
        if row.pass == Some(false) {
            fails.push(format!("{}@{}", row.criterion, row.limit_set.as_deref().unwrap_or("")));
        }
    }
    (values, fails)
}

fn pearson(xs: &[f64], ys: &[f64]) -> Option<f64> {
    let n = xs.len() as f64;
    if xs.len() < 2 {
        return None;
    }
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in xs.iter().zip(ys) {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
        syy += (y - my) * (y - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

impl ResultsTable {
    /// Criterion columns over all rows, sorted.
    pub fn criterion_names(&self) -> Vec<String> {
        let set: BTreeSet<&String> = self.rows.iter().flat_map(|r| r.criteria.keys()).collect();
        set.into_iter().cloned().collect()
    }

    /// The CSV text: a `#` line naming the sweep, then one row per run.
    pub fn to_csv(&self) -> String {
        let crit = self.criterion_names();
        let mut s = format!("# seatlab sweep {} hash {:016x} runs {}\n", self.name, self.hash, self.total_runs);
        if !self.group_by.is_empty() {
            let _ = writeln!(s, "# group_by {}", self.group_by.join(" "));
        }
        let mut header = vec!["run".to_owned(), "block".to_owned()];
        header.extend(self.parameters.iter().cloned());
        header.push("status".into());
        header.extend(crit.iter().cloned());
        header.push("failed_limits".into());
        s.push_str(&crate::csv_io::record_line(&header));
        for r in &self.rows {
            let mut f = vec![r.index.to_string(), r.block.to_string()];
            f.extend(r.values.iter().map(|v| v.to_string()));
            f.push(r.status.clone());
            f.extend(crit.iter().map(|c| r.criteria.get(c).map(|v| v.to_string()).unwrap_or_default()));
            f.push(r.fails.join(";"));
            s.push_str(&crate::csv_io::record_line(&f));
        }
        s
    }

    /// Reads a `results.csv`.
    pub fn from_csv(path: &Path) -> Result<Self, SweepError> {
        let bad = |m: String| SweepError::Io { path: path.to_owned(), message: m };
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap_or("").split_whitespace().collect();
        let (name, hash, total) = match head[..] {
            ["#", "seatlab", "sweep", name, "hash", hash, "runs", total] => (
                name.to_owned(),
                u64::from_str_radix(hash, 16).map_err(|_| bad(format!("bad hash `{hash}`")))?,
                total.parse::<usize>().map_err(|_| bad(format!("bad run count `{total}`")))?,
            ),
            _ => return Err(bad("not a SeatLab sweep results file (first line `# seatlab sweep …`)".into())),
        };
        let mut group_by = Vec::new();
        let mut header_line = lines.next().unwrap_or("");
        if let Some(g) = header_line.strip_prefix("# group_by ") {
            group_by = g.split_whitespace().map(str::to_owned).collect();
            header_line = lines.next().unwrap_or("");
        }
        let rest: String = std::iter::once(header_line).chain(lines).map(|l| format!("{l}\n")).collect();
        let mut records = crate::csv_io::records(&rest, false).map_err(&bad)?.into_iter();
        let header = records.next().map(|(_, f)| f).unwrap_or_default();
        let status_at = header.iter().position(|h| h == "status").ok_or_else(|| bad("no status column".into()))?;
        let parameters: Vec<String> = header[2..status_at].to_vec();
        let crit: Vec<String> = header[status_at + 1..header.len().saturating_sub(1)].to_vec();
        let mut rows = Vec::new();
        let first_line = if group_by.is_empty() { 1 } else { 2 };
        for (ln, f) in records {
            let ln = ln + first_line;
            if f.len() != header.len() {
                return Err(bad(format!("line {}: {} fields, header has {}", ln, f.len(), header.len())));
            }
            let num = |s: &str| s.parse::<f64>().map_err(|_| bad(format!("line {}: `{s}` is not a number", ln)));
            let int = |s: &str| s.parse::<usize>().map_err(|_| bad(format!("line {}: `{s}` is not a run index", ln)));
            let mut criteria = BTreeMap::new();
            for (c, v) in crit.iter().zip(&f[status_at + 1..f.len() - 1]) {
                if !v.is_empty() {
                    criteria.insert(c.clone(), num(v)?);
                }
            }
            rows.push(ResultRow {
                index: int(&f[0])?,
                block: int(&f[1])?,
                values: f[2..status_at].iter().map(|v| num(v)).collect::<Result<_, _>>()?,
                status: f[status_at].clone(),
                criteria,
                fails: f[f.len() - 1].split(';').filter(|s| !s.is_empty()).map(str::to_owned).collect(),
            });
        }
        Ok(Self { name, hash, total_runs: total, parameters, group_by, rows })
    }

    /// Pearson r of every parameter with every criterion: over all successful runs, then within
    /// each group of equal `group_by` values (the other parameters against each criterion).
    pub fn correlations(&self) -> Vec<Correlation> {
        let ok: Vec<&ResultRow> = self.rows.iter().filter(|r| r.status == "ok").collect();
        let crit = self.criterion_names();
        let mut out = Vec::new();
        let mut groups: Vec<(String, Vec<&ResultRow>)> = vec![("all".to_owned(), ok.clone())];
        let gcols: Vec<usize> =
            self.group_by.iter().filter_map(|g| self.parameters.iter().position(|p| p == g)).collect();
        if !gcols.is_empty() {
            let mut map: BTreeMap<Vec<u64>, Vec<&ResultRow>> = BTreeMap::new();
            for r in &ok {
                map.entry(gcols.iter().map(|&c| r.values[c].to_bits()).collect()).or_default().push(r);
            }
            let mut keyed: Vec<(Vec<f64>, Vec<&ResultRow>)> =
                map.into_iter().map(|(k, v)| (k.into_iter().map(f64::from_bits).collect(), v)).collect();
            keyed.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
            for (k, rows) in keyed {
                let label = gcols
                    .iter()
                    .zip(&k)
                    .map(|(&c, v)| format!("{}={v}", self.parameters[c]))
                    .collect::<Vec<_>>()
                    .join("; ");
                groups.push((label, rows));
            }
        }
        for (label, rows) in &groups {
            for (pi, p) in self.parameters.iter().enumerate() {
                if label != "all" && gcols.contains(&pi) {
                    continue;
                }
                for c in &crit {
                    let pairs: Vec<(f64, f64)> = rows
                        .iter()
                        .filter_map(|r| r.criteria.get(c).map(|y| (r.values[pi], *y)))
                        .filter(|(x, y)| x.is_finite() && y.is_finite())
                        .collect();
                    let (xs, ys): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
                    out.push(Correlation {
                        group: label.clone(),
                        parameter: p.clone(),
                        criterion: c.clone(),
                        r: pearson(&xs, &ys),
                        n: xs.len(),
                    });
                }
            }
        }
        out
    }

    /// `correlation.csv` text.
    pub fn correlation_csv(&self) -> String {
        let mut s = String::from("group,parameter,criterion,pearson_r,n\n");
        for c in self.correlations() {
            let r = c.r.map(|r| format!("{r:.6}")).unwrap_or_default();
            s.push_str(&crate::csv_io::record_line([&c.group, &c.parameter, &c.criterion, &r, &c.n.to_string()]));
        }
        s
    }

    /// Writes `results.csv` and `correlation.csv` into `dir` (staged: a failure leaves the
    /// previous results whole; files of an earlier sweep there that this one does not write,
    /// such as its extra run recordings, are removed).
    /// `source`: the sweep's [`super::SOURCE_FILE`] text, written beside them when given.
    pub fn write(&self, dir: &Path, source: Option<&str>) -> Result<(), SweepError> {
        let io = |e: std::io::Error| SweepError::Io { path: dir.to_owned(), message: e.to_string() };
        let mut stage = crate::outputs::Staging::new(dir).map_err(io)?;
        self.write_into(&mut stage)?;
        if let Some(text) = source {
            std::fs::write(stage.file(super::SOURCE_FILE).map_err(io)?, text).map_err(io)?;
        }
        stage.commit().map_err(io)
    }

    /// Writes `results.csv` and `correlation.csv` into a staged output folder.
    pub fn write_into(&self, stage: &mut crate::outputs::Staging) -> Result<(), SweepError> {
        for (name, text) in [("results.csv", self.to_csv()), ("correlation.csv", self.correlation_csv())] {
            let p = stage
                .file(name)
                .map_err(|e| SweepError::Io { path: stage.dest().join(name), message: e.to_string() })?;
            std::fs::write(&p, text)
                .map_err(|e| SweepError::Io { path: stage.dest().join(name), message: e.to_string() })?;
        }
        Ok(())
    }
}

/// A short terminal summary: correlations of each parameter with HIC36 and the criteria that
/// failed a limit in any run.
pub fn summary_text(t: &ResultsTable) -> String {
    let mut s = String::new();
    // HIC36 (each occupant's, `name: hic36 [-]`, with several).
    for k in t.criterion_names().iter().filter(|c| c.starts_with("hic36") || c.contains(": hic36")) {
        let _ = writeln!(s, "Pearson r with {k} (all runs):");
        for c in t.correlations().iter().filter(|c| c.group == "all" && &c.criterion == k) {
            let r = c.r.map_or("   —  ".to_owned(), |r| format!("{r:+.3}"));
            let _ = writeln!(s, "  {:<48} {r}  (n = {})", c.parameter, c.n);
        }
    }
    let mut fails: BTreeMap<&str, usize> = BTreeMap::new();
    for f in t.rows.iter().flat_map(|r| &r.fails) {
        *fails.entry(f.as_str()).or_default() += 1;
    }
    for (f, n) in fails {
        let _ = writeln!(s, "  {f} failed in {n} runs");
    }
    s
}

/// Joins the `results.csv` of several shard folders; checks they are shards of one sweep.
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<ResultsTable, SweepError> {
    let mut merged: Option<ResultsTable> = None;
    for d in dirs {
        let p = d.join("results.csv");
        let t = ResultsTable::from_csv(&p)?;
        match &mut merged {
            None => merged = Some(t),
            Some(m) => {
                if (m.hash, m.total_runs, &m.parameters) != (t.hash, t.total_runs, &t.parameters) {
                    return Err(SweepError::Io {
                        path: p,
                        message: format!("not a shard of the same sweep (hash {:016x} vs {:016x})", t.hash, m.hash),
                    });
                }
                m.rows.extend(t.rows);
            }
        }
    }
    let mut m =
        merged.ok_or_else(|| SweepError::Io { path: PathBuf::from("."), message: "no folders to merge".into() })?;
    m.rows.sort_by_key(|r| r.index);
    if let Some(w) = m.rows.windows(2).find(|w| w[0].index == w[1].index) {
        return Err(SweepError::Io {
            path: dirs[0].clone(),
            message: format!("run {} appears in two shards", w[0].index),
        });
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pearson_known_values() {
        assert_eq!(pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]).map(|r| (r * 1e9).round()), Some(1e9));
        assert_eq!(pearson(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]).map(|r| (r * 1e9).round()), Some(-1e9));
        assert_eq!(pearson(&[1.0, 1.0], &[1.0, 2.0]), None);
        let r = pearson(&[1.0, 2.0, 3.0, 4.0], &[1.0, 3.0, 2.0, 4.0]).unwrap_or(f64::NAN);
        assert!((r - 0.8).abs() < 1e-12, "{r}");
    }

    #[test]
    fn csv_round_trip() {
        let t = ResultsTable {
            name: "t".into(),
            hash: 0xabc,
            total_runs: 2,
            parameters: vec!["seat.x".into()],
            group_by: vec![],
            rows: vec![ResultRow {
                index: 1,
                block: 0,
                values: vec![0.1],
                status: "error: a, b".into(),
                criteria: [("hic36 [-]".to_owned(), 1.0 / 3.0)].into_iter().collect(),
                fails: vec!["hic36@FMVSS 208".into()],
            }],
        };
        let dir = std::env::temp_dir().join(format!("seatlab-results-{}", std::process::id()));
        t.write(&dir, None).unwrap_or_else(|e| panic!("{e}"));
        let back = ResultsTable::from_csv(&dir.join("results.csv")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, t);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
