//! PLY reading (ASCII and binary, either endianness): the header through `ply-rs-bw`,
//! the body in one streaming pass of our own, straight into the mesh's buffers.
//!
//! Reads the `vertex` element's `x y z`, its `nx ny nz` and `u v` (or `s t`,
//! `texture_u texture_v`) where all are present, and the `face` element's
//! `vertex_indices` (or `vertex_index`) lists, fanned into triangles. Every scalar type
//! of the format is read for any property, lists with any count and item type; other
//! properties and elements are checked and skipped. The header's element counts are
//! checked against the file's size before the body is read, so a truncated or lying
//! file fails at once instead of allocating for it; past that, nothing is allocated but
//! the output buffers, whose capacity the file's size bounds too.
//!
//! An ASCII body has one element per line, as `ply-rs-bw` (and every writer) has it:
//! numbers separated by spaces or tabs, each of the form `-1`, `2.5` or `3e-4`.

use crate::error::{ReadError, ReadErrorKind};
use crate::scene::Scene;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{DefaultElement, ElementDef, Encoding, PropertyType, ScalarType};
use shardkit::{Mesh, MeshBuffers};
use std::fs;
use std::io::Cursor;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;

/// Reads a `.ply` file as a scene of one object named after the file.
pub fn read_ply(path: &Path) -> Result<Scene, ReadError> {
    let bytes = fs::read(path).map_err(|e| ReadError::new(path, ReadErrorKind::Open(e)))?;
    // The reader below does not panic; the guard stays for the header parser's sake.
    let parsed = panic::catch_unwind(AssertUnwindSafe(|| read_buffers(path, &bytes)));
    // The file's bytes are not needed past here: free them before the mesh is built.
    drop(bytes);
    let buffers = parsed.unwrap_or_else(|_| {
        Err(ReadError::new(
            path,
            ReadErrorKind::Parse {
                line: None,
                message: "the PLY parser failed on this file".into(),
            },
        ))
    })?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "ply".into());
    let mesh = Mesh::from_buffers(buffers).map_err(|e| ReadError::mesh(path, &name, e))?;
    Ok(Scene::single(&name, mesh))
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

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn of(t: &ScalarType) -> Scalar {
        match t {
            ScalarType::Char => Scalar::I8,
            ScalarType::UChar => Scalar::U8,
            ScalarType::Short => Scalar::I16,
            ScalarType::UShort => Scalar::U16,
            ScalarType::Int => Scalar::I32,
            ScalarType::UInt => Scalar::U32,
            ScalarType::Float => Scalar::F32,
            ScalarType::Double => Scalar::F64,
        }
    }

    /// Bytes in a binary body.
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The name the PLY header gives it.
    fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "char",
            Scalar::U8 => "uchar",
            Scalar::I16 => "short",
            Scalar::U16 => "ushort",
            Scalar::I32 => "int",
            Scalar::U32 => "uint",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        }
    }
}

/// The fewest bytes an element can take in `encoding`.
fn min_element_bytes(e: &ElementDef, encoding: &Encoding) -> usize {
    e.properties
        .values()
        .map(|p| match (&p.data_type, encoding) {
            // A digit and a separator.
            (_, Encoding::Ascii) => 2,
            (PropertyType::Scalar(t), _) => Scalar::of(t).size(),
            (PropertyType::List(count, _), _) => Scalar::of(count).size(),
        })
        .sum()
}

/// What the reader does with one property of an element.
#[derive(Clone, Copy, Debug)]
enum Role {
    /// Read (and so checked) and dropped.
    Skip,
    /// A vertex attribute, by its slot in `x y z nx ny nz u v`.
    Attribute(usize),
    /// The face's list of vertex indices.
    Corners,
}

/// How one property is stored.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

/// How to read one element: its properties in the order of the file.
struct Plan<'h> {
    name: &'h str,
    count: usize,
    props: Vec<(Kind, Role)>,
    /// Where its first element sits, for messages: a line in ASCII.
    first_line: usize,
}

impl Plan<'_> {
    fn is_vertex(&self) -> bool {
        self.name == "vertex"
    }
}

/// Why the body could not be read at the current element; the caller adds which.
struct Fault(String);

impl Fault {
    fn eof() -> Fault {
        Fault("the file ends inside it (truncated?)".into())
    }
}

/// The body of a PLY file, one element at a time.
trait Body {
    /// Moves to the next element (in ASCII, its line).
    fn begin(&mut self) -> Result<(), Fault>;
    /// The next scalar, of type `t`.
    fn scalar(&mut self, t: Scalar) -> Result<f64, Fault>;
    /// The next list length, of type `count`, of a list of `item`s.
    fn count(&mut self, count: Scalar, item: Scalar) -> Result<usize, Fault>;
    /// Passes over the `n` items of a list whose length was just read.
    fn skip_list(&mut self, n: usize, item: Scalar) -> Result<(), Fault>;
    /// Finishes the element.
    fn end(&mut self) -> Result<(), Fault>;
}

/// A binary body, big endian if `BIG`.
struct Binary<'a, const BIG: bool> {
    bytes: &'a [u8],
    pos: usize,
}

impl<const BIG: bool> Binary<'_, BIG> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], Fault> {
        let b = self
            .bytes
            .get(self.pos..self.pos.saturating_add(N))
            .ok_or_else(Fault::eof)?;
        self.pos += N;
        let mut a = [0; N];
        a.copy_from_slice(b);
        Ok(a)
    }
}

macro_rules! from_bytes {
    ($t:ty, $b:expr) => {
        if BIG {
            <$t>::from_be_bytes($b)
        } else {
            <$t>::from_le_bytes($b)
        }
    };
}

impl<const BIG: bool> Body for Binary<'_, BIG> {
    fn begin(&mut self) -> Result<(), Fault> {
        Ok(())
    }

    #[inline]
    fn scalar(&mut self, t: Scalar) -> Result<f64, Fault> {
        Ok(match t {
            Scalar::I8 => f64::from(i8::from_ne_bytes(self.take()?)),
            Scalar::U8 => f64::from(self.take::<1>()?[0]),
            Scalar::I16 => f64::from(from_bytes!(i16, self.take()?)),
            Scalar::U16 => f64::from(from_bytes!(u16, self.take()?)),
            Scalar::I32 => f64::from(from_bytes!(i32, self.take()?)),
            Scalar::U32 => f64::from(from_bytes!(u32, self.take()?)),
            Scalar::F32 => f64::from(from_bytes!(f32, self.take()?)),
            Scalar::F64 => from_bytes!(f64, self.take()?),
        })
    }

    #[inline]
    fn count(&mut self, count: Scalar, item: Scalar) -> Result<usize, Fault> {
        if !count.is_integer() {
            return Err(Fault(format!(
                "a list's length is declared {}, not an integer type",
                count.name()
            )));
        }
        let n = self.scalar(count)?;
        if n < 0.0 {
            return Err(Fault(format!("a list's length is negative ({n})")));
        }
        // An integer of at most 32 bits: exact.
        let n = n as usize;
        let left = self.bytes.len() - self.pos;
        if n.saturating_mul(item.size()) > left {
            return Err(Fault(format!(
                "a list of {n} {}s runs past the end of the file ({left} bytes left)",
                item.name()
            )));
        }
        Ok(n)
    }

    fn skip_list(&mut self, n: usize, item: Scalar) -> Result<(), Fault> {
        // `count` checked that the items are there.
        self.pos = self
            .pos
            .saturating_add(n * item.size())
            .min(self.bytes.len());
        Ok(())
    }

    fn end(&mut self) -> Result<(), Fault> {
        Ok(())
    }
}

/// An ASCII body: one element a line.
struct Ascii<'a> {
    bytes: &'a [u8],
    /// The start of the next line.
    pos: usize,
    /// The current line, without its line break.
    line: &'a [u8],
}

/// Whether `t` has the form `ply-rs-bw` accepts: `[-+]?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?`.
fn is_number(t: &[u8]) -> bool {
    let digits = |t: &[u8]| t.iter().take_while(|b| b.is_ascii_digit()).count();
    let mut i = usize::from(matches!(t.first(), Some(b'-' | b'+')));
    let n = digits(&t[i..]);
    if n == 0 {
        return false;
    }
    i += n;
    if t.get(i) == Some(&b'.') {
        let n = digits(&t[i + 1..]);
        if n == 0 {
            return false;
        }
        i += 1 + n;
    }
    if matches!(t.get(i), Some(b'e' | b'E')) {
        i += 1;
        i += usize::from(matches!(t.get(i), Some(b'-' | b'+')));
        let n = digits(&t[i..]);
        if n == 0 {
            return false;
        }
        i += n;
    }
    i == t.len()
}

/// A token for a message: at most 40 characters of it.
fn shown(t: &[u8]) -> String {
    let s = String::from_utf8_lossy(t);
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.into_owned(),
    }
}

impl<'a> Ascii<'a> {
    /// The next token of the line, checked to be a number.
    fn token(&mut self) -> Result<Option<&'a str>, Fault> {
        let line = self.line;
        let start = line
            .iter()
            .position(|&b| b != b' ' && b != b'\t')
            .unwrap_or(line.len());
        let len = line[start..]
            .iter()
            .position(|&b| b == b' ' || b == b'\t')
            .unwrap_or(line.len() - start);
        let t = &line[start..start + len];
        self.line = &line[start + len..];
        if t.is_empty() {
            return Ok(None);
        }
        if !is_number(t) {
            return Err(Fault(format!("`{}` is not a number", shown(t))));
        }
        // Digits, signs, a dot and an `e`: ASCII.
        std::str::from_utf8(t)
            .map(Some)
            .map_err(|_| Fault(format!("`{}` is not a number", shown(t))))
    }

    fn next(&mut self, what: &str) -> Result<&'a str, Fault> {
        self.token()?
            .ok_or_else(|| Fault(format!("the line ends before its {what}")))
    }
}

fn parse<T: std::str::FromStr>(s: &str, t: Scalar) -> Result<T, Fault> {
    s.parse().map_err(|_| {
        Fault(format!(
            "`{}` is not a valid {}",
            shown(s.as_bytes()),
            t.name()
        ))
    })
}

impl Body for Ascii<'_> {
    fn begin(&mut self) -> Result<(), Fault> {
        let rest = &self.bytes[self.pos.min(self.bytes.len())..];
        if rest.is_empty() {
            return Err(Fault("the file ends before it (truncated?)".into()));
        }
        let (line, next) = match rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&rest[..i], self.pos + i + 1),
            None => (rest, self.bytes.len()),
        };
        self.line = line.strip_suffix(b"\r").unwrap_or(line);
        self.pos = next;
        Ok(())
    }

    fn scalar(&mut self, t: Scalar) -> Result<f64, Fault> {
        let s = self.next(t.name())?;
        Ok(match t {
            Scalar::I8 => f64::from(parse::<i8>(s, t)?),
            Scalar::U8 => f64::from(parse::<u8>(s, t)?),
            Scalar::I16 => f64::from(parse::<i16>(s, t)?),
            Scalar::U16 => f64::from(parse::<u16>(s, t)?),
            Scalar::I32 => f64::from(parse::<i32>(s, t)?),
            Scalar::U32 => f64::from(parse::<u32>(s, t)?),
            Scalar::F32 => f64::from(parse::<f32>(s, t)?),
            Scalar::F64 => parse::<f64>(s, t)?,
        })
    }

    fn count(&mut self, _count: Scalar, _item: Scalar) -> Result<usize, Fault> {
        // As `ply-rs-bw` read it: any non-negative integer, whatever the declared type.
        let s = self.next("list length")?;
        s.parse()
            .map_err(|_| Fault(format!("`{}` is not a list length", shown(s.as_bytes()))))
    }

    fn skip_list(&mut self, n: usize, item: Scalar) -> Result<(), Fault> {
        for _ in 0..n {
            self.scalar(item)?;
        }
        Ok(())
    }

    fn end(&mut self) -> Result<(), Fault> {
        // Numbers past the element's are allowed, as `ply-rs-bw` allowed them.
        while self.token()?.is_some() {}
        Ok(())
    }
}

/// The output buffers, filled as the body is read.
struct Out {
    positions: Vec<[f32; 3]>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Option<Vec<[f32; 2]>>,
    indices: Vec<u32>,
}

/// Where element `k` of `plan` is, for messages: a line in ASCII, an index in binary.
fn at(ascii: bool, plan: &Plan, k: usize) -> String {
    if ascii {
        format!(
            "line {} ({} {k})",
            plan.first_line.saturating_add(k),
            plan.name
        )
    } else {
        format!("{} {k}", plan.name)
    }
}

fn read_body<B: Body>(
    path: &Path,
    body: &mut B,
    ascii: bool,
    plans: &[Plan],
    vertices: usize,
    out: &mut Out,
) -> Result<(), ReadError> {
    for plan in plans {
        // Nothing to read, and binary ones take no bytes: no loop over a lying count.
        if plan.props.is_empty() && !ascii {
            continue;
        }
        for k in 0..plan.count {
            let fault = |f: Fault| {
                ReadError::new(
                    path,
                    ReadErrorKind::Parse {
                        line: ascii.then(|| plan.first_line.saturating_add(k)),
                        message: format!("not a valid PLY file: {} {k}: {}", plan.name, f.0),
                    },
                )
            };
            body.begin().map_err(fault)?;
            let mut attr = [0f64; 8];
            for &(kind, role) in &plan.props {
                match (kind, role) {
                    (Kind::Scalar(t), Role::Attribute(slot)) => {
                        attr[slot] = body.scalar(t).map_err(fault)?;
                    }
                    (Kind::Scalar(t), _) => {
                        body.scalar(t).map_err(fault)?;
                    }
                    (Kind::List { count, item }, Role::Corners) => {
                        let n = body.count(count, item).map_err(fault)?;
                        if n < 3 {
                            return Err(ReadError::invalid(
                                path,
                                at(ascii, plan, k),
                                format!("has {n} vertices; a face needs at least 3"),
                            ));
                        }
                        let mut corner = || -> Result<u32, ReadError> {
                            let i = body.scalar(item).map_err(fault)?;
                            // An integer of at most 32 bits: exact.
                            if i < 0.0 || i >= vertices as f64 {
                                return Err(ReadError::invalid(
                                    path,
                                    at(ascii, plan, k),
                                    format!(
                                        "refers to vertex {}, but there are only {vertices}",
                                        i as i64
                                    ),
                                ));
                            }
                            Ok(i as u32)
                        };
                        let first = corner()?;
                        let mut last = corner()?;
                        for _ in 2..n {
                            let next = corner()?;
                            out.indices.extend([first, last, next]);
                            last = next;
                        }
                    }
                    (Kind::List { count, item }, _) => {
                        let n = body.count(count, item).map_err(fault)?;
                        body.skip_list(n, item).map_err(fault)?;
                    }
                }
            }
            body.end().map_err(fault)?;
            if plan.is_vertex() {
                let a = attr.map(|c| c as f32);
                out.positions.push([a[0], a[1], a[2]]);
                if let Some(ns) = &mut out.normals {
                    ns.push([a[3], a[4], a[5]]);
                }
                if let Some(ts) = &mut out.uvs {
                    ts.push([a[6], a[7]]);
                }
            }
        }
    }
    Ok(())
}

/// The mesh buffers of a PLY file's bytes.
fn read_buffers(path: &Path, bytes: &[u8]) -> Result<MeshBuffers, ReadError> {
    let parser = Parser::<DefaultElement>::new();
    let mut reader = Reader::new(Cursor::new(bytes));
    let header = parser
        .read_header(&mut reader)
        .map_err(|e| parse_error(path, &e))?;
    let head = (reader.get_ref().position() as usize).min(bytes.len());
    let body = bytes.len() - head;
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
    let ascii = matches!(header.encoding, Encoding::Ascii);
    let vertex_def = header
        .elements
        .get("vertex")
        .ok_or_else(|| ReadError::invalid(path, "header", "no `vertex` element"))?;
    let face_def = header
        .elements
        .get("face")
        .filter(|f| f.count > 0)
        .ok_or_else(|| ReadError::new(path, ReadErrorKind::NoTriangles))?;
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
    // The attributes read, by slot.
    let mut wanted = vec![(0, "x"), (1, "y"), (2, "z")];
    if with_normals {
        wanted.extend([(3, "nx"), (4, "ny"), (5, "nz")]);
    }
    if let Some([u, v]) = uv_names {
        wanted.extend([(6, u), (7, v)]);
    }
    let list_name = ["vertex_indices", "vertex_index"]
        .into_iter()
        .find(|n| face_def.properties.contains_key(*n));

    // Where each element starts, for messages: a line in ASCII.
    let mut line = bytes[..head].iter().filter(|&&b| b == b'\n').count() + 1;
    let mut plans = Vec::with_capacity(header.elements.len());
    for (name, e) in &header.elements {
        let mut props = Vec::with_capacity(e.properties.len());
        for (pname, p) in &e.properties {
            let kind = match &p.data_type {
                PropertyType::Scalar(t) => Kind::Scalar(Scalar::of(t)),
                PropertyType::List(count, item) => Kind::List {
                    count: Scalar::of(count),
                    item: Scalar::of(item),
                },
            };
            let role = if name == "vertex" {
                wanted
                    .iter()
                    .find(|(_, w)| w == pname)
                    .map_or(Role::Skip, |&(slot, _)| Role::Attribute(slot))
            } else if name == "face" && Some(pname.as_str()) == list_name {
                Role::Corners
            } else {
                Role::Skip
            };
            props.push((kind, role));
        }
        plans.push(Plan {
            name,
            count: e.count,
            props,
            first_line: line,
        });
        line = line.saturating_add(e.count);
    }
    let plan = |name: &str| plans.iter().find(|p| p.name == name);
    let (Some(vertex_plan), Some(face_plan)) = (plan("vertex"), plan("face")) else {
        return Err(ReadError::invalid(path, "header", "no `vertex` element"));
    };
    if vertex_def.count > 0 {
        for &(_, w) in &wanted {
            if !matches!(vertex_def.properties[w].data_type, PropertyType::Scalar(_)) {
                return Err(ReadError::invalid(
                    path,
                    at(ascii, vertex_plan, 0),
                    format!("`{w}` is not a number"),
                ));
            }
        }
    }
    let list_name = list_name.ok_or_else(|| {
        ReadError::invalid(
            path,
            "header",
            "the `face` element has no vertex_indices list",
        )
    })?;
    let item = match &face_def.properties[list_name].data_type {
        PropertyType::List(_, item) if Scalar::of(item).is_integer() => Scalar::of(item),
        _ => {
            return Err(ReadError::invalid(
                path,
                at(ascii, face_plan, 0),
                format!("`{list_name}` is not a list of integers"),
            ))
        }
    };

    // Capacity for what the file can hold: a face of a triangle takes at least its
    // element's bytes and those of three indices.
    let item_bytes = if ascii { 2 } else { item.size() };
    let triangle_bytes = min_element_bytes(face_def, &header.encoding) + 3 * item_bytes;
    let triangles = face_def.count.min(body / triangle_bytes.max(1));
    let vertices = vertex_def.count;
    let mut out = Out {
        positions: Vec::with_capacity(vertices),
        normals: with_normals.then(|| Vec::with_capacity(vertices)),
        uvs: uv_names.map(|_| Vec::with_capacity(vertices)),
        indices: Vec::with_capacity(triangles.saturating_mul(3)),
    };
    let rest = &bytes[head..];
    match header.encoding {
        Encoding::Ascii => {
            let mut b = Ascii {
                bytes: rest,
                pos: 0,
                line: &[],
            };
            read_body(path, &mut b, ascii, &plans, vertices, &mut out)?;
        }
        Encoding::BinaryLittleEndian => {
            let mut b = Binary::<false> {
                bytes: rest,
                pos: 0,
            };
            read_body(path, &mut b, ascii, &plans, vertices, &mut out)?;
        }
        Encoding::BinaryBigEndian => {
            let mut b = Binary::<true> {
                bytes: rest,
                pos: 0,
            };
            read_body(path, &mut b, ascii, &plans, vertices, &mut out)?;
        }
    }
    Ok(MeshBuffers {
        positions: out.positions,
        normals: out.normals,
        uvs: out.uvs,
        indices: out.indices,
        materials: None,
    })
}
