//! The parts of `modelDescription.xml` (FMI 2.0 or 3.0) the master needs, read with quick-xml.

use quick_xml::events::Event;
use quick_xml::Reader;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Other,
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: String,
    pub variability: String,
    pub unit: Option<String>,
    pub start: Option<String>,
    pub description: String,
    /// number of elements (FMI 3.0 arrays), 1 for scalars
    pub size: usize,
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

impl ModelDescription {
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
        let mut r = Reader::from_str(xml);
        let mut md = ModelDescription::default();
        let mut current: Option<Variable> = None;
        let mut depth_in_structure = false;
        let mut section = String::new();
        // FMI 2.0 names outputs and dependencies by 1-based ScalarVariable index
        let mut fmi2_outputs: Vec<(usize, Option<Vec<usize>>)> = vec![];
        let mut saw_root = false;
        loop {
            let ev = r.read_event().map_err(|e| format!("XML error at byte {}: {e}", r.buffer_position()))?;
            let (e, empty) = match &ev {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) => {
                    let name = e.name();
                    let n = std::str::from_utf8(name.as_ref()).unwrap_or("");
                    if n == "ScalarVariable" || (md.fmi_version == 3 && is_type3(n)) {
                        if let Some(v) = current.take() {
                            md.variables.push(v);
                        }
                    }
                    if n == "ModelStructure" {
                        depth_in_structure = false;
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let name = String::from_utf8_lossy(e.name().as_ref()).to_string();
            let mut attrs = std::collections::HashMap::new();
            for a in e.attributes() {
                let a = a.map_err(|e| format!("bad attribute: {e}"))?;
                let k = String::from_utf8_lossy(a.key.as_ref()).to_string();
                let v = a.unescape_value().map_err(|e| format!("bad attribute value: {e}"))?.to_string();
                attrs.insert(k, v);
            }
            let get = |k: &str| attrs.get(k).cloned();
            match name.as_str() {
                "fmiModelDescription" => {
                    saw_root = true;
                    let ver = get("fmiVersion").ok_or("fmiModelDescription has no fmiVersion")?;
                    md.fmi_version = if ver.starts_with("2.") {
                        2
                    } else if ver.starts_with("3.") {
                        3
                    } else {
                        return Err(format!("fmiVersion '{ver}' is not supported (2.0 or 3.0)"));
                    };
                    md.model_name = get("modelName").unwrap_or_default();
                    md.token = get("guid").or(get("instantiationToken")).ok_or("fmiModelDescription has no guid / instantiationToken")?;
                }
                "CoSimulation" | "ModelExchange" => {
                    let id = get("modelIdentifier").ok_or(format!("<{name}> has no modelIdentifier"))?;
                    let key = if md.fmi_version == 2 { "canGetAndSetFMUstate" } else { "canGetAndSetFMUState" };
                    if name == "CoSimulation" {
                        md.cs_identifier = Some(id);
                    } else {
                        md.me_identifier = Some(id);
                    }
                    md.can_get_set_state |= get(key).as_deref() == Some("true");
                }
                "DefaultExperiment" => {
                    md.default_stop = get("stopTime").and_then(|s| s.parse().ok());
                    md.default_step = get("stepSize").and_then(|s| s.parse().ok());
                }
                "ModelStructure" => depth_in_structure = true,
                "Outputs" | "Derivatives" | "InitialUnknowns" if depth_in_structure => section = name.clone(),
                "Unknown" if depth_in_structure && section == "Outputs" => {
                    let idx: usize = get("index").and_then(|s| s.parse().ok()).ok_or("<Unknown> in <Outputs> without a valid index")?;
                    let deps = get("dependencies").map(|d| d.split_whitespace().filter_map(|x| x.parse().ok()).collect());
                    fmi2_outputs.push((idx, deps));
                }
                "Output" if depth_in_structure => {
                    let vr: u32 = get("valueReference").and_then(|s| s.parse().ok()).ok_or("<Output> without a valid valueReference")?;
                    let deps = get("dependencies").map(|d| d.split_whitespace().filter_map(|x| x.parse().ok()).collect());
                    md.output_deps.push((vr, deps));
                }
                "ScalarVariable" => {
                    current = Some(variable(&attrs)?);
                    if empty {
                        md.variables.push(current.take().unwrap());
                    }
                }
                "Real" | "Integer" | "Boolean" | "String" | "Enumeration" if md.fmi_version == 2 => {
                    if let Some(v) = current.as_mut() {
                        v.ty = match name.as_str() {
                            "Real" => VarType::Real,
                            "Integer" => VarType::Integer,
                            "Boolean" => VarType::Boolean,
                            "String" => VarType::String,
                            _ => VarType::Other,
                        };
                        v.unit = get("unit");
                        v.start = get("start");
                    }
                }
                n if md.fmi_version == 3 && is_type3(n) && !depth_in_structure => {
                    let mut v = variable(&attrs)?;
                    v.ty = match n {
                        "Float64" | "Float32" => VarType::Real,
                        "Int32" | "Int8" | "Int16" | "Int64" | "UInt8" | "UInt16" | "UInt32" | "UInt64" => VarType::Integer,
                        "Boolean" => VarType::Boolean,
                        "String" => VarType::String,
                        _ => VarType::Other,
                    };
                    if n != "Float64" && v.ty == VarType::Real || (v.ty == VarType::Integer && n != "Int32") {
                        v.ty = VarType::Other;
                    }
                    v.unit = get("unit");
                    v.start = get("start");
                    if empty {
                        md.variables.push(v);
                    } else {
                        current = Some(v);
                    }
                }
                "Dimension" => {
                    if let Some(v) = current.as_mut() {
                        let d: usize = get("start").and_then(|s| s.parse().ok()).ok_or_else(|| format!("{}: <Dimension> without a numeric start (structural parameters are not supported)", v.name))?;
                        v.size *= d;
                    }
                }
                "Derivatives" => {}
                "ContinuousStateDerivative" => md.n_states += 1,
                "EventIndicator" => md.n_event_indicators += 1,
                _ => {}
            }
            if name == "fmiModelDescription" && md.fmi_version == 2 {
                md.n_event_indicators = get("numberOfEventIndicators").and_then(|s| s.parse().ok()).unwrap_or(0);
            }
        }
        if !saw_root {
            return Err("no <fmiModelDescription> element".into());
        }
        if md.fmi_version == 2 {
            md.n_states = count_fmi2_derivatives(xml);
            let vr_of = |i: usize| md.variables.get(i.wrapping_sub(1)).map(|v| v.vr);
            for (idx, deps) in fmi2_outputs {
                let vr = vr_of(idx).ok_or_else(|| format!("<Outputs> names variable index {idx}, which does not exist"))?;
                let deps = deps.map(|d| d.into_iter().filter_map(vr_of).collect());
                md.output_deps.push((vr, deps));
            }
        }
        if md.cs_identifier.is_none() && md.me_identifier.is_none() {
            return Err("the model description declares neither CoSimulation nor ModelExchange".into());
        }
        Ok(md)
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Does output `vr` depend directly on an input (an algebraic path through the FMU)?
    /// `Some(true/false)` when the model structure says so, `None` when it does not say.
    pub fn feedthrough(&self, vr: u32) -> Option<bool> {
        let is_input = |r: &u32| self.variables.iter().any(|v| v.vr == *r && v.causality == "input");
        match self.output_deps.iter().find(|(o, _)| *o == vr) {
            Some((_, Some(deps))) => Some(deps.iter().any(is_input)),
            _ if !self.variables.iter().any(|v| v.causality == "input") => Some(false),
            _ => None,
        }
    }
}

fn is_type3(n: &str) -> bool {
    matches!(n, "Float64" | "Float32" | "Int8" | "UInt8" | "Int16" | "UInt16" | "Int32" | "UInt32" | "Int64" | "UInt64" | "Boolean" | "String" | "Binary" | "Enumeration" | "Clock")
}

fn variable(a: &std::collections::HashMap<String, String>) -> Result<Variable, String> {
    let name = a.get("name").cloned().ok_or("a variable without a name")?;
    let vr = a
        .get("valueReference")
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("variable '{name}' has no valid valueReference"))?;
    Ok(Variable {
        name,
        vr,
        ty: VarType::Other,
        causality: a.get("causality").cloned().unwrap_or_else(|| "local".into()),
        variability: a.get("variability").cloned().unwrap_or_else(|| "continuous".into()),
        unit: None,
        start: None,
        description: a.get("description").cloned().unwrap_or_default(),
        size: 1,
    })
}

fn count_fmi2_derivatives(xml: &str) -> usize {
    match (xml.find("<Derivatives>"), xml.find("</Derivatives>")) {
        (Some(a), Some(b)) if b > a => xml[a..b].matches("<Unknown").count(),
        _ => 0,
    }
}
