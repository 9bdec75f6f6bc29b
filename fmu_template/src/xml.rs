//! `modelDescription.xml` for FMI 2.0 and FMI 3.0, and `documentation/index.html`, all
//! generated from the model's [`ModelInfo`].

use crate::instance::LOG_CATEGORIES;
use crate::{Causality, Initial, ModelInfo, Type, Var};
use std::fmt::Write;

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn num(x: f64) -> String {
    // Debug is shortest round-trip and switches to exponent form for extreme magnitudes.
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

fn start_str(v: &Var, xs: &[f64]) -> String {
    xs.iter()
        .map(|&x| match v.ty {
            Type::Boolean => (if x != 0.0 { "true" } else { "false" }).to_string(),
            Type::Integer => format!("{}", x as i64),
            Type::Real => num(x),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn unit_definitions(info: &ModelInfo) -> String {
    let mut units: Vec<&str> = info.vars.iter().filter_map(|v| v.unit.as_deref()).collect();
    units.push("s");
    units.sort();
    units.dedup();
    let mut out = String::from("  <UnitDefinitions>\n");
    for u in units {
        match fmi_units::Unit::parse(u) {
            Some(b) => {
                let mut attrs = String::new();
                for (n, e) in fmi_units::BASE.iter().zip(b.exp) {
                    if e != 0 {
                        write!(attrs, " {n}=\"{e}\"").unwrap();
                    }
                }
                if b.factor != 1.0 {
                    write!(attrs, " factor=\"{}\"", num(b.factor)).unwrap();
                }
                if b.offset != 0.0 {
                    write!(attrs, " offset=\"{}\"", num(b.offset)).unwrap();
                }
                writeln!(out, "    <Unit name=\"{}\">\n      <BaseUnit{attrs}/>\n    </Unit>", escape(u)).unwrap();
            }
            None => writeln!(out, "    <Unit name=\"{}\"/>", escape(u)).unwrap(),
        }
    }
    out.push_str("  </UnitDefinitions>\n");
    out
}

fn log_categories() -> String {
    let mut out = String::from("  <LogCategories>\n");
    for (n, d) in LOG_CATEGORIES {
        writeln!(out, "    <Category name=\"{n}\" description=\"{}\"/>", escape(d)).unwrap();
    }
    out.push_str("  </LogCategories>\n");
    out
}

fn experiment(info: &ModelInfo) -> String {
    let e = &info.experiment;
    let tol = e.tolerance.map(|t| format!(" tolerance=\"{}\"", num(t))).unwrap_or_default();
    format!("  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\"{tol} stepSize=\"{}\"/>\n", num(e.start), num(e.stop), num(e.step))
}

fn has_start(v: &Var) -> bool {
    v.initial != Some(Initial::Calculated)
}

fn common_attrs(v: &Var, name: &str, vr: usize) -> String {
    let mut s = format!("name=\"{}\" valueReference=\"{vr}\"", escape(name));
    if !v.description.is_empty() {
        write!(s, " description=\"{}\"", escape(&v.description)).unwrap();
    }
    write!(s, " causality=\"{}\" variability=\"{}\"", v.causality.as_str(), v.variability.as_str()).unwrap();
    if let Some(i) = v.initial {
        write!(s, " initial=\"{}\"", i.as_str()).unwrap();
    }
    s
}

fn type_attrs(v: &Var) -> String {
    let mut s = String::new();
    if v.ty == Type::Real {
        if let Some(u) = &v.unit {
            write!(s, " unit=\"{}\"", escape(u)).unwrap();
        }
    }
    if v.ty != Type::Boolean {
        if let Some(m) = v.min {
            write!(s, " min=\"{}\"", if v.ty == Type::Integer { format!("{}", m as i64) } else { num(m) }).unwrap();
        }
        if let Some(m) = v.max {
            write!(s, " max=\"{}\"", if v.ty == Type::Integer { format!("{}", m as i64) } else { num(m) }).unwrap();
        }
    }
    if let (Type::Real, Some(n)) = (v.ty, v.nominal) {
        write!(s, " nominal=\"{}\"", num(n)).unwrap();
    }
    s
}

/// 1-based FMI 2.0 scalar index of each variable's first element (time is index 1).
fn scalar_index(info: &ModelInfo) -> Vec<usize> {
    let mut idx = Vec::with_capacity(info.vars.len());
    let mut next = 2;
    for v in &info.vars {
        idx.push(next);
        next += v.len();
    }
    idx
}

fn initial_unknowns(info: &ModelInfo) -> Vec<usize> {
    info.vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output && v.initial != Some(Initial::Exact))
                || v.derivative_of.is_some()
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| i)
        .collect()
}

pub fn fmi2(info: &ModelInfo) -> String {
    let id = &info.name;
    let mut x = String::new();
    writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{id}\" guid=\"{}\" description=\"{}\" version=\"{}\" generationTool=\"suspension-codesign {}\" variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">",
        info.token(),
        escape(&info.description),
        info.version,
        info.version
    )
    .unwrap();
    let dd = info.directional_derivatives;
    writeln!(x, "  <ModelExchange modelIdentifier=\"{id}\" completedIntegratorStepNotNeeded=\"true\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"{dd}\"/>").unwrap();
    writeln!(x, "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"{dd}\"/>").unwrap();
    x.push_str(&unit_definitions(info));
    x.push_str(&log_categories());
    x.push_str(&experiment(info));
    x.push_str("  <ModelVariables>\n");
    x.push_str("    <!-- index=\"1\" -->\n    <ScalarVariable name=\"time\" valueReference=\"0\" description=\"Simulation time\" causality=\"independent\" variability=\"continuous\">\n      <Real unit=\"s\"/>\n    </ScalarVariable>\n");
    let sidx = scalar_index(info);
    for (i, v) in info.vars.iter().enumerate() {
        for e in 0..v.len() {
            let vr = sidx[i] - 1 + e;
            let tag = match v.ty {
                Type::Real => "Real",
                Type::Integer => "Integer",
                Type::Boolean => "Boolean",
            };
            let mut t = type_attrs(v);
            if has_start(v) {
                write!(t, " start=\"{}\"", start_str(v, &v.start[e..e + 1])).unwrap();
            }
            if let Some(s) = v.derivative_of {
                write!(t, " derivative=\"{}\"", sidx[s]).unwrap();
            }
            writeln!(
                x,
                "    <!-- index=\"{}\" -->\n    <ScalarVariable {}>\n      <{tag}{t}/>\n    </ScalarVariable>",
                sidx[i] + e,
                common_attrs(v, &v.element_name(e), vr)
            )
            .unwrap();
        }
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let deps2 = |list: &[usize]| -> String {
        let mut d: Vec<usize> = list.iter().flat_map(|&j| (0..info.vars[j].len()).map(move |e| (j, e))).map(|(j, e)| sidx[j] + e).collect();
        d.sort();
        d.dedup();
        d.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(" ")
    };
    let section = |x: &mut String, name: &str, vars: Vec<usize>, init: bool| {
        if vars.is_empty() {
            return;
        }
        writeln!(x, "    <{name}>").unwrap();
        for i in vars {
            let v = &info.vars[i];
            let mut list = v.depends_on.clone();
            if init {
                list.extend(&v.init_depends_on);
            }
            for e in 0..v.len() {
                writeln!(x, "      <Unknown index=\"{}\" dependencies=\"{}\"/>", sidx[i] + e, deps2(&list)).unwrap();
            }
        }
        writeln!(x, "    </{name}>").unwrap();
    };
    let outputs: Vec<usize> = (0..info.vars.len()).filter(|&i| info.vars[i].causality == Causality::Output).collect();
    let derivs: Vec<usize> = info.states.iter().filter_map(|&s| info.derivative_of_state(s)).collect();
    section(&mut x, "Outputs", outputs, false);
    section(&mut x, "Derivatives", derivs, false);
    section(&mut x, "InitialUnknowns", initial_unknowns(info), true);
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

pub fn fmi3(info: &ModelInfo) -> String {
    let id = &info.name;
    let dd = info.directional_derivatives;
    let mut x = String::new();
    writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{id}\" instantiationToken=\"{}\" description=\"{}\" version=\"{}\" generationTool=\"suspension-codesign {}\" variableNamingConvention=\"structured\">",
        info.token(),
        escape(&info.description),
        info.version,
        info.version
    )
    .unwrap();
    writeln!(x, "  <ModelExchange modelIdentifier=\"{id}\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"{dd}\" providesAdjointDerivatives=\"{dd}\"/>").unwrap();
    writeln!(x, "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"{dd}\" providesAdjointDerivatives=\"{dd}\"/>").unwrap();
    x.push_str(&unit_definitions(info));
    x.push_str(&log_categories());
    x.push_str(&experiment(info));
    x.push_str("  <ModelVariables>\n");
    x.push_str("    <Float64 name=\"time\" valueReference=\"0\" description=\"Simulation time\" causality=\"independent\" variability=\"continuous\" unit=\"s\"/>\n");
    for (i, v) in info.vars.iter().enumerate() {
        let tag = match v.ty {
            Type::Real => "Float64",
            Type::Integer => "Int32",
            Type::Boolean => "Boolean",
        };
        let mut t = type_attrs(v);
        if has_start(v) {
            write!(t, " start=\"{}\"", start_str(v, &v.start)).unwrap();
        }
        if let Some(s) = v.derivative_of {
            write!(t, " derivative=\"{}\"", s + 1).unwrap();
        }
        let head = format!("    <{tag} {}{t}", common_attrs(v, &v.name, i + 1));
        if v.dims.is_empty() {
            writeln!(x, "{head}/>").unwrap();
        } else {
            writeln!(x, "{head}>").unwrap();
            for d in &v.dims {
                writeln!(x, "      <Dimension start=\"{d}\"/>").unwrap();
            }
            writeln!(x, "    </{tag}>").unwrap();
        }
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let deps3 = |list: &[usize]| -> String {
        let mut d: Vec<usize> = list.iter().map(|&j| j + 1).collect();
        d.sort();
        d.dedup();
        d.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(" ")
    };
    for (i, v) in info.vars.iter().enumerate() {
        if v.causality == Causality::Output {
            writeln!(x, "    <Output valueReference=\"{}\" dependencies=\"{}\"/>", i + 1, deps3(&v.depends_on)).unwrap();
        }
    }
    for &s in &info.states {
        if let Some(d) = info.derivative_of_state(s) {
            writeln!(
                x,
                "    <ContinuousStateDerivative valueReference=\"{}\" dependencies=\"{}\"/>",
                d + 1,
                deps3(&info.vars[d].depends_on)
            )
            .unwrap();
        }
    }
    for i in initial_unknowns(info) {
        let v = &info.vars[i];
        let mut list = v.depends_on.clone();
        list.extend(&v.init_depends_on);
        writeln!(x, "    <InitialUnknown valueReference=\"{}\" dependencies=\"{}\"/>", i + 1, deps3(&list)).unwrap();
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

/// `documentation/index.html`: the model's own text (equations) and its variable table.
pub fn documentation(info: &ModelInfo) -> String {
    let mut h = String::new();
    writeln!(h, "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{}</title>", escape(&info.name)).unwrap();
    h.push_str("<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}table{border-collapse:collapse}td,th{border:1px solid #aaa;padding:2px 6px;text-align:left}code,pre{background:#f4f4f4}</style></head><body>\n");
    writeln!(h, "<h1>{}</h1>\n<p>{}</p>", escape(&info.name), escape(&info.description)).unwrap();
    h.push_str(&info.documentation);
    h.push_str("\n<h2>Variables</h2>\n<table><tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>size</th><th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>\n");
    for v in &info.vars {
        let start = if has_start(v) && v.len() <= 4 {
            start_str(v, &v.start)
        } else if has_start(v) {
            "(array)".into()
        } else {
            String::new()
        };
        let o = |x: Option<f64>| x.map(num).unwrap_or_default();
        writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name),
            v.causality.as_str(),
            v.variability.as_str(),
            v.ty,
            if v.dims.is_empty() { "1".into() } else { format!("{:?}", v.dims) },
            escape(v.unit.as_deref().unwrap_or("")),
            escape(&start),
            o(v.min),
            o(v.max),
            escape(&v.description)
        )
        .unwrap();
    }
    h.push_str("</table>\n</body></html>\n");
    h
}
