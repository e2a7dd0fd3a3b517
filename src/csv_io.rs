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
    // Newlines are counted once, from where the last record's count stopped.
    let (mut counted_to, mut newlines) = (0, 0);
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
        if byte < counted_to {
            (counted_to, newlines) = (0, 0);
        }
        newlines += text.as_bytes()[counted_to..byte].iter().filter(|&&b| b == b'\n').count();
        counted_to = byte;
        let line = 1 + newlines;
        out.push((line, r.iter().map(str::to_owned).collect()));
    }
    Ok(out)
}

/// One CSV record (fields quoted where needed) with its line end.
pub fn record_line<S: AsRef<[u8]>>(fields: impl IntoIterator<Item = S>) -> String {
    record_lines([fields])
}

/// CSV records (fields quoted where needed), each with its line end, through one writer.
pub fn record_lines<S: AsRef<[u8]>, R: IntoIterator<Item = S>>(records: impl IntoIterator<Item = R>) -> String {
    let mut w = csv::WriterBuilder::new().flexible(true).buffer_capacity(1024).from_writer(Vec::new());
    for fields in records {
        // Writing into memory cannot fail.
        let _ = w.write_record(fields);
    }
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
        // Each record's line, counted on from the one before.
        let r = records("a,1\n# c\n\nb,2\nc,3\n\n# d\ne,4", false).unwrap_or_default();
        assert_eq!(r.iter().map(|(line, _)| *line).collect::<Vec<_>>(), [1, 4, 5, 8]);
        assert_eq!(record_lines([["x", "y"], ["1", "2,3"]]), "x,y\n1,\"2,3\"\n");
    }
}
