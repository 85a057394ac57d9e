//! PLY reading (ASCII and binary, either endianness) through `ply-rs-bw`.
//!
//! Reads the `vertex` element's `x y z`, its `nx ny nz` and `u v` (or `s t`,
//! `texture_u texture_v`) where all are present, and the `face` element's
//! `vertex_indices` (or `vertex_index`) lists, fanned into triangles. The header's
//! element counts are checked against the file's size before the body is read, so a
//! truncated or lying file fails at once instead of allocating for it.

use crate::error::{ReadError, ReadErrorKind};
use crate::scene::Scene;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{DefaultElement, ElementDef, Encoding, Property, PropertyType, ScalarType};
use shardkit::{Mesh, MeshBuffers};
use std::fs;
use std::io::Cursor;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;

/// Reads a `.ply` file as a scene of one object named after the file.
pub fn read_ply(path: &Path) -> Result<Scene, ReadError> {
    let bytes = fs::read(path).map_err(|e| ReadError::new(path, ReadErrorKind::Open(e)))?;
    let parsed = panic::catch_unwind(AssertUnwindSafe(|| read_bytes(path, &bytes)));
    parsed.unwrap_or_else(|_| {
        Err(ReadError::new(
            path,
            ReadErrorKind::Parse {
                line: None,
                message: "the PLY parser failed on this file".into(),
            },
        ))
    })
}

fn parse_error(path: &Path, e: &ply_rs_bw::parser::ParseError) -> ReadError {
    // The parser's message repeats its line number ("Line 12: …"); keep it once.
    let message = e.to_string();
    let message = match e.line() {
        Some(l) => message
            .strip_prefix(&format!("Line {l}: "))
            .unwrap_or(&message)
            .to_owned(),
        None => message,
    };
    ReadError::new(
        path,
        ReadErrorKind::Parse {
            line: e.line(),
            message: format!(
                "not a valid PLY file: {}",
                message
                    .lines()
                    .map(str::trim)
                    .collect::<Vec<_>>()
                    .join(" ")
                    .chars()
                    .take(240)
                    .collect::<String>()
            ),
        },
    )
}

fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// The fewest bytes an element can take in `encoding`.
fn min_element_bytes(e: &ElementDef, encoding: &Encoding) -> usize {
    e.properties
        .values()
        .map(|p| match (&p.data_type, encoding) {
            // A digit and a separator.
            (_, Encoding::Ascii) => 2,
            (PropertyType::Scalar(t), _) => scalar_size(t),
            (PropertyType::List(count, _), _) => scalar_size(count),
        })
        .sum()
}

fn read_bytes(path: &Path, bytes: &[u8]) -> Result<Scene, ReadError> {
    let parser = Parser::<DefaultElement>::new();
    let mut reader = Reader::new(Cursor::new(bytes));
    let header = parser
        .read_header(&mut reader)
        .map_err(|e| parse_error(path, &e))?;
    let body = bytes.len() - (reader.get_ref().position() as usize).min(bytes.len());
    let mut need = 0usize;
    for e in header.elements.values() {
        need = e
            .count
            .checked_mul(min_element_bytes(e, &header.encoding))
            .and_then(|n| n.checked_add(need))
            .unwrap_or(usize::MAX);
    }
    if need > body {
        return Err(ReadError::invalid(
            path,
            "header",
            format!(
                "its element counts need at least {need} bytes, but only {body} follow (truncated?)"
            ),
        ));
    }
    let header_lines = bytes[..bytes.len() - body]
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    let payload = parser
        .read_payload(&mut reader, &header)
        .map_err(|e| parse_error(path, &e))?;
    // Where an element sits, for messages: a line in ASCII, an index in binary.
    let ascii = matches!(header.encoding, Encoding::Ascii);
    let mut first_line = std::collections::HashMap::new();
    let mut line = header_lines + 1;
    for (name, e) in &header.elements {
        first_line.insert(name.clone(), line);
        line += e.count;
    }
    let at = |element: &str, k: usize| {
        if ascii {
            format!("line {} ({element} {k})", first_line[element] + k)
        } else {
            format!("{element} {k}")
        }
    };
    let vertices = payload
        .get("vertex")
        .ok_or_else(|| ReadError::invalid(path, "header", "no `vertex` element"))?;
    let faces = payload
        .get("face")
        .filter(|f| !f.is_empty())
        .ok_or_else(|| ReadError::new(path, ReadErrorKind::NoTriangles))?;
    let vertex_def = &header.elements["vertex"];
    let has = |names: &[&str]| names.iter().all(|n| vertex_def.properties.contains_key(*n));
    if !has(&["x", "y", "z"]) {
        return Err(ReadError::invalid(
            path,
            "header",
            "the `vertex` element lacks x, y or z",
        ));
    }
    let uv_names = [["u", "v"], ["s", "t"], ["texture_u", "texture_v"]]
        .into_iter()
        .find(|n| has(n));
    let with_normals = has(&["nx", "ny", "nz"]);
    let mut positions = Vec::with_capacity(vertices.len());
    let mut normals = with_normals.then(|| Vec::with_capacity(vertices.len()));
    let mut uvs = uv_names.map(|_| Vec::with_capacity(vertices.len()));
    for (k, v) in vertices.iter().enumerate() {
        let get = |name: &str| {
            v.get(name).and_then(scalar).ok_or_else(|| {
                ReadError::invalid(path, at("vertex", k), format!("`{name}` is not a number"))
            })
        };
        positions.push([get("x")?, get("y")?, get("z")?].map(|c| c as f32));
        if let Some(ns) = &mut normals {
            ns.push([get("nx")?, get("ny")?, get("nz")?].map(|c| c as f32));
        }
        if let (Some(ts), Some([u, w])) = (&mut uvs, uv_names) {
            ts.push([get(u)?, get(w)?].map(|c| c as f32));
        }
    }
    let list_name = ["vertex_indices", "vertex_index"]
        .into_iter()
        .find(|n| header.elements["face"].properties.contains_key(*n))
        .ok_or_else(|| {
            ReadError::invalid(
                path,
                "header",
                "the `face` element has no vertex_indices list",
            )
        })?;
    let n = positions.len();
    let mut indices = Vec::with_capacity(faces.len() * 3);
    for (k, f) in faces.iter().enumerate() {
        let list = f.get(list_name).and_then(int_list).ok_or_else(|| {
            ReadError::invalid(
                path,
                at("face", k),
                format!("`{list_name}` is not a list of integers"),
            )
        })?;
        if list.len() < 3 {
            return Err(ReadError::invalid(
                path,
                at("face", k),
                format!("has {} vertices; a face needs at least 3", list.len()),
            ));
        }
        if let Some(&i) = list.iter().find(|&&i| i < 0 || i as usize >= n) {
            return Err(ReadError::invalid(
                path,
                at("face", k),
                format!("refers to vertex {i}, but there are only {n}"),
            ));
        }
        for j in 2..list.len() {
            indices.extend([list[0], list[j - 1], list[j]].map(|i| i as u32));
        }
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "ply".into());
    let mesh = Mesh::from_buffers(MeshBuffers {
        positions,
        normals,
        uvs,
        indices,
        materials: None,
    })
    .map_err(|e| ReadError::mesh(path, &name, e))?;
    Ok(Scene::single(&name, mesh))
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(x) => x as f64,
        Property::UChar(x) => x as f64,
        Property::Short(x) => x as f64,
        Property::UShort(x) => x as f64,
        Property::Int(x) => x as f64,
        Property::UInt(x) => x as f64,
        Property::Float(x) => x as f64,
        Property::Double(x) => x,
        _ => return None,
    })
}

fn int_list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
        _ => return None,
    })
}
