//! Reading the `pair_coeff ... jkr` lines of a LAMMPS input: continuation lines
//! (`&`), comments, `variable` definitions (`index`, `string`, `equal` with a small
//! arithmetic evaluator), `${name}`, `$x` and `$(expr)` substitution, the `units`
//! style; then the coefficients of the supported sub-models (`jkr`, `damping tsuji`
//! or `velocity`, `tangential mindlin`, `rolling sds`/`none`, `twisting
//! marshall`/`none`). Anything else is refused, naming the keyword.

use super::coeffs::{NormalDamping, PairCoeff, Sds};
use crate::error::{Error, Result};
use std::collections::HashMap;

/// A `pair_coeff` line read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct CoeffLine {
    /// The line number (the first of a continued line).
    pub line: usize,
    /// The two type fields as written (`1`, `*`, `1*2`).
    pub types: (String, String),
    /// The coefficients.
    pub coeff: PairCoeff,
}

/// What a LAMMPS input holds for the import.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The `units` style, if the file sets one.
    pub units: Option<String>,
    /// The `pair_style` arguments, if set.
    pub pair_style: Option<String>,
    /// The `pair_coeff` lines.
    pub coeffs: Vec<CoeffLine>,
    /// Commands read but not imported (`fix ... wall/gran`), as notes.
    pub notes: Vec<String>,
}

/// Variables: a name and its definition (`equal` keeps the formula).
#[derive(Debug, Clone, Default)]
pub struct Vars {
    values: HashMap<String, Var>,
}

#[derive(Debug, Clone)]
enum Var {
    Text(String),
    Formula(String),
}

impl Vars {
    /// Variables set on the command line (`lmp -var NAME VALUE`): they take precedence
    /// over the file's `index` definitions, as in LAMMPS.
    pub fn with(pairs: &[(String, String)]) -> Self {
        let mut v = Self::default();
        for (k, x) in pairs {
            v.values.insert(k.clone(), Var::Text(x.clone()));
        }
        v
    }

    fn value(&self, name: &str, line: usize, depth: usize) -> Result<String> {
        match self.values.get(name) {
            None => Err(Error::Input(format!(
                "line {line}: variable '{name}' is not defined (define it in the file or pass --var {name} VALUE)"
            ))),
            Some(Var::Text(t)) => Ok(t.clone()),
            Some(Var::Formula(f)) => Ok(format_num(eval(f, self, line, depth + 1)?)),
        }
    }
}

fn format_num(x: f64) -> String {
    format!("{x:e}")
}

/// Substitute `${name}`, `$x` and `$(expr)` in `text` (LAMMPS's input rules).
fn substitute(text: &str, vars: &Vars, line: usize, depth: usize) -> Result<String> {
    if depth > 50 {
        return Err(Error::Input(format!("line {line}: variables nest too deeply (a loop?)")));
    }
    let mut out = String::new();
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if c != '$' {
            out.push(c);
            continue;
        }
        let rest = &text[i + 1..];
        if let Some(r) = rest.strip_prefix('{') {
            let end = r.find('}').ok_or_else(|| Error::Input(format!("line {line}: unclosed ${{")))?;
            out.push_str(&vars.value(&r[..end], line, depth)?);
            for _ in 0..end + 2 {
                chars.next();
            }
        } else if let Some(r) = rest.strip_prefix('(') {
            let mut level = 1;
            let mut end = None;
            for (k, ch) in r.char_indices() {
                match ch {
                    '(' => level += 1,
                    ')' => {
                        level -= 1;
                        if level == 0 {
                            end = Some(k);
                            break;
                        }
                    }
                    _ => {}
                }
            }
            let end = end.ok_or_else(|| Error::Input(format!("line {line}: unclosed $(")))?;
            let expr = r[..end].split(':').next().unwrap_or("");
            out.push_str(&format_num(eval(expr, vars, line, depth + 1)?));
            for _ in 0..end + 2 {
                chars.next();
            }
        } else if let Some(ch) = rest.chars().next() {
            out.push_str(&vars.value(&ch.to_string(), line, depth)?);
            chars.next();
        }
    }
    Ok(out)
}

/// Evaluate a LAMMPS equal-style formula: numbers, `+ - * / ^`, parentheses, `PI`,
/// `sqrt exp ln log abs cbrt`, and `v_name`.
///
/// ```
/// use jkrdem::peer::lammps::parse::{eval, Vars};
/// let v = Vars::with(&[("r".into(), "2".into())]);
/// assert_eq!(eval("3*v_r^2 - (1+1)", &v, 1, 0).unwrap(), 10.0);
/// ```
pub fn eval(expr: &str, vars: &Vars, line: usize, depth: usize) -> Result<f64> {
    let text = substitute(expr, vars, line, depth)?;
    let mut p = Expr { s: text.as_bytes(), i: 0, vars, line, depth };
    let v = p.sum()?;
    p.ws();
    if p.i != p.s.len() {
        return Err(Error::Input(format!("line {line}: cannot evaluate '{text}' (supported: numbers, + - * / ^, (), PI, sqrt exp ln log abs cbrt, v_name)")));
    }
    Ok(v)
}

struct Expr<'a> {
    s: &'a [u8],
    i: usize,
    vars: &'a Vars,
    line: usize,
    depth: usize,
}

impl Expr<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }
    fn peek(&mut self) -> Option<u8> {
        self.ws();
        self.s.get(self.i).copied()
    }
    fn err(&self) -> Error {
        Error::Input(format!(
            "line {}: cannot evaluate '{}' near position {} (supported: numbers, + - * / ^, (), PI, sqrt exp ln log abs cbrt, v_name)",
            self.line,
            String::from_utf8_lossy(self.s),
            self.i + 1
        ))
    }
    fn sum(&mut self) -> Result<f64> {
        let mut v = self.product()?;
        while let Some(c) = self.peek() {
            match c {
                b'+' => {
                    self.i += 1;
                    v += self.product()?
                }
                b'-' => {
                    self.i += 1;
                    v -= self.product()?
                }
                _ => break,
            }
        }
        Ok(v)
    }
    fn product(&mut self) -> Result<f64> {
        let mut v = self.power()?;
        while let Some(c) = self.peek() {
            match c {
                b'*' => {
                    self.i += 1;
                    v *= self.power()?
                }
                b'/' => {
                    self.i += 1;
                    v /= self.power()?
                }
                _ => break,
            }
        }
        Ok(v)
    }
    fn power(&mut self) -> Result<f64> {
        let b = self.unary()?;
        if self.peek() == Some(b'^') {
            self.i += 1;
            let e = self.power()?;
            return Ok(b.powf(e));
        }
        Ok(b)
    }
    fn unary(&mut self) -> Result<f64> {
        match self.peek() {
            Some(b'-') => {
                self.i += 1;
                Ok(-self.unary()?)
            }
            Some(b'+') => {
                self.i += 1;
                self.unary()
            }
            _ => self.atom(),
        }
    }
    fn atom(&mut self) -> Result<f64> {
        match self.peek() {
            Some(b'(') => {
                self.i += 1;
                let v = self.sum()?;
                if self.peek() != Some(b')') {
                    return Err(self.err());
                }
                self.i += 1;
                Ok(v)
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => {
                let start = self.i;
                while self.i < self.s.len() {
                    let c = self.s[self.i];
                    let exp_sign =
                        (c == b'-' || c == b'+') && self.i > start && matches!(self.s[self.i - 1], b'e' | b'E');
                    if c.is_ascii_digit() || c == b'.' || c == b'e' || c == b'E' || exp_sign {
                        self.i += 1;
                    } else {
                        break;
                    }
                }
                std::str::from_utf8(&self.s[start..self.i]).ok().and_then(|t| t.parse().ok()).ok_or_else(|| self.err())
            }
            Some(c) if c.is_ascii_alphabetic() => {
                let start = self.i;
                while self.i < self.s.len() && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'_') {
                    self.i += 1;
                }
                let name = std::str::from_utf8(&self.s[start..self.i]).map_err(|_| self.err())?.to_string();
                if let Some(v) = name.strip_prefix("v_") {
                    let t = self.vars.value(v, self.line, self.depth)?;
                    return eval(&t, self.vars, self.line, self.depth + 1);
                }
                if name == "PI" {
                    return Ok(std::f64::consts::PI);
                }
                let f: fn(f64) -> f64 = match name.as_str() {
                    "sqrt" => f64::sqrt,
                    "exp" => f64::exp,
                    "ln" => f64::ln,
                    "log" => f64::log10,
                    "abs" => f64::abs,
                    "cbrt" => f64::cbrt,
                    _ => return Err(self.err()),
                };
                if self.peek() != Some(b'(') {
                    return Err(self.err());
                }
                self.i += 1;
                let v = self.sum()?;
                if self.peek() != Some(b')') {
                    return Err(self.err());
                }
                self.i += 1;
                Ok(f(v))
            }
            _ => Err(self.err()),
        }
    }
}

/// The logical lines of an input: comments dropped, `&` continuations joined, each
/// with the number of its first physical line.
fn logical_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = vec![];
    let mut cur = String::new();
    let mut first = 0;
    for (k, raw) in text.lines().enumerate() {
        let no_comment = match raw.find('#') {
            Some(i) if !raw[..i].contains('"') => &raw[..i],
            _ => raw,
        };
        let t = no_comment.trim_end();
        if cur.is_empty() {
            first = k + 1;
        }
        if let Some(body) = t.strip_suffix('&') {
            cur.push_str(body);
            cur.push(' ');
            continue;
        }
        cur.push_str(t);
        if !cur.trim().is_empty() {
            out.push((first, std::mem::take(&mut cur)));
        }
        cur.clear();
    }
    if !cur.trim().is_empty() {
        out.push((first, cur));
    }
    out
}

/// Read `text` (a LAMMPS input or include file) with command-line variables `vars`.
///
/// ```
/// use jkrdem::peer::lammps::parse::{read, Vars};
/// let text = "units si\nvariable g equal 2*0.025\npair_style granular\n\
///     pair_coeff * * jkr 7e10 0.86 0.17 ${g} damping tsuji tangential mindlin NULL 1.0 0.5\n";
/// let input = read(text, Vars::default()).unwrap();
/// assert_eq!(input.coeffs[0].coeff.surface_energy, 0.05);
/// ```
pub fn read(text: &str, mut vars: Vars) -> Result<Input> {
    let mut input = Input { units: None, pair_style: None, coeffs: vec![], notes: vec![] };
    for (line, l) in logical_lines(text) {
        let words: Vec<&str> = l.split_whitespace().collect();
        match words.first().copied() {
            Some("variable") if words.len() >= 4 => {
                let (name, style) = (words[1].to_string(), words[2]);
                let value = words[3..].join(" ");
                let first = words[3].trim_matches('"').to_string();
                match style {
                    // an index variable set on the command line (--var) is kept
                    "index" if !vars.values.contains_key(&name) => {
                        vars.values.insert(name, Var::Text(first));
                    }
                    "string" => {
                        vars.values.insert(name, Var::Text(first));
                    }
                    "equal" => {
                        vars.values.insert(name, Var::Formula(value.trim_matches('"').to_string()));
                    }
                    _ => {}
                }
            }
            Some("units") => {
                let s = substitute(&l, &vars, line, 0)?;
                input.units = s.split_whitespace().nth(1).map(str::to_string);
            }
            Some("pair_style") => {
                let s = substitute(&l, &vars, line, 0)?;
                let args: Vec<&str> = s.split_whitespace().skip(1).collect();
                if args.first() != Some(&"granular") {
                    return Err(Error::Input(format!(
                        "line {line}: pair_style {}: only pair_style granular (with jkr) can be imported",
                        args.join(" ")
                    )));
                }
                input.pair_style = Some(args.join(" "));
            }
            Some("pair_coeff") => {
                let s = substitute(&l, &vars, line, 0)?;
                let w: Vec<&str> = s.split_whitespace().collect();
                if w.len() < 3 {
                    return Err(Error::Input(format!("line {line}: pair_coeff needs two types and a model")));
                }
                let coeff = coeff(&w[3..], line)?;
                input.coeffs.push(CoeffLine { line, types: (w[1].to_string(), w[2].to_string()), coeff });
            }
            Some("fix") if words.get(3).is_some_and(|w| w.starts_with("wall/gran")) => {
                input.notes.push(format!("line {line}: {} not imported (a wall fix; LAMMPS 29 Sep 2021's wall/gran jkr never releases a particle)", words[3]));
            }
            _ => {}
        }
    }
    Ok(input)
}

fn number(w: &[&str], k: usize, what: &str, line: usize) -> Result<f64> {
    let t = w.get(k).ok_or_else(|| Error::Input(format!("line {line}: pair_coeff: {what} missing")))?;
    t.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| Error::Input(format!("line {line}: pair_coeff: {what} = '{t}' is not a number")))
}

/// The coefficients of one `pair_coeff` after its two type fields.
///
/// ```
/// use jkrdem::peer::lammps::parse::coeff;
/// let c = coeff(&"jkr 7e10 0.86212 0.17 0.05 damping tsuji tangential mindlin NULL 1.0 0.5".split(' ').collect::<Vec<_>>(), 1).unwrap();
/// assert_eq!(c.friction, 0.5);
/// assert!(coeff(&["hertz/material", "7e10", "0.9", "0.17", "tangential", "mindlin", "NULL", "1", "0.5"], 1).is_err());
/// ```
pub fn coeff(w: &[&str], line: usize) -> Result<PairCoeff> {
    let refuse = |k: &str, allowed: &str| {
        Error::Input(format!("line {line}: pair_coeff keyword '{k}' cannot be imported: allowed {allowed}"))
    };
    let mut jkr = None;
    let mut damping_model = None;
    let mut tangential = None;
    let mut rolling = None;
    let mut twisting = false;
    let mut i = 0;
    while i < w.len() {
        match w[i] {
            "jkr" => {
                jkr = Some([
                    number(w, i + 1, "jkr E", line)?,
                    number(w, i + 2, "jkr damping", line)?,
                    number(w, i + 3, "jkr nu", line)?,
                    number(w, i + 4, "jkr gamma", line)?,
                ]);
                i += 5;
            }
            "damping" => {
                let m = *w.get(i + 1).ok_or_else(|| refuse("damping", "damping tsuji or damping velocity"))?;
                match m {
                    "tsuji" | "velocity" => damping_model = Some(m),
                    other => {
                        return Err(refuse(
                            &format!("damping {other}"),
                            "damping tsuji (this model's dashpot), or velocity with 0 (undamped)",
                        ))
                    }
                }
                i += 2;
            }
            "tangential" => {
                let m = *w.get(i + 1).ok_or_else(|| refuse("tangential", "tangential mindlin"))?;
                if m != "mindlin" {
                    return Err(refuse(
                        &format!("tangential {m}"),
                        "tangential mindlin (this model's k_T = 8 G a with a displacement history)",
                    ));
                }
                let kt = match w.get(i + 2) {
                    Some(&"NULL") => None,
                    _ => Some(number(w, i + 2, "mindlin k_t", line)?),
                };
                tangential =
                    Some((kt, number(w, i + 3, "mindlin x_gamma", line)?, number(w, i + 4, "mindlin mu_s", line)?));
                i += 5;
            }
            "rolling" => match w.get(i + 1).copied() {
                Some("none") => i += 2,
                Some("sds") => {
                    rolling = Some(Sds {
                        stiffness: number(w, i + 2, "sds k_roll", line)?,
                        damping: number(w, i + 3, "sds gamma_roll", line)?,
                        friction: number(w, i + 4, "sds mu_roll", line)?,
                    });
                    i += 5;
                }
                other => {
                    return Err(refuse(&format!("rolling {}", other.unwrap_or("")), "rolling sds or rolling none"))
                }
            },
            "twisting" => match w.get(i + 1).copied() {
                Some("none") => i += 2,
                Some("marshall") => {
                    twisting = true;
                    i += 2
                }
                other => {
                    return Err(refuse(
                        &format!("twisting {}", other.unwrap_or("")),
                        "twisting marshall (this model's twisting spring) or twisting none",
                    ))
                }
            },
            "cutoff" => i += 2,
            k @ ("hooke" | "hertz" | "hertz/material" | "dmt") => {
                return Err(refuse(k, "jkr (the adhesive normal model of this tool)"));
            }
            k => return Err(refuse(k, "jkr, damping, tangential, rolling, twisting, cutoff")),
        }
    }
    let [e, d, nu, gamma] = jkr.ok_or_else(|| refuse("(no jkr)", "a jkr normal model"))?;
    if !(nu > -1.0 && nu < 0.5) || e <= 0.0 || gamma <= 0.0 {
        return Err(Error::Input(format!(
            "line {line}: pair_coeff jkr E = {e}, nu = {nu}, gamma = {gamma}: allowed E > 0, nu in (-1, 0.5), gamma > 0"
        )));
    }
    let damping = match damping_model {
        Some("tsuji") => NormalDamping::Tsuji { restitution: d },
        Some(_) => NormalDamping::Velocity { eta: d },
        None => {
            return Err(refuse(
                "(no damping: LAMMPS's default viscoelastic)",
                "damping tsuji, or velocity with 0 (viscoelastic's dashpot a m* is not this model's)",
            ))
        }
    };
    let (kt, xg, mu) = tangential
        .ok_or_else(|| refuse("(no tangential)", "tangential mindlin (LAMMPS requires a tangential model)"))?;
    // LAMMPS's NULL: 8 G* of two spheres of this (E, nu).
    let kt = kt.unwrap_or(8.0 * e / (4.0 * (2.0 - nu) * (1.0 + nu)));
    Ok(PairCoeff {
        youngs: e,
        poisson: nu,
        surface_energy: gamma,
        damping,
        tangential_stiffness: kt,
        tangential_damping: xg,
        friction: mu,
        rolling,
        twisting,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variables_and_continuations_are_followed() {
        let text = "units si\nvariable E index 7e10 # modulus\nvariable g equal 0.5*0.1\npair_style granular\npair_coeff * * jkr ${E} 0.0 0.17 ${g} damping velocity &\n  tangential mindlin NULL 1.0 0.5\n";
        let inp = read(text, Vars::default()).unwrap();
        assert_eq!(inp.units.as_deref(), Some("si"));
        assert_eq!(inp.coeffs.len(), 1);
        assert_eq!(inp.coeffs[0].line, 5);
        assert!((inp.coeffs[0].coeff.surface_energy - 0.05).abs() < 1e-16);
        let over = read(text, Vars::with(&[("E".into(), "1e9".into())])).unwrap();
        assert_eq!(over.coeffs[0].coeff.youngs, 1e9);
    }

    #[test]
    fn unknown_models_and_numbers_name_the_keyword() {
        let bad = read("pair_style granular\npair_coeff * * jkr 7e10 0.9 0.17 0.05 damping viscoelastic tangential mindlin NULL 1 0.5\n", Vars::default());
        assert!(bad.unwrap_err().to_string().contains("damping viscoelastic"));
        let nan = read("pair_style granular\npair_coeff * * jkr 7e10 x 0.17 0.05\n", Vars::default());
        assert!(nan.unwrap_err().to_string().contains("'x' is not a number"));
        let undefined = read("pair_coeff * * jkr ${E} 0 0.17 0.05\n", Vars::default());
        assert!(undefined.unwrap_err().to_string().contains("variable 'E'"));
    }
}
