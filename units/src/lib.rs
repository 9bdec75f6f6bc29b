//! Units as FMI 2.0 and 3.0 define them (`<UnitDefinitions><Unit name><BaseUnit kg m s A K
//! mol cd rad factor offset/>`): a value x in the unit is `factor * x + offset` in SI base
//! units with those exponents. Two units convert into each other when their exponents agree.
//!
//! A unit an FMU uses without defining it is read from its name, in Modelica's unit syntax
//! (as the tools that export most FMUs write them): factors joined by `.`, `*` or a space,
//! one `/` (its right side may be in parentheses), an integer exponent written after the
//! symbol (`s2`, `m-1`) or with `^` (`s^2`); SI prefixes from n to M; the symbols below
//! (`Nm` is N.m). A name that reads as none of that is unknown: it converts to nothing but
//! itself.

/// Exponents of kg, m, s, A, K, mol, cd, rad.
pub type Exponents = [i32; 8];

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub exp: Exponents,
    pub factor: f64,
    pub offset: f64,
}

/// The SI base units in the order of [`Exponents`] (the `<BaseUnit>` attribute names).
pub const BASE: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

impl Unit {
    /// The FMI `<BaseUnit>` attributes (absent ones 0, factor 1).
    pub fn from_attributes(get: &dyn Fn(&str) -> Option<String>) -> Unit {
        let mut exp = [0; 8];
        for (e, k) in exp.iter_mut().zip(BASE) {
            *e = get(k).and_then(|s| s.trim().parse().ok()).unwrap_or(0);
        }
        let num = |k: &str, d: f64| get(k).and_then(|s| s.trim().parse().ok()).unwrap_or(d);
        Unit { exp, factor: num("factor", 1.0), offset: num("offset", 0.0) }
    }

    /// The unit a name stands for in Modelica's unit syntax, if it reads as one.
    pub fn parse(name: &str) -> Option<Unit> {
        let s = name.trim();
        if s.is_empty() || s == "1" {
            return Some(Unit { exp: [0; 8], factor: 1.0, offset: 0.0 });
        }
        if let Some(u) = special(s) {
            return Some(u);
        }
        let (num, den) = match s.split_once('/') {
            Some((a, b)) => (a, Some(b.trim().trim_start_matches('(').trim_end_matches(')'))),
            None => (s, None),
        };
        let mut u = product(num)?;
        if let Some(d) = den {
            let d = product(d)?;
            u = Unit { exp: std::array::from_fn(|i| u.exp[i] - d.exp[i]), factor: u.factor / d.factor, offset: 0.0 };
        }
        Some(u)
    }

    /// The base units as a person reads them, e.g. "kg.m2.s-2".
    pub fn base(&self) -> String {
        let parts: Vec<String> = BASE
            .iter()
            .zip(self.exp)
            .filter(|(_, e)| *e != 0)
            .map(|(b, e)| if e == 1 { b.to_string() } else { format!("{b}{e}") })
            .collect();
        if parts.is_empty() {
            "1".into()
        } else {
            parts.join(".")
        }
    }

    /// `y = gain * x + bias` from this unit into `to`, None when they measure different
    /// things.
    pub fn conversion(&self, to: &Unit) -> Option<(f64, f64)> {
        (self.exp == to.exp).then(|| (self.factor / to.factor, (self.offset - to.offset) / to.factor))
    }
}

/// `y = gain * x` from unit `from` into `to`, both read as [`Unit::parse`] reads names; why
/// not when they measure different things, do not read as units, or differ by an offset (no
/// gain then).
pub fn gain(from: &str, to: &str) -> Result<f64, String> {
    let read = |u: &str| Unit::parse(u).ok_or_else(|| format!("'{u}' does not read as a unit"));
    let (a, b) = (read(from)?, read(to)?);
    match a.conversion(&b) {
        Some((g, 0.0)) => Ok(g),
        Some(_) => Err(format!("{from} and {to} differ by an offset")),
        None => Err(format!("{from} ({}) and {to} ({}) measure different things", a.base(), b.base())),
    }
}

/// Units a product of symbols does not express: offsets, "1" variants, percent.
fn special(s: &str) -> Option<Unit> {
    let u = |exp: Exponents, factor: f64, offset: f64| Some(Unit { exp, factor, offset });
    match s {
        "degC" => u([0, 0, 0, 0, 1, 0, 0, 0], 1.0, 273.15),
        "%" => u([0; 8], 0.01, 0.0),
        _ => None,
    }
}

/// Symbols without prefix: exponents and factor into SI.
fn symbol(s: &str) -> Option<(Exponents, f64)> {
    Some(match s {
        "g" => ([1, 0, 0, 0, 0, 0, 0, 0], 1e-3),
        "m" => ([0, 1, 0, 0, 0, 0, 0, 0], 1.0),
        "s" => ([0, 0, 1, 0, 0, 0, 0, 0], 1.0),
        "A" => ([0, 0, 0, 1, 0, 0, 0, 0], 1.0),
        "K" => ([0, 0, 0, 0, 1, 0, 0, 0], 1.0),
        "mol" => ([0, 0, 0, 0, 0, 1, 0, 0], 1.0),
        "cd" => ([0, 0, 0, 0, 0, 0, 1, 0], 1.0),
        "rad" => ([0, 0, 0, 0, 0, 0, 0, 1], 1.0),
        "deg" => ([0, 0, 0, 0, 0, 0, 0, 1], std::f64::consts::PI / 180.0),
        "N" => ([1, 1, -2, 0, 0, 0, 0, 0], 1.0),
        "Nm" => ([1, 2, -2, 0, 0, 0, 0, 0], 1.0),
        "J" => ([1, 2, -2, 0, 0, 0, 0, 0], 1.0),
        "W" => ([1, 2, -3, 0, 0, 0, 0, 0], 1.0),
        "Pa" => ([1, -1, -2, 0, 0, 0, 0, 0], 1.0),
        "bar" => ([1, -1, -2, 0, 0, 0, 0, 0], 1e5),
        "V" => ([1, 2, -3, -1, 0, 0, 0, 0], 1.0),
        "Hz" => ([0, 0, -1, 0, 0, 0, 0, 0], 1.0),
        "min" => ([0, 0, 1, 0, 0, 0, 0, 0], 60.0),
        "h" => ([0, 0, 1, 0, 0, 0, 0, 0], 3600.0),
        "l" | "L" => ([0, 3, 0, 0, 0, 0, 0, 0], 1e-3),
        _ => return None,
    })
}

fn prefix(c: char) -> Option<f64> {
    Some(match c {
        'n' => 1e-9,
        'u' | 'µ' => 1e-6,
        'm' => 1e-3,
        'c' => 1e-2,
        'd' => 1e-1,
        'k' => 1e3,
        'M' => 1e6,
        _ => return None,
    })
}

/// One factor: a symbol, maybe prefixed, maybe with an exponent.
fn factor(f: &str) -> Option<Unit> {
    let f = f.trim();
    let split = f.find(|c: char| c == '^' || c == '-' || c.is_ascii_digit()).unwrap_or(f.len());
    let (name, power) = f.split_at(split);
    let power: i32 = match power.trim_start_matches('^') {
        "" => 1,
        p => p.parse().ok()?,
    };
    let (exp, scale) = symbol(name).or_else(|| {
        let mut chars = name.chars();
        let p = prefix(chars.next()?)?;
        let (e, s) = symbol(chars.as_str())?;
        Some((e, s * p))
    })?;
    Some(Unit { exp: exp.map(|e| e * power), factor: scale.powi(power), offset: 0.0 })
}

fn product(s: &str) -> Option<Unit> {
    let mut u = Unit { exp: [0; 8], factor: 1.0, offset: 0.0 };
    for f in s.split(['.', '*', ' ']).filter(|f| !f.is_empty()) {
        if f == "1" {
            continue;
        }
        let x = factor(f)?;
        u = Unit { exp: std::array::from_fn(|i| u.exp[i] + x.exp[i]), factor: u.factor * x.factor, offset: 0.0 };
    }
    Some(u)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn conv(a: &str, b: &str) -> Option<(f64, f64)> {
        Unit::parse(a)?.conversion(&Unit::parse(b)?)
    }

    /// Hand-computed conversions between the spellings Modelica tools and ours use.
    #[test]
    fn names_read_as_their_units() {
        let close =
            |x: Option<(f64, f64)>, g: f64, b: f64| x.is_some_and(|(xg, xb)| (xg - g).abs() <= 1e-12 * g.abs() && (xb - b).abs() <= 1e-12);
        assert!(close(conv("m", "mm"), 1000.0, 0.0));
        assert!(close(conv("m/s2", "mm/s^2"), 1000.0, 0.0));
        assert!(close(conv("m/s^2", "mm/s2"), 1000.0, 0.0));
        assert!(close(conv("N.m", "Nm"), 1.0, 0.0));
        assert!(close(conv("N m/s", "Nm/s"), 1.0, 0.0));
        assert!(close(conv("Nm.s/mm", "N.m.s/m"), 1000.0, 0.0));
        assert!(close(conv("Nm/(mm.s)", "N.m/(m.s)"), 1000.0, 0.0));
        assert!(close(conv("mrad", "rad"), 1e-3, 0.0));
        assert!(close(conv("degC", "K"), 1.0, 273.15));
        assert!(close(conv("K", "degC"), 1.0, -273.15));
        assert!(close(conv("km/h", "m/s"), 1.0 / 3.6, 0.0));
        assert!(close(conv("1/m", "1/mm"), 1e-3, 0.0));
        assert!(close(conv("kg.m2.s-2", "J"), 1.0, 0.0));
        assert!(conv("m", "s").is_none() && conv("Nm", "N").is_none() && conv("rad", "1").is_none());
        assert!(Unit::parse("furlong").is_none() && Unit::parse("m/s/s").is_none());
        assert_eq!(Unit::parse("N.m").unwrap().base(), "kg.m2.s-2");
    }
}
