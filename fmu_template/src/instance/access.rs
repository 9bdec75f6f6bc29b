//! Value access: get and set by value reference, every check in one pass on the hot path and
//! the detailed refusal from a cold re-check.

use super::state::{mode_mask, Mode};
use super::{type_bit, value_ok, Instance, Ref, Status, NO_VAR, PARAMETER_BIT, SCALARS};
use crate::{Causality, Model, Type};

impl<M: Model> Instance<M> {
    /// Reads the values of `vrs` (type `ty`) into `out` as f64.
    #[inline]
    pub fn get(&mut self, fname: &str, ty: Type, vrs: &[u32], out: &mut [f64]) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Instantiated, Configuration, Initialization, Event, ContinuousTime, Step, Terminated, Error])?;
        self.refresh()?;
        // hot path: every check in one pass, the message only when one fails (cold)
        let values = &self.core.values.0;
        let scalar = type_bit(ty);
        let mut k = 0;
        for &vr in vrs {
            match self.refs.get(vr as usize) {
                // one value of a variable (every reference of FMI 2.0, FMI 3.0 scalars)
                Some(r) if r.scalar & scalar != 0 && k < out.len() => {
                    out[k] = values[r.slot as usize];
                    k += 1;
                }
                // an FMI 3.0 array
                Some(r) if r.var != NO_VAR && r.ty == ty && k + r.len as usize <= out.len() => {
                    let (slot, len) = (r.slot as usize, r.len as usize);
                    out[k..k + len].copy_from_slice(&values[slot..slot + len]);
                    k += len;
                }
                // the independent variable reads as the instance's time (importers such as
                // libcosim read every variable, as the Modelica Reference FMUs allow)
                Some(_) if vr == 0 && ty == Type::Real && k < out.len() => {
                    out[k] = self.core.time;
                    k += 1;
                }
                _ => return Err(self.get_error(fname, ty, vrs, out.len())),
            }
        }
        if k != out.len() {
            return Err(self.get_error(fname, ty, vrs, out.len()));
        }
        Ok(())
    }

    /// Why a get was refused, logged.
    #[cold]
    #[inline(never)]
    fn get_error(&self, fname: &str, ty: Type, vrs: &[u32], n: usize) -> Status {
        let mut k = 0;
        for &vr in vrs {
            if vr == 0 && ty == Type::Real && k < n {
                k += 1;
                continue;
            }
            let r = match self.entry(vr) {
                Ok(r) => r,
                Err(s) => return s,
            };
            if r.ty != ty {
                return self.wrong_type(fname, vr, r);
            }
            if k + r.len as usize > n {
                return self.fail(format!("{fname}: nValues is too small for the requested variables"));
            }
            k += r.len as usize;
        }
        self.fail(format!("{fname}: nValues = {n} but the variables hold {k} values"))
    }

    fn wrong_type(&self, fname: &str, vr: u32, r: &Ref) -> Status {
        self.fail(format!("{fname}: value reference {vr} is '{}', a {} variable", self.var(r.var as usize).name, self.type_name(r.ty)))
    }

    fn check_value(&self, r: &Ref, elem: usize, x: f64) -> Result<(), String> {
        if value_ok(r, r.ty, x) {
            return Ok(());
        }
        // the name is formatted only on failure: this runs for every value a host sets
        let var = self.var(r.var as usize);
        let why = if !x.is_finite() {
            "is not a finite number".to_string()
        } else if r.ty == Type::Integer && x.fract() != 0.0 {
            "is not an integer".to_string()
        } else if x < r.min {
            format!("is below its minimum {}", r.min)
        } else {
            format!("is above its maximum {}", r.max)
        };
        Err(format!("{} = {x} {why}", var.element_name(elem)))
    }

    /// Writes `vals` (as f64) to `vrs` of type `ty`, all or nothing.
    #[inline]
    pub fn set(&mut self, fname: &str, ty: Type, vrs: &[u32], vals: &[f64]) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Instantiated, Configuration, Initialization, Event, ContinuousTime, Step])?;
        // a refused call sets nothing (the scalar path puts back what it wrote); the message
        // comes from the cold re-check
        let mode_bit = mode_mask(&[self.core.mode]);
        // scalars (every FMI 2.0 call, most FMI 3.0 ones): one lookup and one test of the
        // reference's key per value, written at once with the old value kept, and put back
        // if a later one is refused; anything else, or anything refused, takes the general path
        if vrs.len() == vals.len() && vrs.len() <= SCALARS {
            let want = mode_bit as u32 | type_bit(ty);
            let (refs, values) = (&self.refs, &mut self.core.values.0);
            let (mut old, mut keys, mut written) = ([0.0; SCALARS], 0, 0);
            for ((&vr, &x), o) in vrs.iter().zip(vals).zip(&mut old) {
                match refs.get(vr as usize) {
                    Some(r) if r.scalar & want == want && value_ok(r, ty, x) => {
                        let v = &mut values[r.slot as usize];
                        *o = std::mem::replace(v, x);
                        keys |= r.scalar;
                        written += 1;
                    }
                    _ => break,
                }
            }
            if written == vrs.len() {
                self.needs_prepare |= keys & PARAMETER_BIT != 0;
                self.dirty = true;
                return Ok(());
            }
            // newest first: a reference given twice gets its oldest value back last
            for (&vr, &o) in vrs[..written].iter().zip(&old[..written]).rev() {
                values[refs[vr as usize].slot as usize] = o;
            }
        }
        let mut k = 0;
        for &vr in vrs {
            let ok = match self.refs.get(vr as usize) {
                // `settable` is 0 for `time` and unused references
                Some(r) if r.settable & mode_bit != 0 && r.ty == ty && k + r.len as usize <= vals.len() => {
                    let len = r.len as usize;
                    // `ty` rather than r.ty: a constant at each inlined call site
                    let in_range = if len == 1 { value_ok(r, ty, vals[k]) } else { vals[k..k + len].iter().all(|&x| value_ok(r, ty, x)) };
                    k += len;
                    in_range
                }
                _ => false,
            };
            if !ok {
                return Err(self.set_error(fname, ty, vrs, vals));
            }
        }
        if k != vals.len() {
            return Err(self.set_error(fname, ty, vrs, vals));
        }
        let (mut k, mut parameter) = (0, false);
        for &vr in vrs {
            let r = &self.refs[vr as usize];
            let (slot, len) = (r.slot as usize, r.len as usize);
            if len == 1 {
                self.core.values.0[slot] = vals[k];
            } else {
                self.core.values.0[slot..slot + len].copy_from_slice(&vals[k..k + len]);
            }
            parameter |= r.causality == Causality::Parameter;
            k += len;
        }
        self.needs_prepare |= parameter;
        self.dirty = true;
        Ok(())
    }

    /// Why a set was refused, logged.
    #[cold]
    #[inline(never)]
    fn set_error(&self, fname: &str, ty: Type, vrs: &[u32], vals: &[f64]) -> Status {
        let mode_bit = mode_mask(&[self.core.mode]);
        let mut k = 0;
        for &vr in vrs {
            let r = match self.entry(vr) {
                Ok(r) => r,
                Err(s) => return s,
            };
            let len = r.len as usize;
            if r.ty != ty {
                return self.wrong_type(fname, vr, r);
            }
            if r.settable & mode_bit == 0 {
                let var = self.var(r.var as usize);
                return self.fail(format!(
                    "{fname}: '{}' ({} {}) cannot be set in {:?} mode",
                    var.name,
                    var.variability.as_str(),
                    var.causality.as_str(),
                    self.core.mode
                ));
            }
            if k + len > vals.len() {
                return self.fail(format!("{fname}: nValues is too small for the given variables"));
            }
            for j in 0..len {
                if let Err(msg) = self.check_value(r, r.elem as usize + j, vals[k + j]) {
                    return self.fail(format!("{fname}: {msg}; nothing was set"));
                }
            }
            k += len;
        }
        self.fail(format!("{fname}: nValues = {} but the variables hold {k} values", vals.len()))
    }
}

/// `x` as a slice of f64 when `T` is f64 (the common case needs no conversion buffer).
fn as_f64<T: 'static>(x: &[T]) -> Option<&[f64]> {
    // SAFETY: T is f64, checked through its TypeId
    (std::any::TypeId::of::<T>() == std::any::TypeId::of::<f64>())
        .then(|| unsafe { std::slice::from_raw_parts(x.as_ptr() as *const f64, x.len()) })
}

fn as_f64_mut<T: 'static>(x: &mut [T]) -> Option<&mut [f64]> {
    // SAFETY: as in as_f64
    (std::any::TypeId::of::<T>() == std::any::TypeId::of::<f64>())
        .then(|| unsafe { std::slice::from_raw_parts_mut(x.as_mut_ptr() as *mut f64, x.len()) })
}

/// The getters of both standards for any C value type.
#[inline(always)]
pub fn get_values<M: Model, T: Copy + 'static>(
    i: &mut Instance<M>,
    fname: &str,
    ty: Type,
    vrs: &[u32],
    out: &mut [T],
    conv: impl Fn(f64) -> T,
) -> Result<Status, Status> {
    if let Some(o) = as_f64_mut(out) {
        return i.get(fname, ty, vrs, o).map(|_| Status::Ok);
    }
    with_scratch(out.len(), |tmp| {
        i.get(fname, ty, vrs, tmp)?;
        for (o, x) in out.iter_mut().zip(tmp.iter()) {
            *o = conv(*x);
        }
        Ok(Status::Ok)
    })
}

/// The setters of both standards for any C value type.
#[inline(always)]
pub fn set_values<M: Model, T: Copy + 'static>(
    i: &mut Instance<M>,
    fname: &str,
    ty: Type,
    vrs: &[u32],
    vals: &[T],
    conv: impl Fn(T) -> f64,
) -> Result<Status, Status> {
    if let Some(v) = as_f64(vals) {
        return i.set(fname, ty, vrs, v).map(|_| Status::Ok);
    }
    with_scratch(vals.len(), |tmp| {
        for (t, &v) in tmp.iter_mut().zip(vals) {
            *t = conv(v);
        }
        i.set(fname, ty, vrs, tmp).map(|_| Status::Ok)
    })
}

/// Runs `f` on a zeroed scratch buffer of `n` values, on the stack when small: the get/set
/// paths run several times per communication step and must not allocate.
pub fn with_scratch<R>(n: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    if n <= 16 {
        let mut buf = [0.0; 16];
        f(&mut buf[..n])
    } else {
        f(&mut vec![0.0; n])
    }
}
