//! The System Structure Description (`SystemStructure.ssd`, SSP 1.0) of a flat system of FMU
//! components: read with quick-xml (namespace prefixes ignored, unknown attributes and
//! annotations skipped) and written back.
//!
//! Supported: one `<ssd:System>` whose `<ssd:Elements>` are `<ssd:Component>`s of type
//! `application/x-fmu-sharedlibrary` with a `source` inside the archive; their connectors;
//! inline `<ssd:ParameterBindings>` (`<ssv:ParameterSet>` of Real, Integer, Boolean and String
//! values); `<ssd:Connections>` between component connectors; `<ssd:DefaultExperiment>` with
//! the OSP `FixedStepAlgorithm baseStepSize` annotation. Everything else a standard SSD may
//! hold (nested systems, signal dictionaries, parameter files and mappings, connection
//! transformations, system-level connectors) is refused with a message that names it, rather
//! than silently simulated differently.

use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;

use fopid_fmu::fmi2::description::{escape, format_real};

/// Why an SSD cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SsdError {
    /// Not well-formed XML (with the byte position).
    #[error("SystemStructure.ssd: malformed XML at byte {position}: {message}")]
    Xml {
        /// Byte offset.
        position: u64,
        /// quick-xml's message.
        message: String,
    },
    /// A valid SSD feature this reader does not implement.
    #[error("SystemStructure.ssd: {0} is not supported by fopid's SSP runner")]
    Unsupported(String),
    /// Something required is missing or wrong.
    #[error("SystemStructure.ssd: {0}")]
    Invalid(String),
}

/// A parameter value of a binding (`<ssv:Real value=…/>` etc.).
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    /// `<ssv:Real>`.
    Real(f64),
    /// `<ssv:Integer>`.
    Integer(i32),
    /// `<ssv:Boolean>`.
    Boolean(bool),
    /// `<ssv:String>`.
    String(String),
}

/// The kind of a connector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `parameter` (or `calculatedParameter`): set by bindings, not connected.
    Parameter,
}

/// One connector of a component.
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    /// The FMU variable it stands for.
    pub name: String,
    /// Its kind.
    pub kind: ConnectorKind,
    /// `Real`, `Integer`, `Boolean` or `String` (the type element).
    pub type_name: String,
}

/// One FMU component.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Instance name.
    pub name: String,
    /// Path of the FMU inside the archive (`resources/X.fmu`).
    pub source: String,
    /// Its connectors.
    pub connectors: Vec<Connector>,
    /// Parameter values by variable name, in document order.
    pub parameters: Vec<(String, ParameterValue)>,
}

/// A connection from an output connector to an input connector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    /// Producing component.
    pub start_element: String,
    /// Its output.
    pub start_connector: String,
    /// Consuming component.
    pub end_element: String,
    /// Its input.
    pub end_connector: String,
}

/// A flat system of FMUs.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    /// `name` of the SSD.
    pub name: String,
    /// The components.
    pub components: Vec<Component>,
    /// The connections.
    pub connections: Vec<Connection>,
    /// `DefaultExperiment/@startTime`.
    pub start_time: f64,
    /// `DefaultExperiment/@stopTime`.
    pub stop_time: Option<f64>,
    /// The OSP annotation's `baseStepSize`.
    pub step_size: Option<f64>,
}

/// A parsed element: local name, attributes by local name, children, text.
#[derive(Debug, Default)]
struct Node {
    name: String,
    attributes: Vec<(String, String)>,
    children: Vec<Node>,
}

impl Node {
    fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    fn required(&self, name: &str) -> Result<&str, SsdError> {
        self.attribute(name)
            .ok_or_else(|| SsdError::Invalid(format!("<{}> has no {name} attribute", self.name)))
    }

    fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }

    fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn local(name: &str) -> String {
    name.rsplit(':').next().unwrap_or_default().to_string()
}

fn node_of(start: &BytesStart, reader: &Reader<&[u8]>) -> Result<Node, SsdError> {
    let mut node = Node {
        name: local(start.name().as_ref()),
        ..Node::default()
    };
    for attribute in start.attributes() {
        let attribute = attribute.map_err(|e| SsdError::Xml {
            position: reader.buffer_position(),
            message: e.to_string(),
        })?;
        let key: &str = attribute.key.as_ref();
        if key.starts_with("xmlns") {
            continue;
        }
        let value = attribute
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|e| SsdError::Xml {
                position: reader.buffer_position(),
                message: e.to_string(),
            })?
            .into_owned();
        node.attributes.push((local(key), value));
    }
    Ok(node)
}

/// The largest `SystemStructure.ssd` read: 64 MiB. The element tree takes a few times the
/// text; a flat system of a thousand FMUs and their connections is well under a megabyte.
pub const MAX_SSD_BYTES: usize = 64 << 20;

/// The deepest element nesting read: 64 levels. A flat SSD nests 6 deep
/// (`SystemStructureDescription/System/Elements/Component/Connectors/Connector`, plus the
/// annotations'); the tree is built without recursion, but dropping it recurses once a level.
pub const MAX_SSD_DEPTH: usize = 64;

/// `Err` for an SSD of `len` bytes over [`MAX_SSD_BYTES`] (checked before a file is read).
pub fn check_ssd_size(len: u64) -> Result<(), SsdError> {
    if len <= MAX_SSD_BYTES as u64 {
        return Ok(());
    }
    Err(SsdError::Invalid(format!(
        "the file is {len} bytes, more than the limit of {MAX_SSD_BYTES} bytes (64 MiB)"
    )))
}

/// The element tree of an XML text.
fn parse_tree(text: &str) -> Result<Node, SsdError> {
    check_ssd_size(text.len() as u64)?;
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Node> = vec![Node::default()];
    loop {
        let event = reader.read_event().map_err(|e| SsdError::Xml {
            position: reader.error_position(),
            message: e.to_string(),
        })?;
        match event {
            Event::Start(_) if stack.len() > MAX_SSD_DEPTH => {
                return Err(SsdError::Xml {
                    position: reader.buffer_position(),
                    message: format!(
                        "elements nest deeper than the limit of {MAX_SSD_DEPTH} levels"
                    ),
                });
            }
            Event::Start(start) => stack.push(node_of(&start, &reader)?),
            Event::Empty(start) => {
                let node = node_of(&start, &reader)?;
                stack.last_mut().expect("root").children.push(node);
            }
            Event::End(_) => {
                let node = stack.pop().expect("balanced by quick-xml");
                match stack.last_mut() {
                    Some(parent) => parent.children.push(node),
                    None => {
                        return Err(SsdError::Xml {
                            position: reader.buffer_position(),
                            message: "unbalanced end tag".into(),
                        });
                    }
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let root = stack.pop().expect("root");
    if !stack.is_empty() {
        return Err(SsdError::Xml {
            position: text.len() as u64,
            message: "unclosed elements at the end of the file".into(),
        });
    }
    root.children
        .into_iter()
        .next()
        .ok_or_else(|| SsdError::Invalid("the file has no root element".into()))
}

fn number<T: std::str::FromStr>(node: &Node, attribute: &str) -> Result<T, SsdError> {
    let text = node.required(attribute)?;
    text.trim().parse().map_err(|_| {
        SsdError::Invalid(format!(
            "<{}> {attribute}=\"{text}\" is not a number",
            node.name
        ))
    })
}

fn parameter_value(node: &Node, name: &str) -> Result<ParameterValue, SsdError> {
    let value = node
        .children
        .first()
        .ok_or_else(|| SsdError::Invalid(format!("parameter {name} has no value element")))?;
    Ok(match value.name.as_str() {
        "Real" => ParameterValue::Real(number(value, "value")?),
        "Integer" | "Enumeration" => ParameterValue::Integer(number(value, "value")?),
        "Boolean" => {
            let text = value.required("value")?;
            ParameterValue::Boolean(match text.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                other => {
                    return Err(SsdError::Invalid(format!(
                        "parameter {name}: Boolean value \"{other}\" is not true or false"
                    )));
                }
            })
        }
        "String" => ParameterValue::String(value.required("value")?.to_string()),
        other => {
            return Err(SsdError::Unsupported(format!(
                "the {other} value of parameter {name}"
            )));
        }
    })
}

fn component(node: &Node) -> Result<Component, SsdError> {
    let name = node.required("name")?.to_string();
    let source = node.required("source")?.to_string();
    if let Some(kind) = node.attribute("type")
        && kind != "application/x-fmu-sharedlibrary"
    {
        return Err(SsdError::Unsupported(format!(
            "component {name} of type {kind} (only application/x-fmu-sharedlibrary)"
        )));
    }
    if source.contains("://") || source.starts_with('/') {
        return Err(SsdError::Unsupported(format!(
            "component {name}'s source \"{source}\" outside the archive"
        )));
    }
    let mut connectors = Vec::new();
    if let Some(list) = node.child("Connectors") {
        for c in list.children_named("Connector") {
            let connector_name = c.required("name")?.to_string();
            let kind = match c.required("kind")? {
                "input" => ConnectorKind::Input,
                "output" => ConnectorKind::Output,
                "parameter" | "calculatedParameter" => ConnectorKind::Parameter,
                other => {
                    return Err(SsdError::Unsupported(format!(
                        "connector {name}.{connector_name} of kind {other}"
                    )));
                }
            };
            let type_name = c
                .children
                .iter()
                .find(|t| matches!(t.name.as_str(), "Real" | "Integer" | "Boolean" | "String"))
                .map(|t| t.name.clone())
                .unwrap_or_else(|| "Real".into());
            connectors.push(Connector {
                name: connector_name,
                kind,
                type_name,
            });
        }
    }
    let mut parameters = Vec::new();
    if let Some(bindings) = node.child("ParameterBindings") {
        for binding in bindings.children_named("ParameterBinding") {
            if let Some(file) = binding.attribute("source") {
                return Err(SsdError::Unsupported(format!(
                    "component {name}'s parameter file \"{file}\" (give the values inline)"
                )));
            }
            if binding.child("ParameterMapping").is_some() {
                return Err(SsdError::Unsupported(format!(
                    "component {name}'s ParameterMapping"
                )));
            }
            if let Some(prefix) = binding.attribute("prefix")
                && !prefix.is_empty()
            {
                return Err(SsdError::Unsupported(format!(
                    "component {name}'s parameter prefix \"{prefix}\""
                )));
            }
            let values = binding.child("ParameterValues").ok_or_else(|| {
                SsdError::Invalid(format!(
                    "component {name}: a ParameterBinding without values"
                ))
            })?;
            for set in values.children_named("ParameterSet") {
                for list in set.children_named("Parameters") {
                    for p in list.children_named("Parameter") {
                        let pname = p.required("name")?.to_string();
                        let value = parameter_value(p, &pname)?;
                        parameters.push((pname, value));
                    }
                }
            }
        }
    }
    Ok(Component {
        name,
        source,
        connectors,
        parameters,
    })
}

impl SystemStructure {
    /// Parse the text of a `SystemStructure.ssd`.
    pub fn parse(text: &str) -> Result<Self, SsdError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let root = parse_tree(text)?;
        if root.name != "SystemStructureDescription" {
            return Err(SsdError::Invalid(format!(
                "the root element is <{}>, not <ssd:SystemStructureDescription>",
                root.name
            )));
        }
        let name = root.attribute("name").unwrap_or("system").to_string();
        let system = root
            .child("System")
            .ok_or_else(|| SsdError::Invalid("there is no <ssd:System>".into()))?;
        for unsupported in ["SignalDictionaries", "SignalDictionaryReference"] {
            if system.child(unsupported).is_some() {
                return Err(SsdError::Unsupported(format!("<ssd:{unsupported}>")));
            }
        }
        if let Some(connectors) = system.child("Connectors")
            && !connectors.children.is_empty()
        {
            return Err(SsdError::Unsupported(
                "connectors of the system itself (inputs and outputs of the whole system)".into(),
            ));
        }
        let mut components = Vec::new();
        if let Some(elements) = system.child("Elements") {
            for element in &elements.children {
                match element.name.as_str() {
                    "Component" => components.push(component(element)?),
                    "System" => {
                        return Err(SsdError::Unsupported(format!(
                            "the nested system {}",
                            element.attribute("name").unwrap_or("?")
                        )));
                    }
                    other => {
                        return Err(SsdError::Unsupported(format!("the element <ssd:{other}>")));
                    }
                }
            }
        }
        if components.is_empty() {
            return Err(SsdError::Invalid("the system has no components".into()));
        }
        let mut connections = Vec::new();
        if let Some(list) = system.child("Connections") {
            for c in list.children_named("Connection") {
                let (Some(start_element), Some(end_element)) =
                    (c.attribute("startElement"), c.attribute("endElement"))
                else {
                    return Err(SsdError::Unsupported(
                        "a connection to a connector of the system itself".into(),
                    ));
                };
                if let Some(t) = c
                    .children
                    .iter()
                    .find(|t| t.name.ends_with("Transformation"))
                {
                    return Err(SsdError::Unsupported(format!(
                        "the {} of the connection {start_element}.{} → {end_element}.{}",
                        t.name,
                        c.attribute("startConnector").unwrap_or("?"),
                        c.attribute("endConnector").unwrap_or("?")
                    )));
                }
                connections.push(Connection {
                    start_element: start_element.to_string(),
                    start_connector: c.required("startConnector")?.to_string(),
                    end_element: end_element.to_string(),
                    end_connector: c.required("endConnector")?.to_string(),
                });
            }
        }
        let experiment = root.child("DefaultExperiment");
        let start_time = match experiment.and_then(|e| e.attribute("startTime")) {
            Some(_) => number(experiment.expect("checked"), "startTime")?,
            None => 0.0,
        };
        let stop_time = match experiment.and_then(|e| e.attribute("stopTime")) {
            Some(_) => Some(number(experiment.expect("checked"), "stopTime")?),
            None => None,
        };
        let step_size = experiment
            .and_then(|e| e.child("Annotations"))
            .into_iter()
            .flat_map(|a| a.children_named("Annotation"))
            .flat_map(|a| a.children_named("Algorithm"))
            .flat_map(|a| a.children_named("FixedStepAlgorithm"))
            .next()
            .map(|f| number(f, "baseStepSize"))
            .transpose()?;
        let structure = SystemStructure {
            name,
            components,
            connections,
            start_time,
            stop_time,
            step_size,
        };
        structure.check()?;
        Ok(structure)
    }

    /// Names are unique and every connection joins an existing output to an existing input,
    /// each input fed at most once.
    fn check(&self) -> Result<(), SsdError> {
        for (i, c) in self.components.iter().enumerate() {
            if self.components[..i].iter().any(|o| o.name == c.name) {
                return Err(SsdError::Invalid(format!(
                    "two components are named {}",
                    c.name
                )));
            }
        }
        for (i, c) in self.connections.iter().enumerate() {
            for (element, connector, kind) in [
                (&c.start_element, &c.start_connector, ConnectorKind::Output),
                (&c.end_element, &c.end_connector, ConnectorKind::Input),
            ] {
                let component = self
                    .components
                    .iter()
                    .find(|x| &x.name == element)
                    .ok_or_else(|| {
                        SsdError::Invalid(format!("a connection names no component {element}"))
                    })?;
                if let Some(k) = component
                    .connectors
                    .iter()
                    .find(|x| &x.name == connector)
                    .map(|x| x.kind)
                    && k != kind
                {
                    return Err(SsdError::Invalid(format!(
                        "the connection {}.{} → {}.{} joins {element}.{connector}, which is \
                         not an {}",
                        c.start_element,
                        c.start_connector,
                        c.end_element,
                        c.end_connector,
                        if kind == ConnectorKind::Output {
                            "output"
                        } else {
                            "input"
                        }
                    )));
                }
            }
            if self.connections[..i]
                .iter()
                .any(|o| o.end_element == c.end_element && o.end_connector == c.end_connector)
            {
                return Err(SsdError::Invalid(format!(
                    "the input {}.{} is fed by two connections",
                    c.end_element, c.end_connector
                )));
            }
        }
        Ok(())
    }

    /// The SSD text (SSP 1.0, with the OSP step-size annotation libcosim reads).
    pub fn to_xml(&self) -> String {
        let mut x = XmlLines::default();
        x.line(r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let root = format!(
            r#" version="1.0" name="{}"{NAMESPACES}"#,
            escape(&self.name)
        );
        x.element("ssd:SystemStructureDescription", &root, |x| {
            let name = format!(r#" name="{}""#, escape(&self.name));
            x.element("ssd:System", &name, |x| {
                x.element("ssd:Elements", "", |x| {
                    for c in &self.components {
                        component_xml(x, c);
                    }
                });
                x.element("ssd:Connections", "", |x| {
                    for c in &self.connections {
                        x.line(&format!(
                            r#"<ssd:Connection startElement="{}" startConnector="{}" endElement="{}" endConnector="{}"/>"#,
                            escape(&c.start_element),
                            escape(&c.start_connector),
                            escape(&c.end_element),
                            escape(&c.end_connector)
                        ));
                    }
                });
            });
            let stop = self
                .stop_time
                .map(|t| format!(r#" stopTime="{}""#, format_real(t)))
                .unwrap_or_default();
            let times = format!(r#" startTime="{}"{stop}"#, format_real(self.start_time));
            x.element("ssd:DefaultExperiment", &times, |x| {
                let Some(h) = self.step_size else {
                    return;
                };
                x.element("ssd:Annotations", "", |x| {
                    let osp = r#" type="com.opensimulationplatform""#;
                    x.element("ssc:Annotation", osp, |x| {
                        x.element("osp:Algorithm", "", |x| {
                            x.line(&format!(
                                r#"<osp:FixedStepAlgorithm baseStepSize="{}"/>"#,
                                format_real(h)
                            ));
                        });
                    });
                });
            });
        });
        x.text
    }
}

/// The namespace declarations of the root element, one a line under its name.
const NAMESPACES: &str = r#"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations""#;

/// One `<ssd:Component>`: its connectors and, when it has any, its inline parameter values.
fn component_xml(x: &mut XmlLines, c: &Component) {
    let attributes = format!(
        r#" name="{}" source="{}" type="application/x-fmu-sharedlibrary""#,
        escape(&c.name),
        escape(&c.source)
    );
    x.element("ssd:Component", &attributes, |x| {
        x.element("ssd:Connectors", "", |x| {
            for k in &c.connectors {
                let kind = match k.kind {
                    ConnectorKind::Input => "input",
                    ConnectorKind::Output => "output",
                    ConnectorKind::Parameter => "parameter",
                };
                x.line(&format!(
                    r#"<ssd:Connector name="{}" kind="{kind}"><ssc:{}/></ssd:Connector>"#,
                    escape(&k.name),
                    k.type_name
                ));
            }
        });
        if c.parameters.is_empty() {
            return;
        }
        let set = format!(r#" version="1.0" name="{}""#, escape(&c.name));
        x.element("ssd:ParameterBindings", "", |x| {
            x.element("ssd:ParameterBinding", "", |x| {
                x.element("ssd:ParameterValues", "", |x| {
                    x.element("ssv:ParameterSet", &set, |x| {
                        x.element("ssv:Parameters", "", |x| {
                            for (name, value) in &c.parameters {
                                parameter_xml(x, name, value);
                            }
                        });
                    });
                });
            });
        });
    });
}

/// One `<ssv:Parameter>` with its typed value.
fn parameter_xml(x: &mut XmlLines, name: &str, value: &ParameterValue) {
    let value = match value {
        ParameterValue::Real(v) => format!(r#"<ssv:Real value="{}"/>"#, format_real(*v)),
        ParameterValue::Integer(v) => format!(r#"<ssv:Integer value="{v}"/>"#),
        ParameterValue::Boolean(v) => format!(r#"<ssv:Boolean value="{v}"/>"#),
        ParameterValue::String(v) => format!(r#"<ssv:String value="{}"/>"#, escape(v)),
    };
    x.line(&format!(
        r#"<ssv:Parameter name="{}">{value}</ssv:Parameter>"#,
        escape(name)
    ));
}

/// XML text written one element a line, indented two spaces for each element it is inside;
/// an element's end tag is written by [`XmlLines::element`] itself, so it always matches.
#[derive(Default)]
struct XmlLines {
    text: String,
    depth: usize,
}

impl XmlLines {
    /// `line` at the current depth.
    fn line(&mut self, line: &str) {
        for _ in 0..self.depth {
            self.text.push_str("  ");
        }
        self.text.push_str(line);
        self.text.push('\n');
    }

    /// `<tag attributes>` (each attribute with its leading space, escaped by the caller), the
    /// content `inside` writes one level deeper, then `</tag>`.
    fn element(&mut self, tag: &str, attributes: &str, inside: impl FnOnce(&mut XmlLines)) {
        self.line(&format!("<{tag}{attributes}>"));
        self.depth += 1;
        inside(self);
        self.depth -= 1;
        self.line(&format!("</{tag}>"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SSD the interop tests give libcosim and fmpy.ssp (a file written by hand, not by
    /// this module).
    const INTEROP_SSD: &str = include_str!("../../../tests/interop/SystemStructure.ssd");

    #[test]
    fn reads_the_hand_written_interop_system() {
        let s = SystemStructure::parse(INTEROP_SSD).unwrap();
        assert_eq!(s.name, "FopidLoop");
        assert_eq!(
            s.components
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>(),
            ["controller", "plant"]
        );
        assert_eq!(s.components[0].source, "resources/FopidController.fmu");
        assert_eq!(
            s.components[0].parameters[1],
            ("Kp".to_string(), ParameterValue::Real(2.0))
        );
        assert_eq!(s.connections.len(), 2);
        assert_eq!(s.connections[1].end_connector, "measurement");
        assert_eq!(
            (s.start_time, s.stop_time, s.step_size),
            (0.0, Some(3.0), Some(0.001))
        );
    }

    #[test]
    fn what_it_writes_it_reads_back() {
        let s = SystemStructure::parse(INTEROP_SSD).unwrap();
        assert_eq!(SystemStructure::parse(&s.to_xml()).unwrap(), s);
    }

    #[test]
    fn unsupported_features_are_refused_by_name() {
        for (edit, needle) in [
            (
                INTEROP_SSD.replace(
                    r#"<ssd:ParameterBinding>"#,
                    r#"<ssd:ParameterBinding source="params.ssv">"#,
                ),
                "parameter file",
            ),
            (
                INTEROP_SSD.replace(
                    r#"endConnector="setpoint"/>"#,
                    r#"endConnector="setpoint"><ssc:LinearTransformation factor="2"/></ssd:Connection>"#,
                ),
                "LinearTransformation",
            ),
            (
                INTEROP_SSD.replace(
                    "<ssd:Elements>",
                    r#"<ssd:Elements><ssd:System name="inner"/>"#,
                ),
                "nested system inner",
            ),
            (
                INTEROP_SSD.replace(r#"endElement="plant""#, r#"endElement="nobody""#),
                "no component nobody",
            ),
            (INTEROP_SSD.replace("</ssd:System>", ""), "malformed"),
        ] {
            let e = SystemStructure::parse(&edit).unwrap_err().to_string();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
