//! Every CSV SeatLab reads or writes goes through the `csv` crate here: `#` comment lines skipped, fields trimmed, 1-based line numbers for errors, RFC 4180 quoting on output.

/// The data records of a CSV text: (1-based line, fields). Lines starting with `#` and blank
/// lines are skipped; with `header`, the first remaining record is the header and is skipped too.
pub fn records(text: &str, header: bool) -> Result<Vec<(usize, Vec<String>)>, String> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(header)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut out = Vec::new();
    for r in rdr.records() {
        let r = r.map_err(|e| e.to_string())?;
        if r.iter().all(str::is_empty) {
            continue;
        }
        // The reader's line count skips comment lines, and a record's position is where the
        // previous one ended: step over blank and comment lines, then count newlines.
        let mut byte = r.position().map_or(0, |p| p.byte() as usize).min(text.len());
        loop {
            let rest = &text.as_bytes()[byte..];
            match rest.first() {
                Some(b'\n') => byte += 1,
                Some(b'\r') => byte += 1,
                Some(b'#') => byte += rest.iter().position(|&b| b == b'\n').map_or(rest.len(), |n| n + 1),
                _ => break,
            }
        }
        let line = 1 + text.as_bytes()[..byte].iter().filter(|&&b| b == b'\n').count();
        out.push((line, r.iter().map(str::to_owned).collect()));
    }
    Ok(out)
}

/// One CSV record (fields quoted where needed) with its line end.
pub fn record_line<S: AsRef<[u8]>>(fields: impl IntoIterator<Item = S>) -> String {
    let mut w = csv::WriterBuilder::new().flexible(true).from_writer(Vec::new());
    // Writing into memory cannot fail.
    let _ = w.write_record(fields);
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_header_quotes_and_lines() {
        let text = "# note\nname,value\n\n\"a, b\", 1.5\n# x\nc,2\n";
        let r = records(text, true).unwrap_or_default();
        assert_eq!(r, vec![(4, vec!["a, b".to_owned(), "1.5".to_owned()]), (6, vec!["c".to_owned(), "2".to_owned()])]);
        assert_eq!(record_line(["x", "a,b", "q\"q"]), "x,\"a,b\",\"q\"\"q\"\n");
    }
}
