//! Every number of a description read whole (beyond what `urdf-rs` checks): an attribute that
//! holds numbers must hold exactly its count of them and nothing else, so that a typo
//! (`xyz="0.0 abc 0.0 0.4"`, `mass value="2.6kg"`, `axis="1 y 0 0"`) is named instead of
//! dropped; and a description still holding xacro macros is named as such.

/// An attribute that holds numbers holding something else, or another count of them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{owner} `{name}`: <{element} {attribute}=\"{text}\">: {problem}")]
pub struct NumberError {
    /// What holds the element: `link`, `joint`, `material`, ...
    pub owner: &'static str,
    /// Its name.
    pub name: String,
    /// The element (`origin`, `mass`, ...).
    pub element: &'static str,
    /// The attribute (`xyz`, `value`, ...).
    pub attribute: &'static str,
    /// The attribute's text.
    pub text: String,
    /// What is wrong with it.
    pub problem: String,
}

/// What [`check_numbers`] found: `urdf.rs` makes it its `ChainError::Number` or `Xacro`.
#[derive(Debug)]
pub(crate) enum Unread {
    /// An attribute that does not read as its count of numbers.
    Number(NumberError),
    /// An unexpanded xacro construct.
    Xacro(String),
}

/// The attributes that hold numbers: element, attribute, how many numbers.
const NUMERIC: &[(&str, &str, usize)] = &[
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("axis", "xyz", 3),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("safety_controller", "soft_lower_limit", 1),
    ("safety_controller", "soft_upper_limit", 1),
    ("safety_controller", "k_position", 1),
    ("safety_controller", "k_velocity", 1),
    ("calibration", "rising", 1),
    ("calibration", "falling", 1),
    ("mimic", "multiplier", 1),
    ("mimic", "offset", 1),
    ("box", "size", 3),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("capsule", "radius", 1),
    ("capsule", "length", 1),
    ("sphere", "radius", 1),
    ("mesh", "scale", 3),
    ("color", "rgba", 4),
];

/// Check every numeric attribute of `urdf` (when it is well-formed XML: malformed XML is
/// `urdf-rs`'s to name) and refuse unexpanded xacro.
pub(crate) fn check_numbers(urdf: &str) -> Result<(), Unread> {
    let Ok(doc) = roxmltree::Document::parse(urdf) else {
        return Ok(());
    };
    for node in doc.descendants().filter(|n| n.is_element()) {
        if let Some(what) = xacro_in(&node) {
            return Err(Unread::Xacro(what));
        }
        let element = node.tag_name().name();
        for &(element, attribute, count) in NUMERIC.iter().filter(|(e, _, _)| *e == element) {
            let Some(text) = node.attribute(attribute) else {
                continue;
            };
            if let Some(problem) = numbers_problem(text, count) {
                let (owner, name) = owner_of(&node);
                return Err(Unread::Number(NumberError {
                    owner,
                    name,
                    element,
                    attribute,
                    text: text.to_owned(),
                    problem,
                }));
            }
        }
    }
    Ok(())
}

/// What is wrong with `text` as `count` numbers separated by white space, if anything.
fn numbers_problem(text: &str, count: usize) -> Option<String> {
    let tokens: Vec<&str> = text.split_whitespace().collect();
    if let Some(bad) = tokens.iter().find(|t| t.parse::<f64>().is_err()) {
        return Some(format!("`{bad}` is not a number"));
    }
    (tokens.len() != count).then(|| {
        let numbers = |n: usize| if n == 1 { "number" } else { "numbers" };
        format!(
            "expected {count} {}, found {}",
            numbers(count),
            tokens.len()
        )
    })
}

/// The link or joint (or top-level material) an element belongs to, by kind and name.
fn owner_of(node: &roxmltree::Node) -> (&'static str, String) {
    for a in node.ancestors() {
        let kind = match a.tag_name().name() {
            "link" => "link",
            "joint" => "joint",
            "material" if a.parent().is_some_and(|p| p.has_tag_name("robot")) => "material",
            "transmission" => "transmission",
            "gazebo" => "gazebo element",
            _ => continue,
        };
        return (kind, a.attribute("name").unwrap_or("").to_owned());
    }
    ("robot", String::new())
}

/// An unexpanded xacro construct on this element: an element of the xacro namespace or a
/// `${...}` / `$(...)` substitution in an attribute.
fn xacro_in(node: &roxmltree::Node) -> Option<String> {
    let tag = node.tag_name();
    if tag.namespace().is_some_and(|ns| ns.contains("xacro")) {
        return Some(format!("the element <xacro:{}>", tag.name()));
    }
    node.attributes()
        .find(|a| a.value().contains("${") || a.value().contains("$("))
        .map(|a| format!("`{}=\"{}\"` on <{}>", a.name(), a.value(), tag.name()))
}
