//! FMI 3.0 instance on the `fmi` crate's raw bindings (its own instance type has no FMU-state
//! calls); log messages come to our callback with the sink as instance environment.

use super::log::{Sink, FMI3_LOGGER};
use super::value::{in_range, int_range, Value};
use super::{c_string, EventUpdate, FmiResult, Fmu, Kind, LoadError, Slave, StepResult, VarType};
use fmi::fmi3::binding as b;

pub struct Inst {
    lib: b::Fmi3Binding,
    hot: Hot,
    c: b::fmi3Instance,
    name: String,
    kind: Kind,
    sink: Box<Sink>,
    states: Vec<b::fmi3FMUState>,
}

// SAFETY: an instance is used by one thread at a time (the master moves, never shares, it);
// FMI 3.0 allows an instance to be called from any thread, one call at a time.
unsafe impl Send for Inst {}

type GetFloat64 = unsafe extern "C" fn(b::fmi3Instance, *const b::fmi3ValueReference, usize, *mut b::fmi3Float64, usize) -> b::fmi3Status;
type SetFloat64 = unsafe extern "C" fn(b::fmi3Instance, *const b::fmi3ValueReference, usize, *const b::fmi3Float64, usize) -> b::fmi3Status;
type DoStep = unsafe extern "C" fn(
    b::fmi3Instance,
    b::fmi3Float64,
    b::fmi3Float64,
    b::fmi3Boolean,
    *mut b::fmi3Boolean,
    *mut b::fmi3Boolean,
    *mut b::fmi3Boolean,
    *mut b::fmi3Float64,
) -> b::fmi3Status;

/// The calls of every communication step, read once at load.
type Hot = super::Hot<GetFloat64, SetFloat64, DoStep>;

impl Inst {
    pub fn new(fmu: &Fmu, id: &str, base: &str, kind: Kind, logging: bool) -> Result<Inst, LoadError> {
        let path = &fmu.path;
        // SAFETY: loading a library runs its initialisers; the binary is the FMU's own, from
        // the folder it was extracted to, and load_binary checked its header first.
        let lib = super::load_binary(fmu, id, |p| unsafe { b::Fmi3Binding::new(p) })?;
        let common = super::exports!(lib; fmi3FreeInstance, fmi3EnterInitializationMode, fmi3ExitInitializationMode, fmi3Terminate, fmi3Reset, fmi3GetFloat64, fmi3SetFloat64);
        let own: &[(&str, bool)] = match kind {
            Kind::CoSimulation => &super::exports!(lib; fmi3InstantiateCoSimulation, fmi3DoStep),
            Kind::ModelExchange => &super::exports!(lib; fmi3InstantiateModelExchange, fmi3EnterEventMode, fmi3EnterContinuousTimeMode,
                fmi3UpdateDiscreteStates, fmi3CompletedIntegratorStep, fmi3SetTime, fmi3SetContinuousStates, fmi3GetContinuousStates,
                fmi3GetContinuousStateDerivatives, fmi3GetNominalsOfContinuousStates, fmi3GetEventIndicators,
                fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators),
        };
        let functions = super::missing(&[&common[..], own].concat());
        let hot = match Hot::of(&lib.fmi3GetFloat64, &lib.fmi3SetFloat64, &lib.fmi3DoStep) {
            Some(hot) if functions.is_empty() => hot,
            _ => return Err(LoadError::MissingFunctions { path: path.clone(), binary: fmu.binary_rel(id), kind, functions }),
        };
        let name = super::unique_name(base);
        let sink = Box::new(Sink::named(&name));
        let env = sink.env();
        let cname = c_string(&name, path, "the instance name")?;
        let token = c_string(&fmu.md.token, path, "the instantiation token")?;
        let mut res = fmu.resources().display().to_string();
        if !res.ends_with('/') {
            res.push('/');
        }
        let res = c_string(&res, path, "the resource path")?;
        let (n, t, r) = (cname.as_ptr(), token.as_ptr(), res.as_ptr());
        // SAFETY: every pointer is valid for the call; the sink outlives the instance.
        let c = super::one_at_a_time(|| unsafe {
            match kind {
                Kind::CoSimulation => {
                    lib.fmi3InstantiateCoSimulation(n, t, r, false, logging, false, false, std::ptr::null(), 0, env, FMI3_LOGGER, None)
                }
                Kind::ModelExchange => lib.fmi3InstantiateModelExchange(n, t, r, false, logging, env, FMI3_LOGGER),
            }
        });
        if c.is_null() {
            let call = match kind {
                Kind::CoSimulation => "fmi3InstantiateCoSimulation",
                Kind::ModelExchange => "fmi3InstantiateModelExchange",
            };
            return Err(LoadError::Instantiate { path: path.clone(), call, messages: sink.all() });
        }
        Ok(Inst { lib, hot, c, name, kind, sink, states: vec![] })
    }

    #[inline(always)]
    fn check(&self, call: &'static str, s: b::fmi3Status) -> FmiResult<()> {
        super::checked(s == b::fmi3Status_fmi3OK || s == b::fmi3Status_fmi3Warning, &self.name, &self.sink, call, s as i32)
    }

    fn refuse(&self, call: &'static str, why: String) -> super::FmiError {
        super::arguments(&self.name, call, why)
    }

    fn state(&self, call: &'static str, id: usize) -> FmiResult<b::fmi3FMUState> {
        self.states.get(id).copied().ok_or_else(|| super::arguments(&self.name, call, format!("no FMU state {id}")))
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: the states and the instance are this library's, freed once, here.
        unsafe {
            if self.lib.fmi3FreeFMUState.is_ok() {
                for s in &mut self.states {
                    self.lib.fmi3FreeFMUState(self.c, s);
                }
            }
            // checked at load: the instance exists only when this is exported
            self.lib.fmi3FreeInstance(self.c);
        }
    }
}

impl Slave for Inst {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> Kind {
        self.kind
    }
    super::calls! {
        fn get_int(vrs: &[u32], out: &mut [i32]) => fmi3GetInt32(vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len());
        fn set_int(vrs: &[u32], v: &[i32]) => fmi3SetInt32(vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len());
        fn set_bool(vrs: &[u32], v: &[bool]) => fmi3SetBoolean(vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len());
    }
    // the ME functions are checked for ME instances only; a CS instance has no Me to call them
    super::calls! { loaded:
        fn exit_init() => fmi3ExitInitializationMode();
        fn terminate() => fmi3Terminate();
        fn reset() => fmi3Reset();
        fn set_time(t: f64) => fmi3SetTime(t);
        fn set_states(x: &[f64]) => fmi3SetContinuousStates(x.as_ptr(), x.len());
        fn get_states(x: &mut [f64]) => fmi3GetContinuousStates(x.as_mut_ptr(), x.len());
        fn get_derivatives(dx: &mut [f64]) => fmi3GetContinuousStateDerivatives(dx.as_mut_ptr(), dx.len());
        fn get_nominals(x: &mut [f64]) => fmi3GetNominalsOfContinuousStates(x.as_mut_ptr(), x.len());
        fn get_event_indicators(z: &mut [f64]) => fmi3GetEventIndicators(z.as_mut_ptr(), z.len());
        fn enter_event_mode() => fmi3EnterEventMode();
        fn enter_continuous_time_mode() => fmi3EnterContinuousTimeMode();
    }
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult<()> {
        // SAFETY: the FMU's own fmi3GetFloat64 on its live instance; each array comes with its
        // own length
        let s = unsafe { (self.hot.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        self.check("fmi3GetFloat64", s)
    }
    fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> FmiResult<()> {
        // SAFETY: as in get_real
        let s = unsafe { (self.hot.set_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) };
        self.check("fmi3SetFloat64", s)
    }
    fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()> {
        // read as bytes: an FMU that writes 2 for true must not make a Rust bool invalid
        let mut tmp = vec![0u8; out.len()];
        super::exported(&self.lib.fmi3GetBoolean, &self.name, stringify!(fmi3GetBoolean))?;
        // SAFETY: tmp holds out.len() one-byte values, the size of fmi3Boolean
        let s = unsafe { self.lib.fmi3GetBoolean(self.c, vrs.as_ptr(), vrs.len(), tmp.as_mut_ptr() as *mut b::fmi3Boolean, tmp.len()) };
        self.check("fmi3GetBoolean", s)?;
        for (o, t) in out.iter_mut().zip(tmp) {
            *o = t != 0;
        }
        Ok(())
    }
    fn enter_init(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> FmiResult<()> {
        let (td, tol, sd, st) = (tolerance.is_some(), tolerance.unwrap_or(0.0), stop.is_some(), stop.unwrap_or(0.0));
        // SAFETY: plain values
        let s = unsafe { self.lib.fmi3EnterInitializationMode(self.c, td, tol, start, sd, st) };
        self.check("fmi3EnterInitializationMode", s)
    }
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<StepResult> {
        let (mut ev, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let p = |x: &mut u8| x as *mut u8 as *mut b::fmi3Boolean;
        let Some(step) = self.hot.do_step else {
            return Err(super::not_exported(&self.name, "fmi3DoStep"));
        };
        // SAFETY: the FMU's own fmi3DoStep on its live instance; each output is a valid
        // one-byte place (read back as bytes) or an f64
        let s = unsafe { step(self.c, t, h, true, p(&mut ev), p(&mut term), p(&mut early), &mut last) };
        self.check("fmi3DoStep", s)?;
        Ok(StepResult { event_needed: ev != 0, terminate: term != 0, early_return: early != 0, last_time: last })
    }
    fn get_state(&mut self) -> FmiResult<usize> {
        let mut st: b::fmi3FMUState = std::ptr::null_mut();
        super::exported(&self.lib.fmi3GetFMUState, &self.name, stringify!(fmi3GetFMUState))?;
        // SAFETY: st is a valid place for the FMU to write its state pointer
        let s = unsafe { self.lib.fmi3GetFMUState(self.c, &mut st) };
        self.check("fmi3GetFMUState", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn set_state(&mut self, id: usize) -> FmiResult<()> {
        let st = self.state("fmi3SetFMUState", id)?;
        super::exported(&self.lib.fmi3SetFMUState, &self.name, stringify!(fmi3SetFMUState))?;
        // SAFETY: a state this instance created
        let s = unsafe { self.lib.fmi3SetFMUState(self.c, st) };
        self.check("fmi3SetFMUState", s)
    }
    fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>> {
        let st = self.state("fmi3SerializeFMUState", id)?;
        let mut n = 0usize;
        super::exported(&self.lib.fmi3SerializedFMUStateSize, &self.name, stringify!(fmi3SerializedFMUStateSize))?;
        // SAFETY: a state this instance created; n is a valid place for the size
        let s = unsafe { self.lib.fmi3SerializedFMUStateSize(self.c, st, &mut n) };
        self.check("fmi3SerializedFMUStateSize", s)?;
        let mut buf = vec![0u8; n];
        super::exported(&self.lib.fmi3SerializeFMUState, &self.name, stringify!(fmi3SerializeFMUState))?;
        // SAFETY: buf holds the n bytes the FMU asked for
        let s = unsafe { self.lib.fmi3SerializeFMUState(self.c, st, buf.as_mut_ptr(), n) };
        self.check("fmi3SerializeFMUState", s)?;
        Ok(buf)
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize> {
        let mut st: b::fmi3FMUState = std::ptr::null_mut();
        super::exported(&self.lib.fmi3DeserializeFMUState, &self.name, stringify!(fmi3DeserializeFMUState))?;
        // SAFETY: bytes holds bytes.len() bytes; st is a valid place for the new state
        let s = unsafe { self.lib.fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut st) };
        self.check("fmi3DeserializeFMUState", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn update_discrete_states(&mut self) -> FmiResult<EventUpdate> {
        let mut f = [0u8; 5];
        let mut t = 0.0;
        let [need, term, nom, val, def] = f.each_mut().map(|x| x as *mut u8 as *mut b::fmi3Boolean);
        // SAFETY: each flag is a valid one-byte place (read back as bytes), t an f64
        let s = unsafe { self.lib.fmi3UpdateDiscreteStates(self.c, need, term, nom, val, def, &mut t) };
        self.check("fmi3UpdateDiscreteStates", s)?;
        Ok(EventUpdate {
            needs_update: f[0] != 0,
            terminate: f[1] != 0,
            nominals_changed: f[2] != 0,
            values_changed: f[3] != 0,
            next_event: (f[4] != 0).then_some(t),
        })
    }
    fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)> {
        let (mut ev, mut term) = (0u8, 0u8);
        let p = |x: &mut u8| x as *mut u8 as *mut b::fmi3Boolean;
        // SAFETY: both are valid one-byte places, read back as bytes
        let s = unsafe { self.lib.fmi3CompletedIntegratorStep(self.c, true, p(&mut ev), p(&mut term)) };
        self.check("fmi3CompletedIntegratorStep", s)?;
        Ok((ev != 0, term != 0))
    }
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmiResult<()> {
        let (u, k) = ((unknowns.as_ptr(), unknowns.len()), (knowns.as_ptr(), knowns.len()));
        super::exported(&self.lib.fmi3GetDirectionalDerivative, &self.name, "fmi3GetDirectionalDerivative")?;
        // SAFETY: every array is passed with its own length, which FMI 3.0 takes separately
        let s = unsafe {
            self.lib.fmi3GetDirectionalDerivative(self.c, u.0, u.1, k.0, k.1, seed.as_ptr(), seed.len(), out.as_mut_ptr(), out.len())
        };
        self.check("fmi3GetDirectionalDerivative", s)
    }
    fn get_typed(&mut self, ty: VarType, vrs: &[u32], n: usize) -> FmiResult<Vec<Value>> {
        /// A numeric getter into a buffer of its C type, each value wrapped as a `Value`.
        macro_rules! get {
            ($f:ident, $t:ty, $wrap:expr) => {{
                let mut buf = vec![<$t>::default(); n];
                super::exported(&self.lib.$f, &self.name, stringify!($f))?;
                // SAFETY: buf has room for the n values asked for; vrs holds vrs.len() references
                let s = unsafe { self.lib.$f(self.c, vrs.as_ptr(), vrs.len(), buf.as_mut_ptr(), n) };
                self.check(stringify!($f), s)?;
                Ok(buf.into_iter().map($wrap).collect())
            }};
        }
        match ty {
            VarType::Float64 => get!(fmi3GetFloat64, f64, Value::Float),
            VarType::Float32 => get!(fmi3GetFloat32, f32, |x| Value::Float(x as f64)),
            VarType::Int8 => get!(fmi3GetInt8, i8, |x| Value::Int(x as i64)),
            VarType::Int16 => get!(fmi3GetInt16, i16, |x| Value::Int(x as i64)),
            VarType::Int32 => get!(fmi3GetInt32, i32, |x| Value::Int(x as i64)),
            VarType::Int64 | VarType::Enumeration => get!(fmi3GetInt64, i64, Value::Int),
            VarType::UInt8 => get!(fmi3GetUInt8, u8, |x| Value::UInt(x as u64)),
            VarType::UInt16 => get!(fmi3GetUInt16, u16, |x| Value::UInt(x as u64)),
            VarType::UInt32 => get!(fmi3GetUInt32, u32, |x| Value::UInt(x as u64)),
            VarType::UInt64 => get!(fmi3GetUInt64, u64, Value::UInt),
            VarType::Boolean => {
                let mut b = vec![false; n];
                self.get_bool(vrs, &mut b)?;
                Ok(b.into_iter().map(Value::Bool).collect())
            }
            VarType::String => self.get_strings(vrs, n),
            VarType::Binary => self.get_binaries(vrs, n),
            VarType::Clock => Err(self.refuse("fmi3GetClock", "clocks are not read by this master".into())),
        }
    }
    fn set_typed(&mut self, ty: VarType, vrs: &[u32], values: &[Value]) -> FmiResult<()> {
        /// A numeric setter from the values converted to its C type, each checked to fit.
        macro_rules! set {
            ($f:ident, $t:ty) => {{
                let (lo, hi, want) = int_range(ty).expect("an integer type");
                let buf = values
                    .iter()
                    .map(|v| in_range(v, lo, hi, want).map(|x| x as $t))
                    .collect::<Result<Vec<$t>, _>>()
                    .map_err(|e| self.refuse(stringify!($f), e.to_string()))?;
                super::exported(&self.lib.$f, &self.name, stringify!($f))?;
                // SAFETY: buf holds the values, vrs the references, each with its own length
                let s = unsafe { self.lib.$f(self.c, vrs.as_ptr(), vrs.len(), buf.as_ptr(), buf.len()) };
                self.check(stringify!($f), s)
            }};
        }
        let floats = || {
            values
                .iter()
                .map(|v| v.as_f64().ok_or_else(|| self.refuse("fmi3SetFloat64", format!("{v:?} is not a number"))))
                .collect::<FmiResult<Vec<f64>>>()
        };
        match ty {
            VarType::Float64 => self.set_real(vrs, &floats()?),
            VarType::Float32 => {
                let buf: Vec<f32> = floats()?.into_iter().map(|x| x as f32).collect();
                super::exported(&self.lib.fmi3SetFloat32, &self.name, stringify!(fmi3SetFloat32))?;
                // SAFETY: buf holds the values, vrs the references, each with its own length
                let s = unsafe { self.lib.fmi3SetFloat32(self.c, vrs.as_ptr(), vrs.len(), buf.as_ptr(), buf.len()) };
                self.check("fmi3SetFloat32", s)
            }
            VarType::Int8 => set!(fmi3SetInt8, i8),
            VarType::Int16 => set!(fmi3SetInt16, i16),
            VarType::Int32 => set!(fmi3SetInt32, i32),
            VarType::Int64 | VarType::Enumeration => set!(fmi3SetInt64, i64),
            VarType::UInt8 => set!(fmi3SetUInt8, u8),
            VarType::UInt16 => set!(fmi3SetUInt16, u16),
            VarType::UInt32 => set!(fmi3SetUInt32, u32),
            VarType::UInt64 => set!(fmi3SetUInt64, u64),
            VarType::Boolean => {
                let b: Vec<bool> = values.iter().map(|v| v.as_f64().is_some_and(|x| x != 0.0)).collect();
                self.set_bool(vrs, &b)
            }
            VarType::String => self.set_strings(vrs, values),
            VarType::Binary => self.set_binaries(vrs, values),
            VarType::Clock => Err(self.refuse("fmi3SetClock", "clocks are not set by this master".into())),
        }
    }
    super::calls! {
        fn enter_configuration_mode() => fmi3EnterConfigurationMode();
        fn exit_configuration_mode() => fmi3ExitConfigurationMode();
    }
    fn number_of_states(&mut self) -> FmiResult<usize> {
        let mut n = 0;
        // SAFETY: n is a valid place for the count
        let s = unsafe { self.lib.fmi3GetNumberOfContinuousStates(self.c, &mut n) };
        self.check("fmi3GetNumberOfContinuousStates", s).map(|_| n)
    }
    fn number_of_event_indicators(&mut self) -> FmiResult<usize> {
        let mut n = 0;
        // SAFETY: n is a valid place for the count
        let s = unsafe { self.lib.fmi3GetNumberOfEventIndicators(self.c, &mut n) };
        self.check("fmi3GetNumberOfEventIndicators", s).map(|_| n)
    }
    fn messages(&self) -> Vec<String> {
        self.sink.all()
    }
}

impl Inst {
    fn get_strings(&mut self, vrs: &[u32], n: usize) -> FmiResult<Vec<Value>> {
        let mut ptrs: Vec<b::fmi3String> = vec![std::ptr::null(); n];
        super::exported(&self.lib.fmi3GetString, &self.name, stringify!(fmi3GetString))?;
        // SAFETY: ptrs has room for n pointers; the FMU keeps the strings valid until its next call
        let s = unsafe { self.lib.fmi3GetString(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr(), n) };
        self.check("fmi3GetString", s)?;
        // SAFETY: each pointer is null or a NUL-terminated string the FMU just returned
        Ok(ptrs.into_iter().map(|p| Value::Str(unsafe { super::c_text(p) })).collect())
    }
    fn set_strings(&mut self, vrs: &[u32], values: &[Value]) -> FmiResult<()> {
        let owned = values
            .iter()
            .map(|v| match v {
                Value::Str(s) => {
                    std::ffi::CString::new(s.as_str()).map_err(|_| self.refuse("fmi3SetString", format!("{s:?} contains a NUL")))
                }
                other => Err(self.refuse("fmi3SetString", format!("{other:?} is not text"))),
            })
            .collect::<FmiResult<Vec<_>>>()?;
        let ptrs: Vec<b::fmi3String> = owned.iter().map(|c| c.as_ptr()).collect();
        super::exported(&self.lib.fmi3SetString, &self.name, stringify!(fmi3SetString))?;
        // SAFETY: ptrs point to the NUL-terminated strings in owned, alive for the call
        let s = unsafe { self.lib.fmi3SetString(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr(), ptrs.len()) };
        self.check("fmi3SetString", s)
    }
    fn get_binaries(&mut self, vrs: &[u32], n: usize) -> FmiResult<Vec<Value>> {
        let (mut sizes, mut ptrs): (Vec<usize>, Vec<b::fmi3Binary>) = (vec![0; n], vec![std::ptr::null(); n]);
        super::exported(&self.lib.fmi3GetBinary, &self.name, stringify!(fmi3GetBinary))?;
        // SAFETY: sizes and ptrs have room for n entries; the FMU keeps the bytes valid until its next call
        let s = unsafe { self.lib.fmi3GetBinary(self.c, vrs.as_ptr(), vrs.len(), sizes.as_mut_ptr(), ptrs.as_mut_ptr(), n) };
        self.check("fmi3GetBinary", s)?;
        let bytes = |(p, n): (b::fmi3Binary, usize)| {
            if p.is_null() {
                return vec![];
            }
            // SAFETY: the pointer holds the size the FMU reported beside it
            unsafe { std::slice::from_raw_parts(p, n) }.to_vec()
        };
        Ok(ptrs.into_iter().zip(sizes).map(|x| Value::Bytes(bytes(x))).collect())
    }
    fn set_binaries(&mut self, vrs: &[u32], values: &[Value]) -> FmiResult<()> {
        let bufs = values
            .iter()
            .map(|v| match v {
                Value::Bytes(b) => Ok(b.as_slice()),
                other => Err(self.refuse("fmi3SetBinary", format!("{other:?} is not bytes"))),
            })
            .collect::<FmiResult<Vec<&[u8]>>>()?;
        let (sizes, ptrs): (Vec<usize>, Vec<b::fmi3Binary>) = bufs.iter().map(|b| (b.len(), b.as_ptr())).unzip();
        super::exported(&self.lib.fmi3SetBinary, &self.name, stringify!(fmi3SetBinary))?;
        // SAFETY: each pointer holds the size beside it; all live for the call
        let s = unsafe { self.lib.fmi3SetBinary(self.c, vrs.as_ptr(), vrs.len(), sizes.as_ptr(), ptrs.as_ptr(), ptrs.len()) };
        self.check("fmi3SetBinary", s)
    }
}
