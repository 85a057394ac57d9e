//! Options as plain data: a JS options object is read once into a [`Value`] tree, so that
//! the option parsing (`options.rs`) is plain Rust, testable off wasm.

use crate::error::BindError;

/// A JSON-like value read from JS.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `undefined` or `null`: treated as absent.
    Null,
    /// A boolean.
    Bool(bool),
    /// A number.
    Number(f64),
    /// A string.
    String(String),
    /// An array or typed array.
    List(Vec<Value>),
    /// A plain object's own enumerable properties, in order.
    Map(Vec<(String, Value)>),
}

/// How deep options may nest (`{ voronoiOptions: { seedPoints: [{ x }] } }` is 4).
pub const MAX_DEPTH: usize = 6;

impl Value {
    /// The value under `key` of a map; `None` where absent, `null` or `undefined`, or where
    /// `self` is not a map.
    pub fn get(&self, key: &str) -> Option<&Value> {
        match self {
            Value::Map(entries) => entries
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v)
                .filter(|v| !matches!(v, Value::Null)),
            _ => None,
        }
    }

    /// The keys of a map whose value is not `null` or `undefined`.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        let entries: &[(String, Value)] = match self {
            Value::Map(entries) => entries,
            _ => &[],
        };
        entries
            .iter()
            .filter(|(_, v)| !matches!(v, Value::Null))
            .map(|(k, _)| k.as_str())
    }

    /// A short name of the value's type, for error messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Null => "null",
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::String(_) => "a string",
            Value::List(_) => "an array",
            Value::Map(_) => "an object",
        }
    }
}

/// Reads a JS value into a [`Value`]: arrays and typed arrays become lists, other objects
/// their own enumerable properties. Functions, symbols and BigInts are refused, and so is
/// nesting deeper than [`MAX_DEPTH`] (which also stops cycles).
pub fn from_js(js: &wasm_bindgen::JsValue) -> Result<Value, BindError> {
    read(js, 0)
}

fn read(js: &wasm_bindgen::JsValue, depth: usize) -> Result<Value, BindError> {
    use wasm_bindgen::JsCast;
    if js.is_undefined() || js.is_null() {
        return Ok(Value::Null);
    }
    if let Some(b) = js.as_bool() {
        return Ok(Value::Bool(b));
    }
    if let Some(x) = js.as_f64() {
        return Ok(Value::Number(x));
    }
    if let Some(s) = js.as_string() {
        return Ok(Value::String(s));
    }
    if js.is_function() || js.is_symbol() || js.is_bigint() {
        return Err(BindError::options(format!(
            "options may hold only numbers, booleans, strings, arrays and objects, not {}",
            if js.is_function() {
                "a function"
            } else if js.is_symbol() {
                "a symbol"
            } else {
                "a BigInt"
            }
        )));
    }
    if depth >= MAX_DEPTH {
        return Err(BindError::options(format!(
            "options nest deeper than {MAX_DEPTH} levels"
        )));
    }
    if js_sys::ArrayBuffer::is_view(js) && !js.is_instance_of::<js_sys::DataView>() {
        // A typed array: read it as numbers at once (BigInt arrays are refused above by
        // their items).
        let items = js_sys::Array::from(js);
        return items
            .iter()
            .map(|v| read(&v, depth + 1))
            .collect::<Result<_, _>>()
            .map(Value::List);
    }
    if js_sys::Array::is_array(js) {
        let items: &js_sys::Array = js.unchecked_ref();
        return items
            .iter()
            .map(|v| read(&v, depth + 1))
            .collect::<Result<_, _>>()
            .map(Value::List);
    }
    let object: &js_sys::Object = js.unchecked_ref();
    let mut entries = Vec::new();
    for entry in js_sys::Object::entries(object).iter() {
        let pair: js_sys::Array = entry.unchecked_into();
        let key = pair.get(0).as_string().unwrap_or_default();
        entries.push((key, read(&pair.get(1), depth + 1)?));
    }
    Ok(Value::Map(entries))
}
