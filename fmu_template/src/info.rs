//! The variable table of a model and its static description.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// Handle of a variable: its index in the table and where its values live in [`crate::Values`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VarId {
    pub index: usize,
    pub slot: usize,
    pub len: usize,
}

#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub ty: Type,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// One start value per element; empty when the variable is calculated.
    pub start: Vec<f64>,
    /// Array dimensions (FMI 3.0 arrays; FMI 2.0 gets one scalar per element). Empty: scalar.
    pub dims: Vec<usize>,
    pub unit: Option<String>,
    pub description: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    /// For a derivative: the state it is the derivative of.
    pub derivative_of: Option<usize>,
    /// Outputs and derivatives: the variables they depend on directly (inputs, states).
    pub depends_on: Vec<usize>,
    /// Initial unknowns: further dependencies at initialisation (parameters).
    pub init_depends_on: Vec<usize>,
    pub slot: usize,
}

impl Var {
    pub fn len(&self) -> usize {
        self.dims.iter().product::<usize>().max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn id(&self, index: usize) -> VarId {
        VarId { index, slot: self.slot, len: self.len() }
    }
    /// Name of element `i` in FMI 2.0 scalar form, e.g. `A[2,3]`.
    pub fn element_name(&self, i: usize) -> String {
        if self.dims.is_empty() {
            return self.name.clone();
        }
        let mut idx = vec![0usize; self.dims.len()];
        let mut r = i;
        for (k, d) in self.dims.iter().enumerate().rev() {
            idx[k] = r % d + 1;
            r /= d;
        }
        let parts: Vec<String> = idx.iter().map(|x| x.to_string()).collect();
        format!("{}[{}]", self.name, parts.join(","))
    }
}

/// Builder-style constructors: `Var::real("z").output().unit("mm")`.
impl Var {
    fn new(name: &str, ty: Type) -> Var {
        Var {
            name: name.to_string(),
            ty,
            causality: Causality::Local,
            variability: if ty == Type::Real { Variability::Continuous } else { Variability::Discrete },
            initial: None,
            start: vec![],
            dims: vec![],
            unit: None,
            description: String::new(),
            min: None,
            max: None,
            nominal: None,
            derivative_of: None,
            depends_on: vec![],
            init_depends_on: vec![],
            slot: 0,
        }
    }
    pub fn real(name: &str) -> Var {
        Var::new(name, Type::Real)
    }
    pub fn integer(name: &str) -> Var {
        Var::new(name, Type::Integer)
    }
    pub fn boolean(name: &str) -> Var {
        Var::new(name, Type::Boolean)
    }
    /// A parameter settable before initialisation only.
    pub fn fixed(mut self, start: f64) -> Var {
        self.causality = Causality::Parameter;
        self.variability = Variability::Fixed;
        self.start = vec![start];
        self
    }
    /// A parameter that may also change between steps (an event in Model Exchange).
    pub fn tunable(mut self, start: f64) -> Var {
        self.causality = Causality::Parameter;
        self.variability = Variability::Tunable;
        self.start = vec![start];
        self
    }
    pub fn array(mut self, dims: &[usize], start: Vec<f64>) -> Var {
        assert_eq!(dims.iter().product::<usize>(), start.len(), "{}: start size", self.name);
        self.dims = dims.to_vec();
        self.start = start;
        self
    }
    pub fn input(mut self, start: f64) -> Var {
        self.causality = Causality::Input;
        self.start = vec![start];
        self
    }
    pub fn output(mut self) -> Var {
        self.causality = Causality::Output;
        self.initial = Some(Initial::Calculated);
        self
    }
    pub fn discrete(mut self) -> Var {
        self.variability = Variability::Discrete;
        self
    }
    pub fn state(mut self, start: f64) -> Var {
        self.causality = Causality::Local;
        self.initial = Some(Initial::Exact);
        self.start = vec![start];
        self
    }
    pub fn derivative(mut self, of: VarId) -> Var {
        self.causality = Causality::Local;
        self.initial = Some(Initial::Calculated);
        self.derivative_of = Some(of.index);
        self
    }
    pub fn unit(mut self, u: &str) -> Var {
        if !u.is_empty() {
            self.unit = Some(u.to_string());
        }
        self
    }
    pub fn desc(mut self, d: &str) -> Var {
        self.description = d.to_string();
        self
    }
    pub fn range(mut self, min: f64, max: f64) -> Var {
        self.min = Some(min);
        self.max = Some(max);
        self
    }
    pub fn min(mut self, min: f64) -> Var {
        self.min = Some(min);
        self
    }
    pub fn nominal(mut self, n: f64) -> Var {
        self.nominal = Some(n);
        self
    }
    pub fn depends(mut self, on: &[VarId]) -> Var {
        self.depends_on = on.iter().map(|v| v.index).collect();
        self
    }
    pub fn init_depends(mut self, on: &[VarId]) -> Var {
        self.init_depends_on = on.iter().map(|v| v.index).collect();
        self
    }
}

#[derive(Clone, Debug)]
pub struct DefaultExperiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub tolerance: Option<f64>,
}

/// Static description of a model: identity, capabilities, variable table.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub name: String,
    pub description: String,
    pub version: String,
    pub vars: Vec<Var>,
    /// Continuous states, in state-vector order.
    pub states: Vec<usize>,
    /// Number of model-private slots after the variables.
    pub internal: usize,
    pub directional_derivatives: bool,
    /// Has time events in Model Exchange.
    pub time_events: bool,
    pub experiment: DefaultExperiment,
    /// HTML body of `documentation/index.html`.
    pub documentation: String,
    /// Extra data hashed into the GUID / instantiation token (e.g. the plant's size).
    pub token_salt: String,
}

impl ModelInfo {
    pub fn new(name: &str, description: &str) -> ModelInfo {
        ModelInfo {
            name: name.into(),
            description: description.into(),
            version: env!("CARGO_PKG_VERSION").into(),
            vars: vec![],
            states: vec![],
            internal: 0,
            directional_derivatives: false,
            time_events: false,
            experiment: DefaultExperiment { start: 0.0, stop: 30.0, step: 1e-3, tolerance: None },
            documentation: String::new(),
            token_salt: String::new(),
        }
    }

    /// Adds a variable and returns its handle; slots are laid out in order of addition.
    pub fn add(&mut self, mut var: Var) -> VarId {
        assert_eq!(self.internal, 0, "variables must be added before internal slots");
        var.slot = self.n_var_slots();
        if var.start.is_empty() {
            var.start = vec![0.0; var.len()];
        } else if var.start.len() == 1 && var.len() > 1 {
            var.start = vec![var.start[0]; var.len()];
        }
        let index = self.vars.len();
        let is_state = var.initial == Some(Initial::Exact) && var.causality == Causality::Local;
        self.vars.push(var);
        if is_state {
            self.states.push(index);
        }
        self.vars[index].id(index)
    }

    pub fn id(&self, name: &str) -> Option<VarId> {
        self.vars.iter().position(|v| v.name == name).map(|i| self.vars[i].id(i))
    }

    pub fn n_var_slots(&self) -> usize {
        self.vars.iter().map(|v| v.len()).sum()
    }

    /// Reserves `n` internal slots and returns the first.
    /// Must follow every `add`.
    pub fn add_internal(&mut self, n: usize) -> usize {
        let first = self.n_slots();
        self.internal += n;
        first
    }

    pub fn n_slots(&self) -> usize {
        self.n_var_slots() + self.internal
    }

    pub fn start_values(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.n_slots());
        self.write_start_values(&mut v);
        v
    }

    /// The start values into `v`, in place: a reset keeps the instance's value array where
    /// it is instead of allocating another one per run.
    pub fn write_start_values(&self, v: &mut Vec<f64>) {
        v.clear();
        for var in &self.vars {
            v.extend_from_slice(&var.start);
        }
        v.resize(self.n_slots(), 0.0);
    }

    /// Derivative variable of each state, in state order.
    pub fn derivative_of_state(&self, state: usize) -> Option<usize> {
        self.vars.iter().position(|v| v.derivative_of == Some(state))
    }

    /// GUID (FMI 2.0) and instantiation token (FMI 3.0): a hash of the variable table, so an
    /// archive whose model description does not match its binary is refused at instantiation.
    pub fn token(&self) -> String {
        let mut h1: u64 = 0xcbf29ce484222325;
        let mut h2: u64 = 0x84222325cbf29ce4;
        let mut feed = |s: &str| {
            for b in s.bytes() {
                h1 = (h1 ^ b as u64).wrapping_mul(0x100000001b3);
                h2 = (h2 ^ b as u64).wrapping_mul(0x100000001b3).rotate_left(5);
            }
        };
        feed(&self.name);
        feed(&self.version);
        feed(&self.token_salt);
        for v in &self.vars {
            feed(&format!("{}|{:?}|{:?}|{:?}|{:?}|{:?};", v.name, v.ty, v.causality, v.variability, v.dims, v.unit));
        }
        let a = format!("{h1:016x}{h2:016x}");
        format!("{{{}-{}-{}-{}-{}}}", &a[0..8], &a[8..12], &a[12..16], &a[16..20], &a[20..32])
    }
}
