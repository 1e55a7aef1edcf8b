//! A protobuf message read as JSON through the schema it was written under: the
//! `FileDescriptorSet` a Foxglove channel carries (the SDK's well-known schemas and swivel's
//! derived records alike). Every field of the schema is present in the result (proto3 defaults
//! where the message left it out), every field of the message must be in the schema, and bytes
//! come out base64, so a test checks a message's numbers against the schema it claims, not
//! against a struct of its own.
#![allow(dead_code)] // each test file uses a part

use std::collections::BTreeMap;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use foxglove::prost_types::field_descriptor_proto::{Label, Type};
use foxglove::prost_types::{DescriptorProto, FileDescriptorSet};
use prost::Message as _;
use serde_json::{Map, Value, json};

/// The message types of one schema, by full name (`.package.Name`).
pub struct Schema {
    types: BTreeMap<String, DescriptorProto>,
    root: String,
}

impl Schema {
    /// The schema of a channel: `name` (`package.Name`) in the encoded `FileDescriptorSet`.
    pub fn parse(name: &str, data: &[u8]) -> Result<Schema, String> {
        let set =
            FileDescriptorSet::decode(data).map_err(|e| format!("not a descriptor set: {e}"))?;
        let mut types = BTreeMap::new();
        for file in &set.file {
            let package = file.package.clone().unwrap_or_default();
            for m in &file.message_type {
                collect(&format!(".{package}"), m, &mut types);
            }
        }
        let root = format!(".{name}");
        if !types.contains_key(&root) {
            return Err(format!("{name} is not in its own schema"));
        }
        Ok(Schema { types, root })
    }

    /// `bytes` as a JSON object under the schema's root message.
    pub fn decode(&self, bytes: &[u8]) -> Result<Value, String> {
        self.message(&self.root, bytes)
    }

    fn message(&self, name: &str, mut bytes: &[u8]) -> Result<Value, String> {
        let desc = &self.types[name];
        let mut out = Map::new();
        for f in &desc.field {
            let default = if f.label() == Label::Repeated {
                json!([])
            } else {
                match f.r#type() {
                    Type::Message => Value::Null,
                    Type::String => json!(""),
                    Type::Bytes => json!(""),
                    Type::Bool => json!(false),
                    Type::Double | Type::Float => json!(0.0),
                    _ => json!(0),
                }
            };
            out.insert(f.name().to_owned(), default);
        }
        while !bytes.is_empty() {
            let key = varint(&mut bytes)?;
            let (number, wire) = ((key >> 3) as i32, key & 7);
            let f = desc
                .field
                .iter()
                .find(|f| f.number() == number)
                .ok_or_else(|| format!("{name}: field {number} is not in the schema"))?;
            let repeated = f.label() == Label::Repeated;
            let mut values = Vec::new();
            match (wire, f.r#type()) {
                (2, Type::Message) => {
                    let body = take(&mut bytes)?;
                    values.push(self.message(f.type_name(), body)?);
                }
                (2, Type::String) => {
                    let body = take(&mut bytes)?;
                    let s = std::str::from_utf8(body).map_err(|e| format!("{name}: {e}"))?;
                    values.push(json!(s));
                }
                (2, Type::Bytes) => values.push(json!(BASE64.encode(take(&mut bytes)?))),
                // A packed repeated scalar.
                (2, t) if repeated => {
                    let mut body = take(&mut bytes)?;
                    while !body.is_empty() {
                        values.push(scalar(t, scalar_wire(t), &mut body)?);
                    }
                }
                (w, t) if w == scalar_wire(t) => values.push(scalar(t, w, &mut bytes)?),
                (w, t) => return Err(format!("{name}.{}: wire type {w} for {t:?}", f.name())),
            }
            let slot = out.get_mut(f.name()).expect("every field has a default");
            if repeated {
                slot.as_array_mut().expect("an array").extend(values);
            } else if let Some(v) = values.pop() {
                *slot = v;
            }
        }
        Ok(Value::Object(out))
    }
}

fn collect(scope: &str, m: &DescriptorProto, types: &mut BTreeMap<String, DescriptorProto>) {
    let name = format!("{scope}.{}", m.name());
    for nested in &m.nested_type {
        collect(&name, nested, types);
    }
    types.insert(name, m.clone());
}

fn scalar_wire(t: Type) -> u64 {
    match t {
        Type::Double | Type::Fixed64 | Type::Sfixed64 => 1,
        Type::Float | Type::Fixed32 | Type::Sfixed32 => 5,
        Type::String | Type::Bytes | Type::Message | Type::Group => 2,
        _ => 0,
    }
}

fn scalar(t: Type, wire: u64, bytes: &mut &[u8]) -> Result<Value, String> {
    Ok(match (wire, t) {
        (1, Type::Double) => json!(f64::from_le_bytes(fixed::<8>(bytes)?)),
        (1, _) => json!(u64::from_le_bytes(fixed::<8>(bytes)?)),
        (5, Type::Float) => json!(f32::from_le_bytes(fixed::<4>(bytes)?) as f64),
        (5, _) => json!(u32::from_le_bytes(fixed::<4>(bytes)?)),
        (0, Type::Bool) => json!(varint(bytes)? != 0),
        (0, Type::Int32 | Type::Int64 | Type::Enum) => json!(varint(bytes)? as i64),
        (0, Type::Sint32 | Type::Sint64) => {
            let v = varint(bytes)?;
            json!(((v >> 1) as i64) ^ -((v & 1) as i64))
        }
        (0, _) => json!(varint(bytes)?),
        (w, t) => return Err(format!("wire type {w} for {t:?}")),
    })
}

fn varint(bytes: &mut &[u8]) -> Result<u64, String> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let (&b, rest) = bytes.split_first().ok_or("a varint runs past the end")?;
        *bytes = rest;
        v |= u64::from(b & 0x7f) << shift;
        if b & 0x80 == 0 {
            return Ok(v);
        }
    }
    Err("a varint longer than 10 bytes".to_owned())
}

fn take<'a>(bytes: &mut &'a [u8]) -> Result<&'a [u8], String> {
    let n = varint(bytes)? as usize;
    if n > bytes.len() {
        return Err(format!("a field of {n} bytes runs past the end"));
    }
    let (body, rest) = bytes.split_at(n);
    *bytes = rest;
    Ok(body)
}

fn fixed<const N: usize>(bytes: &mut &[u8]) -> Result<[u8; N], String> {
    if bytes.len() < N {
        return Err("a fixed field runs past the end".to_owned());
    }
    let (head, rest) = bytes.split_at(N);
    *bytes = rest;
    Ok(head.try_into().expect("N bytes"))
}
