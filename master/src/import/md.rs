//! The parts of `modelDescription.xml` (FMI 1.0, 2.0 or 3.0) the master needs, read with
//! quick-xml: the interfaces, the default experiment, every variable with its type, causality,
//! variability, unit (its own or its declared type's), start value, array dimensions and
//! aliases, and the model structure (outputs and their dependencies, state derivatives,
//! event indicators).
//!
//! FMI 1.0 is read into the same terms: its one `modelIdentifier` names a Model Exchange FMU,
//! or a Co-Simulation one when `<Implementation>` is present; causality `internal` and `none`
//! are local, variability `parameter` a fixed parameter; it has no model structure, so outputs
//! are what their causality says and their dependencies are not declared.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::collections::HashMap;

/// A variable's type, in FMI 3.0's terms (FMI 2.0 Real is Float64, Integer is Int32).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Float64,
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Enumeration,
    Clock,
}

impl VarType {
    fn from_element(name: &str, fmi_version: u8) -> Option<VarType> {
        use VarType::*;
        Some(match (fmi_version, name) {
            (1 | 2, "Real") => Float64,
            (1 | 2, "Integer") => Int32,
            (1 | 2, "Boolean") => Boolean,
            (1 | 2, "String") => String,
            (1 | 2, "Enumeration") => Enumeration,
            (3, "Float64") => Float64,
            (3, "Float32") => Float32,
            (3, "Int8") => Int8,
            (3, "UInt8") => UInt8,
            (3, "Int16") => Int16,
            (3, "UInt16") => UInt16,
            (3, "Int32") => Int32,
            (3, "UInt32") => UInt32,
            (3, "Int64") => Int64,
            (3, "UInt64") => UInt64,
            (3, "Boolean") => Boolean,
            (3, "String") => String,
            (3, "Binary") => Binary,
            (3, "Enumeration") => Enumeration,
            (3, "Clock") => Clock,
            _ => return None,
        })
    }

    /// A number the master reads and writes as one (every type but String, Binary, Clock).
    pub fn is_numeric(self) -> bool {
        !matches!(self, VarType::String | VarType::Binary | VarType::Clock)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    StructuralParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    /// FMI 1.0's causality (`internal`, `none`: local); a parameter is said by its variability.
    fn parse_fmi1(s: &str) -> Option<Causality> {
        match s {
            "input" => Some(Causality::Input),
            "output" => Some(Causality::Output),
            "internal" | "none" => Some(Causality::Local),
            _ => None,
        }
    }

    fn parse(s: &str) -> Option<Causality> {
        use Causality::*;
        Some(match s {
            "parameter" => Parameter,
            "calculatedParameter" => CalculatedParameter,
            "structuralParameter" => StructuralParameter,
            "input" => Input,
            "output" => Output,
            "local" => Local,
            "independent" => Independent,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        use Causality::*;
        match self {
            Parameter => "parameter",
            CalculatedParameter => "calculatedParameter",
            StructuralParameter => "structuralParameter",
            Input => "input",
            Output => "output",
            Local => "local",
            Independent => "independent",
        }
    }
}

impl std::fmt::Display for Causality {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    /// FMI 1.0's variability (a `parameter` is set before initialisation only: fixed).
    fn parse_fmi1(s: &str) -> Option<Variability> {
        match s {
            "parameter" => Some(Variability::Fixed),
            "constant" | "discrete" | "continuous" => Variability::parse(s),
            _ => None,
        }
    }

    fn parse(s: &str) -> Option<Variability> {
        use Variability::*;
        Some(match s {
            "constant" => Constant,
            "fixed" => Fixed,
            "tunable" => Tunable,
            "discrete" => Discrete,
            "continuous" => Continuous,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        use Variability::*;
        match self {
            Constant => "constant",
            Fixed => "fixed",
            Tunable => "tunable",
            Discrete => "discrete",
            Continuous => "continuous",
        }
    }
}

impl std::fmt::Display for Variability {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One dimension of an FMI 3.0 array: a fixed size, or the value of a structural parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    Fixed(usize),
    Parameter(u32),
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: Option<String>,
    pub start: Option<String>,
    pub description: String,
    /// FMI 3.0 array dimensions (empty for scalars)
    pub dims: Vec<Dim>,
    /// number of elements with the structural parameters at their start values
    pub size: usize,
    /// the value reference of the state this variable is the derivative of
    pub derivative_of: Option<u32>,
    /// the variable this one is an alias of (FMI 3.0 `<Alias>`): same value reference
    pub alias_of: Option<String>,
    /// FMI 1.0 `alias="negatedAlias"`: the value is minus that of its value reference
    pub negated: bool,
}

impl Variable {
    /// The element names of an array variable (`A[1,2]`, row-major, 1-based) for sizes `dims`;
    /// the variable's own name for a scalar.
    pub fn element_names(&self, dims: &[usize]) -> Vec<String> {
        if dims.is_empty() {
            return vec![self.name.clone()];
        }
        let total: usize = dims.iter().product();
        (0..total)
            .map(|mut k| {
                let mut idx = vec![0; dims.len()];
                for (i, &d) in dims.iter().enumerate().rev() {
                    idx[i] = k % d.max(1) + 1;
                    k /= d.max(1);
                }
                format!("{}[{}]", self.name, idx.iter().map(usize::to_string).collect::<Vec<_>>().join(","))
            })
            .collect()
    }
}

/// The default experiment, as the model description gives it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Experiment {
    pub start: Option<f64>,
    pub stop: Option<f64>,
    pub tolerance: Option<f64>,
    pub step: Option<f64>,
}

/// Why a model description could not be read.
#[derive(Debug, thiserror::Error)]
pub enum MdError {
    #[error("XML error at byte {position}: {message}")]
    Xml { position: u64, message: String },
    #[error("not UTF-8 text: {0}")]
    Utf8(#[from] std::str::Utf8Error),
    #[error("no <fmiModelDescription> element")]
    NoRoot,
    #[error("fmiVersion '{0}' is not supported (1.0, 2.0 or 3.0)")]
    Version(String),
    #[error("<{element}> has no {attribute}")]
    Missing { element: String, attribute: &'static str },
    #[error("<{element}> {attribute} = '{value}' is not valid")]
    Bad { element: String, attribute: &'static str, value: String },
    #[error("{variable}: <Dimension> needs a start or a valueReference")]
    Dimension { variable: String },
    #[error("{0} names variable index {1}, which does not exist")]
    Index(&'static str, usize),
    #[error("<{element}> modelIdentifier = '{value}' is not a plain C identifier (letters, digits, '_'); it names the FMU's binary")]
    Identifier { element: String, value: String },
    #[error("{what} {value} is used twice")]
    Duplicate { what: &'static str, value: String },
    #[error("<ModelStructure> names value reference {0}, which no variable has")]
    UnknownReference(u32),
    #[error("{what}: {n} is more than the {limit} values --max-model-description-mb allows (8 bytes each); raise it if it is meant to")]
    TooMany { what: String, n: u128, limit: usize },
    #[error("<{element}> has the attribute {attribute} twice")]
    TwiceAttribute { element: String, attribute: String },
    #[error("{variable}: a <Dimension> names value reference {vr}, which no variable has")]
    DimensionReference { variable: String, vr: u32 },
    #[error("{variable}: its dimension '{parameter}' has the start value '{start}', which is not a size (a whole number from 0)")]
    DimensionStart { variable: String, parameter: String, start: String },
    #[error("the model description declares neither CoSimulation nor ModelExchange")]
    NoInterface,
    #[error("this FMU supports only FMI 3.0 Scheduled Execution (clocks), which this master does not run; it needs Co-Simulation or Model Exchange")]
    ScheduledExecutionOnly,
}

#[derive(Clone, Debug, Default)]
pub struct ModelDescription {
    pub fmi_version: u8,
    /// the `<UnitDefinitions>` with a `<BaseUnit>`, by name
    pub units: HashMap<String, super::units::Unit>,
    pub model_name: String,
    pub token: String,
    pub cs_identifier: Option<String>,
    pub me_identifier: Option<String>,
    pub can_get_set_state: bool,
    /// ME: the FMU needs completedIntegratorStep after every integrator step
    pub needs_completed_integrator_step: bool,
    /// ME: the FMU provides directional derivatives (FMI 2.0 and 3.0)
    pub me_directional_derivatives: bool,
    pub variables: Vec<Variable>,
    /// value references of the state derivatives, in the model structure's order
    pub derivatives: Vec<u32>,
    /// value references of the event indicators (FMI 3.0; FMI 2.0 has only their number)
    pub event_indicator_vrs: Vec<u32>,
    /// continuous states and event indicators with the structural parameters at their start
    pub n_states: usize,
    pub n_event_indicators: usize,
    pub experiment: Experiment,
    /// Per output value reference: the value references it depends on directly (`None`:
    /// not declared, which means "depends on everything").
    pub output_deps: Vec<(u32, Option<Vec<u32>>)>,
}

/// The values a count or an array read from a model description may have at most: as many
/// 8-byte values as the model description may have bytes (`--max-model-description-mb`).
pub fn max_values() -> usize {
    (super::archive::max_model_description() / 8) as usize
}

/// A start tag's attributes by name.
struct Attrs {
    element: String,
    map: HashMap<String, String>,
}

impl Attrs {
    fn read(e: &BytesStart) -> Result<Attrs, MdError> {
        let element = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        let mut map = HashMap::new();
        // duplicates found here, by name (the reader's own check says only "at byte 0")
        for a in e.attributes().with_checks(false) {
            let a = a.map_err(|x| MdError::Xml { position: 0, message: format!("<{element}>: bad attribute: {x}") })?;
            let k = String::from_utf8_lossy(a.key.as_ref()).into_owned();
            let v = a.unescape_value().map_err(|x| MdError::Xml { position: 0, message: format!("<{element}> {k}: {x}") })?;
            if map.insert(k.clone(), v.into_owned()).is_some() {
                let name = map.get("name").map(|n| format!(" '{n}'")).unwrap_or_default();
                return Err(MdError::TwiceAttribute { element: format!("{element}{name}"), attribute: k });
            }
        }
        Ok(Attrs { element, map })
    }

    fn get(&self, k: &str) -> Option<String> {
        self.map.get(k).cloned()
    }

    fn need(&self, k: &'static str) -> Result<String, MdError> {
        self.get(k).ok_or_else(|| MdError::Missing { element: self.element.clone(), attribute: k })
    }

    fn parsed<T: std::str::FromStr>(&self, k: &'static str) -> Result<T, MdError> {
        let v = self.need(k)?;
        v.parse().map_err(|_| MdError::Bad { element: self.element.clone(), attribute: k, value: v })
    }

    /// A finite number, None when absent; anything else refused by name (`stepSize="0x10"`
    /// used to be dropped without a word).
    fn finite(&self, k: &'static str) -> Result<Option<f64>, MdError> {
        let Some(v) = self.get(k) else { return Ok(None) };
        match v.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(MdError::Bad { element: self.element.clone(), attribute: k, value: v }),
        }
    }
}

/// FMI 2.0 index-based references, resolved to value references once every variable is read.
#[derive(Default)]
struct Fmi2Refs {
    outputs: Vec<(usize, Option<Vec<usize>>)>,
    derivatives: Vec<usize>,
    /// (variable position, index of the state it is the derivative of)
    derivative_of: Vec<(usize, usize)>,
}

/// What the reader is inside of.
#[derive(Default)]
struct Parse {
    md: ModelDescription,
    current: Option<Variable>,
    in_structure: bool,
    in_variables: bool,
    section: String,
    /// the type definition being read (FMI 2.0 `<SimpleType>`) and the units by type name
    simple_type: Option<String>,
    type_units: HashMap<String, String>,
    declared: Vec<Option<String>>,
    /// the FMI 3.0 aliases of the variable being read, pushed after it
    aliases: Vec<Variable>,
    fmi2: Fmi2Refs,
    /// the `<Unit>` of `<UnitDefinitions>` being read
    unit: Option<String>,
    saw_root: bool,
    scheduled_execution: bool,
    /// FMI 1.0: the root's modelIdentifier, and whether `<Implementation>` (Co-Simulation) is there
    fmi1_identifier: Option<String>,
    implementation: bool,
}

impl ModelDescription {
    pub fn parse_bytes(xml: &[u8]) -> Result<ModelDescription, MdError> {
        ModelDescription::parse(std::str::from_utf8(xml)?)
    }

    pub fn parse(xml: &str) -> Result<ModelDescription, MdError> {
        let mut r = Reader::from_str(xml);
        let mut p = Parse::default();
        loop {
            let ev = r.read_event().map_err(|e| MdError::Xml { position: r.buffer_position(), message: e.to_string() })?;
            match &ev {
                Event::Start(e) => p.start(e, false)?,
                Event::Empty(e) => p.start(e, true)?,
                Event::End(e) => p.end(std::str::from_utf8(e.name().as_ref()).unwrap_or("")),
                Event::Eof => break,
                _ => {}
            }
        }
        p.finish()
    }

    /// A unit by name: its definition here, else as its name reads ([`super::units`]).
    pub fn unit(&self, name: &str) -> Option<super::units::Unit> {
        self.units.get(name).copied().or_else(|| super::units::Unit::parse(name))
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The (first) variable with value reference `vr`.
    pub fn by_vr(&self, vr: u32) -> Option<&Variable> {
        self.variables.iter().find(|v| v.vr == vr && v.alias_of.is_none())
    }

    /// The continuous states the model structure names, in the state vector's order: each
    /// state's variable with its derivative's value reference (none in FMI 1.0).
    pub fn states(&self) -> Vec<(&Variable, u32)> {
        self.derivatives.iter().filter_map(|&d| Some((self.by_vr(self.by_vr(d)?.derivative_of?)?, d))).collect()
    }

    /// Does output `vr` depend directly on an input (an algebraic path through the FMU)?
    /// `Some(true/false)` when the model structure says so, `None` when it does not say.
    pub fn feedthrough(&self, vr: u32) -> Option<bool> {
        let is_input = |r: &u32| self.variables.iter().any(|v| v.vr == *r && v.causality == Causality::Input);
        match self.output_deps.iter().find(|(o, _)| *o == vr) {
            Some((_, Some(deps))) => Some(deps.iter().any(is_input)),
            _ if !self.variables.iter().any(|v| v.causality == Causality::Input) => Some(false),
            _ => None,
        }
    }

    /// The sizes of `v`'s dimensions when structural parameter `vr` has value `param(vr)`.
    pub fn dims_of(&self, v: &Variable, param: &dyn Fn(u32) -> Option<usize>) -> Vec<usize> {
        v.dims
            .iter()
            .map(|d| match *d {
                Dim::Fixed(n) => n,
                Dim::Parameter(vr) => param(vr).or_else(|| self.start_size(vr)).unwrap_or(1),
            })
            .collect()
    }

    /// A structural parameter's start value as a size.
    fn start_size(&self, vr: u32) -> Option<usize> {
        self.by_vr(vr)?.start.as_ref()?.trim().parse().ok()
    }

    /// The number of elements of `v` with the structural parameters at their start values,
    /// each dimension naming a variable with a whole start value, the product bounded by
    /// [`max_values`] (a size read from a file is bounded before memory is taken for it).
    fn checked_size(&self, v: &Variable) -> Result<usize, MdError> {
        let mut n: u128 = 1;
        for d in &v.dims {
            let k = match *d {
                Dim::Fixed(k) => k,
                Dim::Parameter(vr) => {
                    let p = self.by_vr(vr).ok_or(MdError::DimensionReference { variable: v.name.clone(), vr })?;
                    let start = p.start.clone().unwrap_or_default();
                    start.trim().parse().map_err(|_| MdError::DimensionStart {
                        variable: v.name.clone(),
                        parameter: p.name.clone(),
                        start,
                    })?
                }
            };
            n = n.saturating_mul(k as u128);
        }
        let limit = max_values();
        if n > limit as u128 {
            return Err(MdError::TooMany { what: format!("elements of '{}'", v.name), n, limit });
        }
        Ok(n as usize)
    }
}

impl Parse {
    fn start(&mut self, e: &BytesStart, empty: bool) -> Result<(), MdError> {
        let a = Attrs::read(e)?;
        match a.element.as_str() {
            "fmiModelDescription" => self.root(&a)?,
            "CoSimulation" | "ModelExchange" => self.interface(&a)?,
            "ScheduledExecution" => self.scheduled_execution = true,
            "DefaultExperiment" => {
                let x = &mut self.md.experiment;
                (x.start, x.stop, x.tolerance, x.step) =
                    (a.finite("startTime")?, a.finite("stopTime")?, a.finite("tolerance")?, a.finite("stepSize")?);
            }
            "ModelVariables" => self.in_variables = true,
            "ModelStructure" => self.in_structure = true,
            "SimpleType" => self.simple_type = a.get("name"),
            "Type" if self.md.fmi_version == 1 => self.simple_type = a.get("name"),
            "Implementation" if self.md.fmi_version == 1 => self.implementation = true,
            "Unit" if !self.in_variables => self.unit = a.get("name"),
            "BaseUnit" => {
                if let Some(name) = self.unit.clone() {
                    self.md.units.insert(name, super::units::Unit::from_attributes(&|k| a.get(k)));
                }
            }
            name if self.in_structure => self.structure(name, &a)?,
            "ScalarVariable" => {
                self.current = Some(variable(&a, self.md.fmi_version)?);
                self.declared.push(None);
                if empty {
                    self.push_current();
                }
            }
            "Dimension" => {
                if let Some(v) = self.current.as_mut() {
                    let bad = |attribute, value: String| MdError::Bad { element: format!("Dimension of '{}'", v.name), attribute, value };
                    let d = match (a.get("start"), a.get("valueReference")) {
                        (Some(s), _) => Dim::Fixed(s.trim().parse().map_err(|_| bad("start", s))?),
                        (None, Some(r)) => Dim::Parameter(r.trim().parse().map_err(|_| bad("valueReference", r))?),
                        _ => return Err(MdError::Dimension { variable: v.name.clone() }),
                    };
                    v.dims.push(d);
                }
            }
            "Alias" if self.md.fmi_version == 3 => {
                if let Some(v) = &self.current {
                    let alias = Variable { name: a.need("name")?, alias_of: Some(v.name.clone()), ..v.clone() };
                    self.aliases.push(alias);
                }
            }
            n => self.type_element(n, &a, empty)?,
        }
        Ok(())
    }

    /// A type element: FMI 2.0's inside `<ScalarVariable>` or `<SimpleType>`, FMI 3.0's
    /// variables or type definitions (`Float64Type`).
    fn type_element(&mut self, n: &str, a: &Attrs, empty: bool) -> Result<(), MdError> {
        if let Some(t) = n.strip_suffix("Type").filter(|_| self.md.fmi_version == 3) {
            if VarType::from_element(t, 3).is_some() {
                if let (Some(name), Some(unit)) = (a.get("name"), a.get("unit")) {
                    self.type_units.insert(name, unit);
                }
            }
            return Ok(());
        }
        if let Some(t) = n.strip_suffix("Type").filter(|_| self.md.fmi_version == 1 && self.current.is_none()) {
            if let (Some(name), Some(unit), Some(_)) = (self.simple_type.clone(), a.get("unit"), VarType::from_element(t, 1)) {
                self.type_units.insert(name, unit);
            }
            return Ok(());
        }
        let Some(ty) = VarType::from_element(n, self.md.fmi_version) else { return Ok(()) };
        if self.md.fmi_version <= 2 {
            if let Some(t) = self.simple_type.as_ref().filter(|_| self.current.is_none()) {
                if let Some(unit) = a.get("unit") {
                    self.type_units.insert(t.clone(), unit);
                }
                return Ok(());
            }
            if let Some(v) = self.current.as_mut() {
                (v.ty, v.unit, v.start) = (ty, a.get("unit"), a.get("start"));
                if let Some(d) = a.get("derivative").and_then(|s| s.parse().ok()) {
                    self.fmi2.derivative_of.push((self.md.variables.len(), d));
                }
                *self.declared.last_mut().expect("pushed with the variable") = a.get("declaredType");
            }
            return Ok(());
        }
        if !self.in_variables {
            return Ok(());
        }
        let mut v = variable(a, 3)?;
        (v.ty, v.unit, v.start) = (ty, a.get("unit"), a.get("start"));
        v.derivative_of = a.get("derivative").and_then(|s| s.parse().ok());
        self.current = Some(v);
        self.declared.push(a.get("declaredType"));
        if empty {
            self.push_current();
        }
        Ok(())
    }

    fn structure(&mut self, name: &str, a: &Attrs) -> Result<(), MdError> {
        match name {
            "Outputs" | "Derivatives" | "InitialUnknowns" | "DiscreteStates" => self.section = name.into(),
            "Unknown" if self.section == "Outputs" => self.fmi2.outputs.push((a.parsed("index")?, deps(a)?)),
            "Unknown" if self.section == "Derivatives" => self.fmi2.derivatives.push(a.parsed("index")?),
            "Output" => {
                let vr: u32 = a.parsed("valueReference")?;
                self.md.output_deps.push((vr, deps(a)?));
            }
            "ContinuousStateDerivative" => self.md.derivatives.push(a.parsed("valueReference")?),
            "EventIndicator" => self.md.event_indicator_vrs.push(a.parsed("valueReference")?),
            _ => {}
        }
        Ok(())
    }

    fn root(&mut self, a: &Attrs) -> Result<(), MdError> {
        self.saw_root = true;
        let ver = a.need("fmiVersion")?;
        self.md.fmi_version = if ver == "1.0" {
            1
        } else if ver.starts_with("2.") {
            2
        } else if ver.starts_with("3.") {
            3
        } else {
            return Err(MdError::Version(ver));
        };
        self.md.model_name = a.get("modelName").unwrap_or_default();
        self.md.token = a
            .get("guid")
            .or(a.get("instantiationToken"))
            .ok_or(MdError::Missing { element: a.element.clone(), attribute: "guid / instantiationToken" })?;
        let count = |k: &'static str| match a.get(k) {
            None => Ok(0),
            Some(v) => v.parse().map_err(|_| MdError::Bad { element: a.element.clone(), attribute: k, value: v }),
        };
        if self.md.fmi_version <= 2 {
            self.md.n_event_indicators = count("numberOfEventIndicators")?;
        }
        if self.md.fmi_version == 1 {
            self.md.n_states = count("numberOfContinuousStates")?;
            self.fmi1_identifier = Some(plain_identifier(&a.element, a.need("modelIdentifier")?)?);
        }
        Ok(())
    }

    fn interface(&mut self, a: &Attrs) -> Result<(), MdError> {
        let id = plain_identifier(&a.element, a.need("modelIdentifier")?)?;
        let key = if self.md.fmi_version == 2 { "canGetAndSetFMUstate" } else { "canGetAndSetFMUState" };
        if a.element == "CoSimulation" {
            self.md.cs_identifier = Some(id);
        } else {
            self.md.me_identifier = Some(id);
            let flag = |k: &str| a.get(k).as_deref() == Some("true");
            self.md.needs_completed_integrator_step =
                if self.md.fmi_version == 2 { !flag("completedIntegratorStepNotNeeded") } else { flag("needsCompletedIntegratorStep") };
            self.md.me_directional_derivatives = flag("providesDirectionalDerivative") || flag("providesDirectionalDerivatives");
        }
        self.md.can_get_set_state |= a.get(key).as_deref() == Some("true");
        Ok(())
    }

    fn end(&mut self, name: &str) {
        let v3_type = self.md.fmi_version == 3 && VarType::from_element(name, 3).is_some();
        if name == "ScalarVariable" || (v3_type && self.in_variables && !self.in_structure) {
            self.push_current();
        }
        match name {
            "ModelStructure" => self.in_structure = false,
            "ModelVariables" => self.in_variables = false,
            "SimpleType" | "Type" => self.simple_type = None,
            "Unit" => self.unit = None,
            _ => {}
        }
    }

    fn push_current(&mut self) {
        if let Some(v) = self.current.take() {
            self.md.variables.push(v);
            let declared = self.declared.last().cloned().flatten();
            for mut alias in std::mem::take(&mut self.aliases) {
                // an alias shares the value, so also the type and unit of its variable
                (alias.ty, alias.unit, alias.start, alias.dims, alias.derivative_of) = {
                    let v = self.md.variables.last().expect("just pushed");
                    (v.ty, v.unit.clone(), v.start.clone(), v.dims.clone(), v.derivative_of)
                };
                self.md.variables.push(alias);
                self.declared.push(declared.clone());
            }
        }
    }

    fn finish(mut self) -> Result<ModelDescription, MdError> {
        if !self.saw_root {
            return Err(MdError::NoRoot);
        }
        if let Some(id) = self.fmi1_identifier.take() {
            // FMI 1.0: one interface per FMU, and every ME integrator step is reported
            if self.implementation {
                self.md.cs_identifier = Some(id);
            } else {
                self.md.me_identifier = Some(id);
                self.md.needs_completed_integrator_step = true;
            }
            self.resolve_negated();
        }
        if self.md.cs_identifier.is_none() && self.md.me_identifier.is_none() {
            return Err(if self.scheduled_execution { MdError::ScheduledExecutionOnly } else { MdError::NoInterface });
        }
        for (v, declared) in self.md.variables.iter_mut().zip(&self.declared) {
            if v.unit.is_none() {
                v.unit = declared.as_ref().and_then(|t| self.type_units.get(t).cloned());
            }
        }
        if self.md.fmi_version == 2 {
            self.resolve_fmi2()?;
        }
        check_unique(&self.md)?;
        let md = &mut self.md;
        let sizes = md.variables.iter().map(|v| md.checked_size(v)).collect::<Result<Vec<usize>, _>>()?;
        for (v, n) in md.variables.iter_mut().zip(sizes) {
            v.size = n;
        }
        if md.fmi_version == 3 {
            let size = |vr: u32| md.by_vr(vr).map_or(1, |v| v.size);
            let (nx, nz) = (md.derivatives.iter().map(|&d| size(d)).sum(), md.event_indicator_vrs.iter().map(|&z| size(z)).sum());
            (md.n_states, md.n_event_indicators) = (nx, nz);
        }
        let limit = max_values();
        for (what, n) in [("continuous states", md.n_states), ("event indicators", md.n_event_indicators)] {
            if n > limit {
                return Err(MdError::TooMany { what: what.into(), n: n as u128, limit });
            }
        }
        Ok(self.md)
    }

    /// An FMI 1.0 negated alias names the variable of its value reference and type.
    fn resolve_negated(&mut self) {
        let vars = &self.md.variables;
        let base: Vec<Option<String>> = vars
            .iter()
            .map(|v| v.negated.then(|| vars.iter().find(|b| !b.negated && b.vr == v.vr && b.ty == v.ty)).flatten().map(|b| b.name.clone()))
            .collect();
        for (v, b) in self.md.variables.iter_mut().zip(base) {
            if b.is_some() {
                v.alias_of = b;
            }
        }
    }

    /// FMI 2.0 names outputs, derivatives and derivative targets by 1-based variable index.
    fn resolve_fmi2(&mut self) -> Result<(), MdError> {
        let md = &mut self.md;
        let vrs: Vec<u32> = md.variables.iter().map(|v| v.vr).collect();
        let vr_of = |what: &'static str, i: usize| vrs.get(i.wrapping_sub(1)).copied().ok_or(MdError::Index(what, i));
        for (idx, deps) in std::mem::take(&mut self.fmi2.outputs) {
            let vr = vr_of("<Outputs>", idx)?;
            let deps = deps.map(|d| d.into_iter().map(|i| vr_of("<Outputs> dependencies", i)).collect::<Result<_, _>>()).transpose()?;
            md.output_deps.push((vr, deps));
        }
        md.derivatives = self.fmi2.derivatives.iter().map(|&i| vr_of("<Derivatives>", i)).collect::<Result<_, _>>()?;
        md.n_states = md.derivatives.len();
        for &(pos, state) in &self.fmi2.derivative_of {
            md.variables[pos].derivative_of = Some(vr_of("a derivative attribute", state)?);
        }
        Ok(())
    }
}

/// The modelIdentifier of `element`: it names the binary, so anything but a C identifier
/// could reach outside the archive.
fn plain_identifier(element: &str, id: String) -> Result<String, MdError> {
    let mut chars = id.chars();
    let plain = chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if plain {
        Ok(id)
    } else {
        Err(MdError::Identifier { element: element.into(), value: id })
    }
}

/// Names are unique; FMI 3.0 value references are unique (aliases are `<Alias>` elements);
/// an FMI 2.0 alias set (one value reference and type) has at most one input; FMI 3.0
/// model-structure references name variables that exist.
fn check_unique(md: &ModelDescription) -> Result<(), MdError> {
    let mut names: Vec<&str> = md.variables.iter().map(|v| v.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(MdError::Duplicate { what: "variable name", value: w[0].into() });
    }
    let own: Vec<&Variable> = md.variables.iter().filter(|v| v.alias_of.is_none()).collect();
    let mut keys: Vec<(u32, VarType, bool, &str)> =
        own.iter().map(|v| (v.vr, v.ty, v.causality == Causality::Input, v.name.as_str())).collect();
    keys.sort_unstable_by_key(|k| (k.0, k.1 as u8, !k.2));
    for w in keys.windows(2) {
        let same_type = w[0].0 == w[1].0 && w[0].1 == w[1].1;
        if md.fmi_version == 3 && w[0].0 == w[1].0 {
            return Err(MdError::Duplicate { what: "value reference", value: format!("{} ({} and {})", w[0].0, w[0].3, w[1].3) });
        }
        if same_type && w[0].2 && w[1].2 {
            return Err(MdError::Duplicate {
                what: "value reference of two inputs",
                value: format!("{} ({} and {})", w[0].0, w[0].3, w[1].3),
            });
        }
    }
    if md.fmi_version == 3 {
        let known = |vr: &u32| own.iter().any(|v| v.vr == *vr);
        for (o, deps) in &md.output_deps {
            if let Some(bad) = std::iter::once(o).chain(deps.iter().flatten()).find(|r| !known(r)) {
                return Err(MdError::UnknownReference(*bad));
            }
        }
    }
    Ok(())
}

/// The `dependencies` list of a model-structure entry (`None` when absent).
fn deps<T: std::str::FromStr>(a: &Attrs) -> Result<Option<Vec<T>>, MdError> {
    let Some(d) = a.get("dependencies") else { return Ok(None) };
    let bad = |x: &str| MdError::Bad { element: a.element.clone(), attribute: "dependencies", value: x.into() };
    d.split_whitespace().map(|x| x.parse().map_err(|_| bad(x))).collect::<Result<Vec<T>, _>>().map(Some)
}

/// An enumerated attribute of variable `name`, `default` when absent.
fn enumerated<T>(a: &Attrs, name: &str, attr: &'static str, parse: fn(&str) -> Option<T>, default: T) -> Result<T, MdError> {
    match a.get(attr) {
        None => Ok(default),
        Some(s) => parse(&s).ok_or(MdError::Bad { element: format!("{} '{name}'", a.element), attribute: attr, value: s }),
    }
}

fn variable(a: &Attrs, fmi_version: u8) -> Result<Variable, MdError> {
    let name = a.need("name")?;
    let vr = a.parsed("valueReference")?;
    let (mut causality, variability, negated) = if fmi_version == 1 {
        let c = enumerated(a, &name, "causality", Causality::parse_fmi1, Causality::Local)?;
        let negated = enumerated(a, &name, "alias", |s| ["noAlias", "alias", "negatedAlias"].iter().position(|&k| k == s), 0)? == 2;
        (c, enumerated(a, &name, "variability", Variability::parse_fmi1, Variability::Continuous)?, negated)
    } else {
        let c = enumerated(a, &name, "causality", Causality::parse, Causality::Local)?;
        (c, enumerated(a, &name, "variability", Variability::parse, Variability::Continuous)?, false)
    };
    if fmi_version == 1 && causality == Causality::Local && variability == Variability::Fixed {
        causality = Causality::Parameter;
    }
    if negated {
        // never an input, output or parameter of its own: its value reference's variable is
        causality = Causality::Local;
    }
    Ok(Variable {
        vr,
        ty: VarType::Float64,
        causality,
        variability,
        unit: None,
        start: None,
        description: a.get("description").unwrap_or_default(),
        dims: vec![],
        size: 1,
        derivative_of: None,
        alias_of: None,
        negated,
        name,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmi2_outputs_and_their_dependencies_resolve_to_value_references() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
          <CoSimulation modelIdentifier="m"/>
          <TypeDefinitions><SimpleType name="Len"><Real unit="m"/></SimpleType></TypeDefinitions>
          <ModelVariables>
            <ScalarVariable name="u" valueReference="7" causality="input"><Real start="0"/></ScalarVariable>
            <ScalarVariable name="y" valueReference="9" causality="output"><Real declaredType="Len"/></ScalarVariable>
            <ScalarVariable name="der(y)" valueReference="3"><Real derivative="2"/></ScalarVariable>
          </ModelVariables>
          <ModelStructure><Outputs><Unknown index="2" dependencies="1"/></Outputs><Derivatives><Unknown index="3"/></Derivatives></ModelStructure>
        </fmiModelDescription>"#;
        let md = ModelDescription::parse(xml).unwrap();
        assert_eq!(md.variables.len(), 3);
        assert_eq!(md.variable("y").unwrap().unit.as_deref(), Some("m"));
        assert_eq!(md.output_deps, vec![(9, Some(vec![7]))]);
        assert_eq!(md.feedthrough(9), Some(true));
        assert_eq!((md.derivatives.clone(), md.n_states), (vec![3], 1));
        assert_eq!(md.variable("der(y)").unwrap().derivative_of, Some(9));
    }

    #[test]
    fn fmi3_arrays_aliases_and_declared_units() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
          <ModelExchange modelIdentifier="m" needsCompletedIntegratorStep="true"/>
          <TypeDefinitions><Float64Type name="Position" unit="m"/></TypeDefinitions>
          <DefaultExperiment startTime="1e-5" stopTime="2" tolerance="1e-4"/>
          <ModelVariables>
            <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="tunable" start="2"/>
            <Float64 name="x" valueReference="2" declaredType="Position"><Dimension valueReference="1"/><Alias name="x_alias"/></Float64>
            <Float64 name="der(x)" valueReference="3" derivative="2"><Dimension valueReference="1"/></Float64>
            <Float64 name="A" valueReference="4" causality="parameter" variability="fixed" start="1 2 3 4 5 6"><Dimension start="2"/><Dimension start="3"/></Float64>
          </ModelVariables>
          <ModelStructure><ContinuousStateDerivative valueReference="3"/><EventIndicator valueReference="2"/></ModelStructure>
        </fmiModelDescription>"#;
        let md = ModelDescription::parse(xml).unwrap();
        let names: Vec<&str> = md.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["n", "x", "x_alias", "der(x)", "A"]);
        let x = md.variable("x").unwrap();
        assert_eq!((x.size, x.unit.as_deref(), x.dims.clone()), (2, Some("m"), vec![Dim::Parameter(1)]));
        assert_eq!(md.variable("x_alias").unwrap().alias_of.as_deref(), Some("x"));
        assert_eq!((md.n_states, md.n_event_indicators), (2, 2));
        assert_eq!(md.dims_of(x, &|vr| (vr == 1).then_some(5)), vec![5]);
        let a = md.variable("A").unwrap();
        assert_eq!(a.element_names(&[2, 3])[..4], ["A[1,1]", "A[1,2]", "A[1,3]", "A[2,1]"]);
        assert_eq!(md.experiment, Experiment { start: Some(1e-5), stop: Some(2.0), tolerance: Some(1e-4), step: None });
        assert!(md.needs_completed_integrator_step);
    }

    /// FMI 1.0 in the 2.0 terms: Co-Simulation by `<Implementation>`, Model Exchange
    /// otherwise; internal parameters are parameters; units of declared types; a negated
    /// alias is local and names its variable.
    #[test]
    fn fmi1_reads_into_the_same_terms() {
        let vars = r#"<TypeDefinitions><Type name="Modelica.SIunits.Length"><RealType quantity="Length" unit="m"/></Type></TypeDefinitions>
          <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-6"/>
          <ModelVariables>
            <ScalarVariable name="h" valueReference="1" causality="output"><Real declaredType="Modelica.SIunits.Length" start="1"/></ScalarVariable>
            <ScalarVariable name="u" valueReference="2" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
            <ScalarVariable name="g" valueReference="5" variability="parameter"><Real start="-9.81" unit="m/s2"/></ScalarVariable>
            <ScalarVariable name="c" valueReference="6" variability="constant" causality="none"><Integer start="3"/></ScalarVariable>
            <ScalarVariable name="minus_h" valueReference="1" alias="negatedAlias" causality="output"><Real/></ScalarVariable>
            <ScalarVariable name="h_too" valueReference="1" alias="alias"><Real/></ScalarVariable>
          </ModelVariables>"#;
        let root = r#"<fmiModelDescription fmiVersion="1.0" modelName="B" modelIdentifier="B" guid="{g}" numberOfContinuousStates="2" numberOfEventIndicators="1">"#;
        let me = ModelDescription::parse(&format!("{root}{vars}</fmiModelDescription>")).unwrap();
        assert_eq!((me.fmi_version, me.me_identifier.as_deref(), me.cs_identifier.as_deref()), (1, Some("B"), None));
        assert_eq!((me.n_states, me.n_event_indicators, me.needs_completed_integrator_step), (2, 1, true));
        let v = |n: &str| me.variable(n).unwrap();
        assert_eq!((v("h").causality, v("h").unit.as_deref(), v("h").start.as_deref()), (Causality::Output, Some("m"), Some("1")));
        assert_eq!((v("u").ty, v("u").causality, v("u").variability), (VarType::Boolean, Causality::Input, Variability::Discrete));
        assert_eq!(
            (v("g").causality, v("g").variability, v("g").unit.as_deref()),
            (Causality::Parameter, Variability::Fixed, Some("m/s2"))
        );
        assert_eq!((v("c").ty, v("c").causality, v("c").variability), (VarType::Int32, Causality::Local, Variability::Constant));
        let minus = v("minus_h");
        assert_eq!((minus.negated, minus.causality, minus.alias_of.as_deref()), (true, Causality::Local, Some("h")));
        assert_eq!((v("h_too").negated, me.by_vr(1).unwrap().name.as_str()), (false, "h"));
        assert_eq!(me.experiment.tolerance, Some(1e-6));
        let cs = format!(
            r#"{root}{vars}<Implementation><CoSimulation_StandAlone><Capabilities canHandleVariableCommunicationStepSize="true"/></CoSimulation_StandAlone></Implementation></fmiModelDescription>"#
        );
        let cs = ModelDescription::parse(&cs).unwrap();
        assert_eq!((cs.cs_identifier.as_deref(), cs.me_identifier.as_deref()), (Some("B"), None));
        let bad = ModelDescription::parse(&format!(
            "{}{vars}</fmiModelDescription>",
            root.replace(r#"modelIdentifier="B""#, r#"modelIdentifier="../B""#)
        ));
        assert!(bad.unwrap_err().to_string().contains("not a plain C identifier"));
        let e =
            ModelDescription::parse(&format!("{}{vars}</fmiModelDescription>", root.replace(r#"fmiVersion="1.0""#, r#"fmiVersion="1.1""#)));
        assert!(e.unwrap_err().to_string().contains("'1.1' is not supported (1.0, 2.0 or 3.0)"));
    }

    /// Counts and sizes read from a model description are bounded before memory is taken for
    /// them, and a dimension that names nothing, or no size, is refused by name.
    #[test]
    fn counts_and_sizes_are_bounded_and_dimensions_checked() {
        let fmi2 = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g" numberOfEventIndicators="4000000000"><ModelExchange modelIdentifier="m"/>
          <ModelVariables><ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable></ModelVariables>
          <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure></fmiModelDescription>"#;
        let e = ModelDescription::parse(fmi2).unwrap_err().to_string();
        assert!(e.contains("event indicators: 4000000000 is more than the") && e.contains("--max-model-description-mb"), "{e}");
        let fmi3 = |var: &str| {
            format!(
                r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t"><CoSimulation modelIdentifier="m"/><ModelVariables>
              <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="1e400"/>{var}</ModelVariables></fmiModelDescription>"#
            )
        };
        let err = |var: &str| ModelDescription::parse(&fmi3(var)).unwrap_err().to_string();
        let e = err(
            r#"<Float64 name="y" valueReference="2" causality="output"><Dimension start="100000"/><Dimension start="100000"/></Float64>"#,
        );
        assert!(e.contains("elements of 'y': 10000000000 is more than"), "{e}");
        let e = err(
            r#"<Float64 name="y" valueReference="2" causality="output"><Dimension start="4294967296"/><Dimension start="4294967296"/><Dimension start="4294967296"/></Float64>"#,
        );
        assert!(e.contains("elements of 'y': 79228162514264337593543950336 is more than"), "no wrap to 0: {e}");
        let e = err(r#"<Float64 name="y" valueReference="2" causality="output"><Dimension valueReference="99"/></Float64>"#);
        assert!(e.contains("y: a <Dimension> names value reference 99, which no variable has"), "{e}");
        let e = err(r#"<Float64 name="y" valueReference="2" causality="output"><Dimension valueReference="1"/></Float64>"#);
        assert!(e.contains("its dimension 'n' has the start value '1e400', which is not a size"), "{e}");
        let e = err(r#"<Float64 name="y" valueReference="2" causality="output"><Dimension start="-1"/></Float64>"#);
        assert!(e.contains("<Dimension of 'y'> start = '-1' is not valid"), "{e}");
        let e = err(
            r#"<Float64 name="y" valueReference="2" causality="output"/></ModelVariables><DefaultExperiment stepSize="0x10"/><ModelVariables>"#,
        );
        assert!(e.contains("<DefaultExperiment> stepSize = '0x10' is not valid"), "{e}");
        let e = err(r#"<Float64 name="y" valueReference="2" causality="output" causality="input"/>"#);
        assert!(e.contains("<Float64 'y'> has the attribute causality twice"), "{e}");
    }

    #[test]
    fn a_bad_causality_and_a_clocks_only_fmu_are_named() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
          <CoSimulation modelIdentifier="m"/><ModelVariables><Float64 name="x" valueReference="1" causality="outptu"/></ModelVariables>
        </fmiModelDescription>"#;
        let e = ModelDescription::parse(xml).unwrap_err().to_string();
        assert!(e.contains("causality = 'outptu'") && e.contains("'x'"), "{e}");
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t"><ScheduledExecution modelIdentifier="m"/></fmiModelDescription>"#;
        let e = ModelDescription::parse(xml).unwrap_err().to_string();
        assert!(e.contains("Scheduled Execution"), "{e}");
    }
}
