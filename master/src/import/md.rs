//! The parts of `modelDescription.xml` (FMI 2.0 or 3.0) the master needs, read with quick-xml.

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
            (2, "Real") => Float64,
            (2, "Integer") => Int32,
            (2, "Boolean") => Boolean,
            (2, "String") => String,
            (2, "Enumeration") => Enumeration,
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
    /// number of elements (FMI 3.0 arrays), 1 for scalars
    pub size: usize,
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
    #[error("fmiVersion '{0}' is not supported (2.0 or 3.0)")]
    Version(String),
    #[error("<{element}> has no {attribute}")]
    Missing { element: String, attribute: &'static str },
    #[error("<{element}> {attribute} = '{value}' is not valid")]
    Bad { element: String, attribute: &'static str, value: String },
    #[error("{variable}: <Dimension> without a numeric start (structural parameters are not supported)")]
    Dimension { variable: String },
    #[error("<Outputs> names variable index {0}, which does not exist")]
    Index(usize),
    #[error("the model description declares neither CoSimulation nor ModelExchange")]
    NoInterface,
}

#[derive(Clone, Debug, Default)]
pub struct ModelDescription {
    pub fmi_version: u8,
    pub model_name: String,
    pub token: String,
    pub cs_identifier: Option<String>,
    pub me_identifier: Option<String>,
    pub can_get_set_state: bool,
    pub variables: Vec<Variable>,
    pub n_states: usize,
    pub n_event_indicators: usize,
    pub default_stop: Option<f64>,
    pub default_step: Option<f64>,
    /// Per output value reference: the value references it depends on directly (`None`:
    /// not declared, which means "depends on everything").
    pub output_deps: Vec<(u32, Option<Vec<u32>>)>,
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
        for a in e.attributes() {
            let a = a.map_err(|x| MdError::Xml { position: 0, message: format!("<{element}>: bad attribute: {x}") })?;
            let k = String::from_utf8_lossy(a.key.as_ref()).into_owned();
            let v = a.unescape_value().map_err(|x| MdError::Xml { position: 0, message: format!("<{element}> {k}: {x}") })?;
            map.insert(k, v.into_owned());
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
}

/// What the reader is inside of.
#[derive(Default)]
struct Parse {
    md: ModelDescription,
    current: Option<Variable>,
    in_structure: bool,
    section: String,
    /// FMI 2.0 names outputs and dependencies by 1-based ScalarVariable index
    fmi2_outputs: Vec<(usize, Option<Vec<usize>>)>,
    fmi2_derivatives: usize,
    saw_root: bool,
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

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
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
}

impl Parse {
    fn start(&mut self, e: &BytesStart, empty: bool) -> Result<(), MdError> {
        let a = Attrs::read(e)?;
        let v3 = self.md.fmi_version == 3;
        match a.element.as_str() {
            "fmiModelDescription" => self.root(&a)?,
            "CoSimulation" | "ModelExchange" => self.interface(&a)?,
            "DefaultExperiment" => {
                self.md.default_stop = a.get("stopTime").and_then(|s| s.parse().ok());
                self.md.default_step = a.get("stepSize").and_then(|s| s.parse().ok());
            }
            "ModelStructure" => self.in_structure = true,
            "Outputs" | "Derivatives" | "InitialUnknowns" if self.in_structure => self.section = a.element.clone(),
            "Unknown" if self.in_structure && self.section == "Outputs" => {
                let idx: usize = a.parsed("index")?;
                self.fmi2_outputs.push((idx, deps(&a)));
            }
            "Unknown" if self.in_structure && self.section == "Derivatives" => self.fmi2_derivatives += 1,
            "Output" if self.in_structure => {
                let vr: u32 = a.parsed("valueReference")?;
                self.md.output_deps.push((vr, deps(&a)));
            }
            "ContinuousStateDerivative" if self.in_structure => self.md.n_states += 1,
            "EventIndicator" if self.in_structure => self.md.n_event_indicators += 1,
            "ScalarVariable" => {
                self.current = Some(variable(&a)?);
                if empty {
                    self.push_current();
                }
            }
            "Dimension" => {
                if let Some(v) = self.current.as_mut() {
                    let d: usize =
                        a.get("start").and_then(|s| s.parse().ok()).ok_or_else(|| MdError::Dimension { variable: v.name.clone() })?;
                    v.size *= d;
                }
            }
            n if !v3 => {
                if let (Some(v), Some(ty)) = (self.current.as_mut(), VarType::from_element(n, 2)) {
                    v.ty = ty;
                    v.unit = a.get("unit");
                    v.start = a.get("start");
                }
            }
            n if !self.in_structure => {
                if let Some(ty) = VarType::from_element(n, 3) {
                    let mut v = variable(&a)?;
                    v.ty = ty;
                    v.unit = a.get("unit");
                    v.start = a.get("start");
                    self.current = Some(v);
                    if empty {
                        self.push_current();
                    }
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn root(&mut self, a: &Attrs) -> Result<(), MdError> {
        self.saw_root = true;
        let ver = a.need("fmiVersion")?;
        self.md.fmi_version = if ver.starts_with("2.") {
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
        if self.md.fmi_version == 2 {
            self.md.n_event_indicators = a.get("numberOfEventIndicators").and_then(|s| s.parse().ok()).unwrap_or(0);
        }
        Ok(())
    }

    fn interface(&mut self, a: &Attrs) -> Result<(), MdError> {
        let id = a.need("modelIdentifier")?;
        let key = if self.md.fmi_version == 2 { "canGetAndSetFMUstate" } else { "canGetAndSetFMUState" };
        if a.element == "CoSimulation" {
            self.md.cs_identifier = Some(id);
        } else {
            self.md.me_identifier = Some(id);
        }
        self.md.can_get_set_state |= a.get(key).as_deref() == Some("true");
        Ok(())
    }

    fn end(&mut self, name: &str) {
        let v3_type = self.md.fmi_version == 3 && VarType::from_element(name, 3).is_some();
        if name == "ScalarVariable" || (v3_type && !self.in_structure) {
            self.push_current();
        }
        if name == "ModelStructure" {
            self.in_structure = false;
        }
    }

    fn push_current(&mut self) {
        if let Some(v) = self.current.take() {
            self.md.variables.push(v);
        }
    }

    fn finish(mut self) -> Result<ModelDescription, MdError> {
        if !self.saw_root {
            return Err(MdError::NoRoot);
        }
        let md = &mut self.md;
        if md.fmi_version == 2 {
            md.n_states = self.fmi2_derivatives;
            let vrs: Vec<u32> = md.variables.iter().map(|v| v.vr).collect();
            let vr_of = |i: usize| vrs.get(i.wrapping_sub(1)).copied();
            for (idx, deps) in self.fmi2_outputs {
                let vr = vr_of(idx).ok_or(MdError::Index(idx))?;
                let deps = deps.map(|d| d.into_iter().filter_map(vr_of).collect());
                md.output_deps.push((vr, deps));
            }
        }
        if md.cs_identifier.is_none() && md.me_identifier.is_none() {
            return Err(MdError::NoInterface);
        }
        Ok(self.md)
    }
}

/// The `dependencies` list of a model-structure entry (`None` when absent).
fn deps<T: std::str::FromStr>(a: &Attrs) -> Option<Vec<T>> {
    a.get("dependencies").map(|d| d.split_whitespace().filter_map(|x| x.parse().ok()).collect())
}

fn variable(a: &Attrs) -> Result<Variable, MdError> {
    let name = a.need("name")?;
    let vr = a.parsed("valueReference")?;
    Ok(Variable {
        vr,
        ty: VarType::Float64,
        causality: enumerated(a, &name, "causality", Causality::parse, Causality::Local)?,
        variability: enumerated(a, &name, "variability", Variability::parse, Variability::Continuous)?,
        unit: None,
        start: None,
        description: a.get("description").unwrap_or_default(),
        size: 1,
        name,
    })
}

/// An enumerated attribute of variable `name`, `default` when absent.
fn enumerated<T>(a: &Attrs, name: &str, attr: &'static str, parse: fn(&str) -> Option<T>, default: T) -> Result<T, MdError> {
    match a.get(attr) {
        None => Ok(default),
        Some(s) => parse(&s).ok_or(MdError::Bad { element: format!("{} '{name}'", a.element), attribute: attr, value: s }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmi2_outputs_and_their_dependencies_resolve_to_value_references() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
          <CoSimulation modelIdentifier="m"/>
          <ModelVariables>
            <ScalarVariable name="u" valueReference="7" causality="input"><Real start="0"/></ScalarVariable>
            <ScalarVariable name="y" valueReference="9" causality="output"><Real unit="m"/></ScalarVariable>
          </ModelVariables>
          <ModelStructure><Outputs><Unknown index="2" dependencies="1"/></Outputs></ModelStructure>
        </fmiModelDescription>"#;
        let md = ModelDescription::parse(xml).unwrap();
        assert_eq!(md.variables.len(), 2);
        assert_eq!(md.variable("y").unwrap().unit.as_deref(), Some("m"));
        assert_eq!(md.output_deps, vec![(9, Some(vec![7]))]);
        assert_eq!(md.feedthrough(9), Some(true));
    }

    #[test]
    fn a_bad_causality_is_named() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
          <CoSimulation modelIdentifier="m"/><ModelVariables><Float64 name="x" valueReference="1" causality="outptu"/></ModelVariables>
        </fmiModelDescription>"#;
        let e = ModelDescription::parse(xml).unwrap_err().to_string();
        assert!(e.contains("causality = 'outptu'") && e.contains("'x'"), "{e}");
    }
}
