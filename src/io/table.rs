//! Plain CSV tables: writing rows of numbers under a provenance comment, and reading
//! numeric columns from files that may carry `#` comment lines.

use crate::error::{Error, Result};
use crate::io::Provenance;
use serde::Serialize;
use std::path::Path;

/// Append `x` to `s` as `format!("{x}")` writes it (the shortest digits that read
/// back as `x`, no exponent; `NaN`, `inf`, `-0`), without an allocation of its own.
///
/// ```
/// let mut s = String::new();
/// jkrdem::io::table::push_number(&mut s, 1.25e-5);
/// assert_eq!(s, "0.0000125");
/// ```
pub fn push_number(s: &mut String, x: f64) {
    use std::fmt::Write;
    // x = m 2^e, m odd.
    let bits = x.to_bits();
    let raw_e = ((bits >> 52) & 0x7ff) as i32;
    let m = if raw_e == 0 { bits & ((1 << 52) - 1) } else { (bits & ((1 << 52) - 1)) | (1 << 52) };
    let e = if raw_e == 0 { -1074 } else { raw_e - 1075 } + m.trailing_zeros() as i32;
    if x.is_finite() && x.fract() == 0.0 && x.abs() < 9007199254740992.0 && x != 0.0 {
        // An integer below 2^53: its digits.
        let _ = write!(s, "{}", x as i64);
        return;
    }
    if !x.is_finite() || x == 0.0 || e >= -27 {
        // Zeros, NaN, infinities, and the numbers whose exact decimal expansion is
        // short (at most 19 significant digits, where e > -27): there two shortest
        // candidates can tie, which Ryu breaks to the even one and `{}` upwards.
        let _ = write!(s, "{x}");
        return;
    }
    // Ryu's shortest digits (those of `{}` where the closest is unique, as it is for
    // a long exact expansion: the shortest that read back, the closest of them;
    // tested against `{}`), laid out as `{}` lays them out.
    let mut buf = ryu::Buffer::new();
    let r = buf.format_finite(x).as_bytes();
    let (neg, r) = if r[0] == b'-' { (true, &r[1..]) } else { (false, r) };
    let (mant, exp) = match r.iter().position(|&c| c == b'e') {
        Some(e) => (&r[..e], std::str::from_utf8(&r[e + 1..]).ok().and_then(|t| t.parse::<i32>().ok()).unwrap_or(0)),
        None => (r, 0),
    };
    // The value is 0.d1 d2 ... dn x 10^point.
    let mut digits = [0u8; 32];
    let (mut n, mut point) = (0usize, None);
    for &c in mant {
        if c == b'.' {
            point = Some(n as i32);
        } else {
            digits[n] = c;
            n += 1;
        }
    }
    let mut point = point.unwrap_or(n as i32) + exp;
    let lead = digits[..n].iter().take_while(|&&c| c == b'0').count();
    point -= lead as i32;
    let mut d = &digits[lead..n];
    while let [rest @ .., b'0'] = d {
        d = rest;
    }
    if neg {
        s.push('-');
    }
    let text = ascii;
    let len = d.len() as i32;
    if point <= 0 {
        s.push_str("0.");
        s.extend(std::iter::repeat_n('0', (-point) as usize));
        s.push_str(text(d));
    } else if point < len {
        s.push_str(text(&d[..point as usize]));
        s.push('.');
        s.push_str(text(&d[point as usize..]));
    } else {
        s.push_str(text(d));
        s.extend(std::iter::repeat_n('0', (point - len) as usize));
    }
}

/// Digits as text.
fn ascii(d: &[u8]) -> &str {
    std::str::from_utf8(d).unwrap_or_default()
}

/// Render a CSV table with a provenance comment line, a header and numeric rows.
///
/// ```
/// let t = jkrdem::io::table::render(None, &["a", "b"], &[vec![1.0, 2.5]]);
/// assert_eq!(t, "a,b\n1,2.5\n");
/// ```
pub fn render(prov: Option<&Provenance>, header: &[&str], rows: &[Vec<f64>]) -> String {
    let mut s = String::new();
    if let Some(p) = prov {
        s.push_str(&p.csv_comment());
    }
    s.push_str(&header.join(","));
    s.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// [`render`], with a value that is not a number (undefined there, or not computed)
/// written as an empty cell, never as `NaN`: for tables whose gaps are expected.
///
/// ```
/// let t = jkrdem::io::table::render_with_gaps(None, &["a", "b"], &[vec![1.0, f64::NAN]]);
/// assert_eq!(t, "a,b\n1,\n");
/// ```
pub fn render_with_gaps(prov: Option<&Provenance>, header: &[&str], rows: &[Vec<f64>]) -> String {
    let mut s = prov.map(Provenance::csv_comment).unwrap_or_default();
    s.push_str(&header.join(","));
    s.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(|v| if v.is_finite() { format!("{v}") } else { String::new() }).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// Render records (structs of plain fields) as CSV through csv's serde writer: a
/// provenance comment line, a header of the field names, one row per record.
///
/// ```
/// #[derive(serde::Serialize)]
/// struct Row { law: &'static str, lambda: f64 }
/// let t = jkrdem::io::table::render_records(None, &[Row { law: "fast", lambda: 0.01 }]).unwrap();
/// assert_eq!(t, "law,lambda\nfast,0.01\n");
/// ```
pub fn render_records<T: Serialize>(prov: Option<&Provenance>, rows: &[T]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| Error::Report(format!("cannot write a CSV row: {e}")))?;
    }
    let body = w.into_inner().map_err(|e| Error::Report(format!("cannot write a CSV table: {e}")))?;
    let mut s = prov.map(Provenance::csv_comment).unwrap_or_default();
    s.push_str(&String::from_utf8(body).map_err(|e| Error::Report(format!("CSV is not UTF-8: {e}")))?);
    Ok(s)
}

/// Serialise a flag as `0` or `1` (`#[serde(serialize_with = "...")]`): `stuck` and
/// the other yes/no columns of a CSV are numbers, as in every jkrdem table.
pub fn zero_one<S: serde::Serializer>(v: &bool, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_u8(u8::from(*v))
}

/// A numeric table read from CSV: the header and the rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// Read a numeric CSV file; lines starting with `#` are comments. Every field must
/// parse as a number: the error names the file, line and column.
pub fn read_numeric(path: &Path) -> Result<Table> {
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::Input(format!("cannot read {}: {e}", path.display())))?;
    parse_numeric(&text, &path.display().to_string())
}

/// Parse numeric CSV text (see [`read_numeric`]); `source` names it in errors.
pub fn parse_numeric(text: &str, source: &str) -> Result<Table> {
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| Error::Input(format!("{source}: cannot read the header: {e}")))?
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| Error::Input(format!("{source}: {e}")))?;
        let mut row = Vec::with_capacity(rec.len());
        for (j, f) in rec.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| {
                Error::Input(format!(
                    "{source}: row {} column '{}': '{f}' is not a number",
                    i + 1,
                    header.get(j).map(String::as_str).unwrap_or("?")
                ))
            })?;
            row.push(v);
        }
        rows.push(row);
    }
    Ok(Table { header, rows })
}

#[cfg(test)]
mod tests {
    use super::push_number;

    /// `push_number` writes what `{}` writes: over random bit patterns (every
    /// exponent), values of the sizes the tables hold, integers, powers of ten and the
    /// edges of the format (subnormals, the largest, zeros, NaN, infinities).
    #[test]
    fn numbers_are_written_as_display_writes_them() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut values = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1e16,
            1e15,
            1e17,
            1e-5,
            1e-4,
            123456.0,
            0.1 + 0.2,
            2.0f64.powi(60),
            2.0f64.powi(-25),
            2.0f64.powi(-26) * 3.0,
            f64::from_bits(0x42e3_f446_acb4_1764),
            9007199254740991.0,
            9007199254740993.0,
            -4503599627370497.5,
        ];
        for k in -80..80 {
            values.push(2.0f64.powi(k));
            values.push(-(2.0f64.powi(k) * 7.0));
        }
        for p in -330..310 {
            values.push(10f64.powi(p));
            values.push(-3.7 * 10f64.powi(p));
        }
        for _ in 0..200_000 {
            let b = next();
            values.push(f64::from_bits(b));
            let u = (b >> 11) as f64 / (1u64 << 53) as f64;
            values.push((u - 0.5) * 10f64.powi((next() % 40) as i32 - 20));
            values.push((next() % 1_000_000) as f64);
        }
        let mut s = String::new();
        for x in values {
            s.clear();
            push_number(&mut s, x);
            assert_eq!(s, format!("{x}"), "{:#x}", x.to_bits());
        }
    }
}
