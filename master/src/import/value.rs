//! Values of any FMI type, as the master reads, records and sets them: start values from a
//! system file or the command line, table inputs, recorded outputs.

use super::VarType;

/// One value of a variable (one array element).
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Float(f64),
    Int(i64),
    UInt(u64),
    Bool(bool),
    Str(String),
    Bytes(Vec<u8>),
}

/// A value that does not fit the variable's type.
#[derive(Debug, thiserror::Error)]
#[error("'{text}' is not {want}")]
pub struct ValueError {
    pub text: String,
    pub want: &'static str,
}

impl Value {
    /// The value as a number (booleans 0 or 1), for tables and plots.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Float(x) => Some(*x),
            Value::Int(i) => Some(*i as f64),
            Value::UInt(u) => Some(*u as f64),
            Value::Bool(b) => Some(*b as i32 as f64),
            Value::Str(_) | Value::Bytes(_) => None,
        }
    }

    /// A CSV cell: numbers in their shortest exact form, booleans 0/1, strings quoted, bytes
    /// in hex.
    pub fn csv(&self) -> String {
        match self {
            Value::Float(x) => format!("{x:?}"),
            Value::Int(i) => i.to_string(),
            Value::UInt(u) => u.to_string(),
            Value::Bool(b) => (*b as u8).to_string(),
            Value::Str(s) => format!("\"{}\"", s.replace('"', "\"\"")),
            Value::Bytes(b) => b.iter().map(|x| format!("{x:02x}")).collect(),
        }
    }

    /// Parses one element of type `ty` from text (`true`/`false` or 0/1 for Booleans).
    pub fn parse(ty: VarType, text: &str) -> Result<Value, ValueError> {
        let t = text.trim();
        let bad = |want| ValueError { text: t.into(), want };
        Ok(match ty {
            VarType::Float64 | VarType::Float32 => Value::Float(t.parse().map_err(|_| bad("a number"))?),
            VarType::Boolean | VarType::Clock => Value::Bool(match t {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(bad("true, false, 1 or 0")),
            }),
            VarType::String => Value::Str(text.to_string()),
            VarType::Binary => Value::Bytes(hex(t).ok_or_else(|| bad("hex bytes"))?),
            VarType::UInt8 | VarType::UInt16 | VarType::UInt32 | VarType::UInt64 => {
                Value::UInt(t.parse().map_err(|e: std::num::ParseIntError| {
                    bad(if *e.kind() == std::num::IntErrorKind::PosOverflow {
                        "a whole number up to 18446744073709551615"
                    } else {
                        "a whole number >= 0"
                    })
                })?)
            }
            _ => Value::Int(t.parse().map_err(|e: std::num::ParseIntError| {
                let overflow = matches!(e.kind(), std::num::IntErrorKind::PosOverflow | std::num::IntErrorKind::NegOverflow);
                bad(if overflow { "a whole number within +-9223372036854775807" } else { "a whole number" })
            })?),
        })
    }

    /// The value from a number (a table input): rounded to whole numbers for integer types,
    /// refused when it is not a whole number.
    pub fn from_f64(ty: VarType, x: f64) -> Result<Value, ValueError> {
        let bad = |want| ValueError { text: x.to_string(), want };
        let whole = x.is_finite() && x.fract() == 0.0;
        Ok(match ty {
            VarType::Float64 | VarType::Float32 => Value::Float(x),
            VarType::Boolean | VarType::Clock => Value::Bool(x != 0.0),
            VarType::String | VarType::Binary => return Err(bad("text (a table input is a number)")),
            VarType::UInt8 | VarType::UInt16 | VarType::UInt32 | VarType::UInt64 if whole && x >= 0.0 => Value::UInt(x as u64),
            VarType::Int8 | VarType::Int16 | VarType::Int32 | VarType::Int64 | VarType::Enumeration if whole => Value::Int(x as i64),
            _ => return Err(bad("a whole number of the variable's type")),
        })
    }

    /// Parses `text` as one value or a space-separated list (arrays).
    pub fn parse_list(ty: VarType, text: &str) -> Result<Vec<Value>, ValueError> {
        if matches!(ty, VarType::String) {
            return Ok(vec![Value::Str(text.to_string())]);
        }
        text.split_whitespace().map(|t| Value::parse(ty, t)).collect()
    }
}

fn hex(s: &str) -> Option<Vec<u8>> {
    if !s.len().is_multiple_of(2) {
        return None;
    }
    (0..s.len()).step_by(2).map(|i| u8::from_str_radix(s.get(i..i + 2)?, 16).ok()).collect()
}

/// Checks that an integer value fits the C type of `ty`, naming the value.
/// The range of an integer type and its name in errors (Enumeration: FMI 3.0's Int64; FMI
/// 2.0 narrows it to Integer when set).
pub fn int_range(ty: VarType) -> Option<(i128, i128, &'static str)> {
    Some(match ty {
        VarType::Int8 => (i8::MIN as i128, i8::MAX as i128, "an Int8 (-128..127)"),
        VarType::Int16 => (i16::MIN as i128, i16::MAX as i128, "an Int16 (-32768..32767)"),
        VarType::Int32 => (i32::MIN as i128, i32::MAX as i128, "an Int32"),
        VarType::Int64 | VarType::Enumeration => (i64::MIN as i128, i64::MAX as i128, "an Int64"),
        VarType::UInt8 => (0, u8::MAX as i128, "a UInt8 (0..255)"),
        VarType::UInt16 => (0, u16::MAX as i128, "a UInt16 (0..65535)"),
        VarType::UInt32 => (0, u32::MAX as i128, "a UInt32"),
        VarType::UInt64 => (0, u64::MAX as i128, "a UInt64"),
        _ => return None,
    })
}

impl Value {
    /// Checks that the value fits type `ty` (integers in range, whole).
    pub fn fits(&self, ty: VarType) -> Result<(), ValueError> {
        match int_range(ty) {
            Some((lo, hi, want)) => in_range(self, lo, hi, want).map(|_| ()),
            None => Ok(()),
        }
    }
}

pub(crate) fn in_range(v: &Value, lo: i128, hi: i128, want: &'static str) -> Result<i128, ValueError> {
    let bad = || ValueError { text: v.csv(), want };
    let x: i128 = match v {
        Value::Int(i) => *i as i128,
        Value::UInt(u) => *u as i128,
        Value::Bool(b) => *b as i128,
        Value::Float(f) if f.fract() == 0.0 && f.is_finite() => *f as i128,
        _ => return Err(bad()),
    };
    if x < lo || x > hi {
        return Err(bad());
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_parse_by_type_and_refuse_what_does_not_fit() {
        assert_eq!(Value::parse(VarType::Boolean, "1").unwrap(), Value::Bool(true));
        assert_eq!(Value::parse_list(VarType::Float64, "1 0 2.5").unwrap(), [Value::Float(1.0), Value::Float(0.0), Value::Float(2.5)]);
        assert_eq!(Value::parse(VarType::UInt64, "18446744073709551615").unwrap(), Value::UInt(u64::MAX));
        assert!(Value::parse(VarType::UInt8, "-1").is_err());
        assert_eq!(Value::parse(VarType::Binary, "666f6f").unwrap(), Value::Bytes(b"foo".to_vec()));
        assert!(in_range(&Value::Int(300), -128, 127, "an Int8").is_err());
        assert_eq!(Value::from_f64(VarType::Int16, 3.0).unwrap(), Value::Int(3));
        assert!(Value::from_f64(VarType::Int16, 3.5).is_err());
        assert_eq!(Value::Str("a\"b".into()).csv(), "\"a\"\"b\"");
    }
}
