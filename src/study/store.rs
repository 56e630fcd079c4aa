//! The append-only results store: one CSV line per finished run, written (and handed
//! to the kernel) as soon as the run completes, keyed by the hash of its inputs
//! ([`run_key`]). Shared by the kinds that keep runs: the uncertainty study's store
//! (`uq::STORE`) and the deposition stores of `study::resume` (adhesion
//! sweeps, reductions, calibrations).
//!
//! Format: optional `#` comment lines (provenance), the header
//! `key,sample,replica,seed,<parameters...>,<observables...>`, then one row per run: the
//! key as 16 hex digits, integers, and numbers in Rust's shortest round-trip form (so
//! values read back are bit-identical). Only lines ending in a newline count: a line cut
//! by a kill is ignored on reading and cut off before the next append.
//!
//! A store may carry text columns after the observables (a *tail*, named in the
//! header): the deposition stores of the adhesion sweep and the reduction study (the
//! resume store of `study::resume`, built on this one) keep a failure reason or a
//! distribution there. The tail is the rest of the line, so it may hold commas but no
//! newline.

use crate::error::{Error, Result};
use crate::numerics::hash::fnv1a;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The store key of one run: a 64-bit FNV-1a hash ([`fnv1a`]) over a canonical byte
/// encoding of its inputs: `fingerprint`, then for each parameter its name and the
/// IEEE-754 bits of its value (little endian), then the scene seed.
pub fn run_key(fingerprint: &str, names: &[String], values: &[f64], seed: u64) -> u64 {
    let mut buf = Vec::with_capacity(fingerprint.len() + 32 * names.len() + 8);
    buf.extend_from_slice(fingerprint.as_bytes());
    for (n, v) in names.iter().zip(values) {
        buf.push(0);
        buf.extend_from_slice(n.as_bytes());
        buf.push(b'=');
        buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    buf.push(0);
    buf.extend_from_slice(&seed.to_le_bytes());
    fnv1a(&buf)
}

/// One finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Hash of the run's inputs ([`run_key`]).
    pub key: u64,
    /// Design run index.
    pub sample: usize,
    /// Replica (seed number) of the sample.
    pub replica: usize,
    /// Scene seed.
    pub seed: u64,
    /// Sampled parameter values.
    pub params: Vec<f64>,
    /// Observables.
    pub observables: Vec<f64>,
}

/// The header line (without newline) for these parameter and observable names.
pub fn header(params: &[String], observables: &[String]) -> String {
    let mut h = vec!["key".to_string(), "sample".into(), "replica".into(), "seed".into()];
    h.extend(params.iter().cloned());
    h.extend(observables.iter().cloned());
    h.join(",")
}

/// One row as a CSV line, with its newline.
pub fn format_row(r: &Row) -> String {
    let mut s = String::new();
    push_row(&mut s, r);
    s
}

/// One row and its text `tail` (the columns after the observables, without newline)
/// as a CSV line, with its newline.
pub fn format_row_with_tail(r: &Row, tail: &str) -> String {
    let mut s = String::new();
    push_row_tail(&mut s, r, Some(tail));
    s
}

/// Append one row as a CSV line, with its newline, to `s`.
fn push_row(s: &mut String, r: &Row) {
    push_row_tail(s, r, None)
}

/// Append one row, then `,tail` if given, and the newline, to `s`.
fn push_row_tail(s: &mut String, r: &Row, tail: Option<&str>) {
    use std::fmt::Write as _;
    // Writing to a String cannot fail.
    let _ = write!(s, "{:016x},{},{},{}", r.key, r.sample, r.replica, r.seed);
    for v in r.params.iter().chain(&r.observables) {
        let _ = write!(s, ",{v}");
    }
    if let Some(t) = tail {
        s.push(',');
        s.push_str(t);
    }
    s.push('\n');
}

fn parse_row(line: &str, n_params: usize, n_obs: usize) -> Option<Row> {
    match parse_row_tail(line, n_params, n_obs)? {
        (r, None) => Some(r),
        (_, Some(_)) => None,
    }
}

/// A row and the rest of its line after the observables (`None`: nothing follows).
fn parse_row_tail(line: &str, n_params: usize, n_obs: usize) -> Option<(Row, Option<&str>)> {
    let mut f = line.splitn(5 + n_params + n_obs, ',');
    let (key, sample, replica, seed) = (f.next()?, f.next()?, f.next()?, f.next()?);
    let mut nums = |k: usize| (0..k).map(|_| f.next()?.parse::<f64>().ok()).collect::<Option<Vec<f64>>>();
    let (params, observables) = (nums(n_params)?, nums(n_obs)?);
    let tail = f.next();
    let row = Row {
        key: u64::from_str_radix(key, 16).ok()?,
        sample: sample.parse().ok()?,
        replica: replica.parse().ok()?,
        seed: seed.parse().ok()?,
        params,
        observables,
    };
    Some((row, tail))
}

/// Read the complete rows of a store with the expected `header`; a missing or empty
/// file has none. Errors: another header, or a malformed complete line.
pub fn read(path: &Path, header: &str, n_params: usize, n_obs: usize) -> Result<Vec<Row>> {
    let rows = read_lines(path, header, &|l| parse_row(l, n_params, n_obs).map(|r| (r, String::new())))?;
    Ok(rows.into_iter().map(|(r, _)| r).collect())
}

/// [`read`] for a store with a text tail: every complete row with the rest of its line
/// after the observables (a row without a tail is malformed).
pub fn read_with_tail(path: &Path, header: &str, n_params: usize, n_obs: usize) -> Result<Vec<(Row, String)>> {
    read_lines(path, header, &|l| match parse_row_tail(l, n_params, n_obs)? {
        (r, Some(t)) => Some((r, t.to_string())),
        (_, None) => None,
    })
}

/// The complete lines of a store with the expected `header`, each parsed by `parse`.
fn read_lines(
    path: &Path,
    header: &str,
    parse: &(dyn Fn(&str) -> Option<(Row, String)> + Sync),
) -> Result<Vec<(Row, String)>> {
    let text = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(vec![]),
        Err(e) => return Err(Error::io(format!("cannot read {}", path.display()), e)),
    };
    let end = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let text = String::from_utf8_lossy(&text[..end]);
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.starts_with('#') && !l.is_empty());
    match lines.next() {
        None => return Ok(vec![]),
        Some((_, line)) if line != header => {
            return Err(Error::Input(format!(
                "{}: holds results of another study (header '{line}', expected '{header}'); use another output folder",
                path.display()
            )))
        }
        Some(_) => {}
    }
    // Parsed in parallel; the first malformed line (in file order) is the error.
    let lines: Vec<(usize, &str)> = lines.collect();
    let rows: Vec<Option<(Row, String)>> = lines.par_iter().map(|(_, l)| parse(l)).collect();
    if let Some(k) = rows.iter().position(Option::is_none) {
        let (i, line) = lines[k];
        return Err(Error::Input(format!("{}:{}: malformed result row '{line}'", path.display(), i + 1)));
    }
    Ok(rows.into_iter().flatten().collect())
}

/// An open store that appends rows, one complete line per write, from any thread.
#[derive(Debug)]
pub struct Appender {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl Appender {
    /// Open `path` for appending, holding an exclusive lock on it (a second writer is an
    /// input error): create it with `preamble` (comment lines) and `header` if it has no
    /// complete line, else cut off an incomplete last line.
    pub fn open(path: &Path, preamble: &str, header: &str) -> Result<Self> {
        let ctx = |e| Error::io(format!("cannot open {}", path.display()), e);
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => vec![],
            Err(e) => return Err(ctx(e)),
        };
        let end = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let mut file = std::fs::OpenOptions::new().create(true).append(true).open(path).map_err(ctx)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(Error::Input(format!(
                    "{}: in use by another jkrdem run (one writer per store; shards write their own)",
                    path.display()
                )))
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(ctx(e)),
        }
        if end < bytes.len() {
            file.set_len(end as u64).map_err(ctx)?;
        }
        if end == 0 {
            file.write_all(format!("{preamble}{header}\n").as_bytes()).map_err(ctx)?;
        }
        Ok(Self { path: path.to_path_buf(), file: Mutex::new(file) })
    }

    /// Append one row (a single write of the whole line).
    pub fn append(&self, r: &Row) -> Result<()> {
        self.append_line(&format_row(r))
    }

    /// Append one row with its text `tail` (a single write of the whole line).
    pub fn append_with_tail(&self, r: &Row, tail: &str) -> Result<()> {
        self.append_line(&format_row_with_tail(r, tail))
    }

    fn append_line(&self, line: &str) -> Result<()> {
        let mut f = self.file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(line.as_bytes()).map_err(|e| Error::io(format!("cannot append to {}", self.path.display()), e))
    }
}

/// The whole store text: `preamble`, `header`, then `rows` in the given order.
pub fn render(preamble: &str, header: &str, rows: &[Row]) -> String {
    // Rendered in parallel, in blocks of rows joined in order.
    let blocks: Vec<String> = rows
        .par_chunks(4096)
        .map(|b| {
            let mut s = String::new();
            b.iter().for_each(|r| push_row(&mut s, r));
            s
        })
        .collect();
    let mut s = format!("{preamble}{header}\n");
    s.reserve(blocks.iter().map(String::len).sum());
    blocks.iter().for_each(|b| s.push_str(b));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_and_partial_lines_are_dropped() {
        let dir = std::env::temp_dir().join(format!("jkrdem-store-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("s.csv");
        let _ = std::fs::remove_file(&p);
        let h = header(&["a".into()], &["f".into()]);
        let row = |i: usize| Row {
            key: 0xdead_beef_0000 + i as u64,
            sample: i,
            replica: 0,
            seed: u64::MAX - i as u64,
            params: vec![0.1 + i as f64 / 3.0],
            observables: vec![std::f64::consts::PI * i as f64],
        };
        let a = Appender::open(&p, "# c\n", &h).unwrap();
        a.append(&row(0)).unwrap();
        a.append(&row(1)).unwrap();
        drop(a);
        let mut f = std::fs::OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"00000000000000ff,2,0,3,0.5").unwrap();
        drop(f);
        assert_eq!(read(&p, &h, 1, 1).unwrap(), vec![row(0), row(1)]);
        let a = Appender::open(&p, "# c\n", &h).unwrap();
        assert!(Appender::open(&p, "# c\n", &h).unwrap_err().to_string().contains("in use by another jkrdem run"));
        a.append(&row(2)).unwrap();
        assert_eq!(read(&p, &h, 1, 1).unwrap(), vec![row(0), row(1), row(2)]);
        assert!(read(&p, "key,sample,replica,seed,b,f", 1, 1).is_err());
        // The first malformed line is named (the rows are parsed in parallel).
        let rows: Vec<Row> = (0..5000).map(row).collect();
        let text = render("# c\n", &h, &rows);
        assert_eq!(text, format!("# c\n{h}\n") + &rows.iter().map(format_row).collect::<String>());
        std::fs::write(&p, &text).unwrap();
        assert_eq!(read(&p, &h, 1, 1).unwrap(), rows);
        let mut lines: Vec<&str> = text.lines().collect();
        lines.insert(3000, "00000000000000ff,2,0,3,0.5,x");
        lines.insert(4000, "00000000000000ff,2,0,3,0.5");
        std::fs::write(&p, lines.join("\n") + "\n").unwrap();
        let e = read(&p, &h, 1, 1).unwrap_err().to_string();
        assert!(e.ends_with("s.csv:3001: malformed result row '00000000000000ff,2,0,3,0.5,x'"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn keys_change_with_every_input() {
        let names = vec!["a".to_string()];
        let k = run_key("scene", &names, &[1.0], 7);
        assert_ne!(k, run_key("scene2", &names, &[1.0], 7));
        assert_ne!(k, run_key("scene", &names, &[1.0000000000000002], 7));
        assert_ne!(k, run_key("scene", &names, &[1.0], 8));
        assert_eq!(k, run_key("scene", &names, &[1.0], 7));
    }
}
