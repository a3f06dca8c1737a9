//! Reading the vertices of OBJ and PLY files as a stream: each position is handed on as it
//! is read and nothing of the mesh is held, so a reader that needs heights on a grid pays
//! for the grid alone (a tile check of 1025^2-vertex tiles holds a few MiB, not the GiBs a
//! whole mesh takes). Faces are read too, to refuse files whose indices point past their
//! vertices (as the whole-mesh reader does), and dropped.

use std::cell::Cell;
use std::io::Read;

use glam::DVec3;

use super::MeshError;

/// Whether a stream checks an OBJ's faces.
#[derive(Clone, Copy, PartialEq)]
pub enum ObjFaces {
    /// Every `f` line's indices must name vertices of the file.
    Check,
    /// `f` lines are skipped, as a reader of heights may: they are half an OBJ's bytes and
    /// took half the time to check (PLY's binary faces are cheap, and always checked).
    Skip,
}

/// Reads the vertex positions of an OBJ or PLY file (chosen by `ext`, `obj` or `ply`) from
/// `input` (a file, unbuffered: this reads in large blocks), calling `vertex` with each in
/// the file's order; returns how many there were. OBJ `v` lines are read as `f32`, as the
/// whole-mesh reader reads them. A complaint from `vertex` stops the read and is reported
/// with the OBJ line or PLY vertex it came from.
pub fn stream_vertices(
    input: impl Read,
    ext: &str,
    faces: ObjFaces,
    vertex: &mut dyn FnMut(DVec3) -> Result<(), String>,
) -> Result<u64, MeshError> {
    // Non-finite positions are refused, as a whole mesh refuses them.
    let mut finite = |p: DVec3| {
        if !p.is_finite() {
            return Err(format!("vertex {p} is not finite"));
        }
        vertex(p)
    };
    match ext {
        "obj" => stream_obj(input, faces, &mut finite),
        "ply" => stream_ply(input, &mut finite),
        other => Err(MeshError::UnknownFormat(other.to_owned())),
    }
}

fn obj_error(line: u64, reason: impl std::fmt::Display) -> MeshError {
    MeshError::Obj(format!("line {line}: {reason}"))
}

/// Bytes the OBJ reader takes from the file at a time (lines are cut from these blocks
/// in place, so a line costs no allocation).
const OBJ_BLOCK: usize = 1 << 20;

fn stream_obj(
    mut input: impl Read,
    faces: ObjFaces,
    vertex: &mut dyn FnMut(DVec3) -> Result<(), String>,
) -> Result<u64, MeshError> {
    let mut state = ObjState {
        vertex,
        faces,
        line: 0,
        vertices: 0,
        highest: 0,
        highest_at: 0,
    };
    let mut buf = vec![0u8; OBJ_BLOCK];
    let mut filled = 0;
    loop {
        if filled == buf.len() {
            // A line longer than the buffer: make room for it.
            buf.resize(2 * buf.len(), 0);
        }
        let n = match input.read(&mut buf[filled..]) {
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(obj_error(state.line + 1, e)),
        };
        filled += n;
        // Whole lines only, but at the end of the file whatever is left.
        let end = match (n, memchr::memrchr(b'\n', &buf[..filled])) {
            (0, _) => filled,
            (_, Some(k)) => k + 1,
            (_, None) => continue,
        };
        let mut from = 0;
        for k in memchr::memchr_iter(b'\n', &buf[..end]) {
            state.line(&buf[from..k])?;
            from = k + 1;
        }
        if from < end {
            state.line(&buf[from..end])?;
        }
        buf.copy_within(end..filled, 0);
        filled -= end;
        if n == 0 {
            break;
        }
    }
    state.finish()
}

/// What the OBJ reader knows between lines.
struct ObjState<'a> {
    vertex: &'a mut dyn FnMut(DVec3) -> Result<(), String>,
    faces: ObjFaces,
    /// Lines read, so the 1-based number of the current one.
    line: u64,
    vertices: u64,
    /// The largest 1-based index a face gave and its line, checked against the vertices
    /// at the end since a face may name a vertex defined after it.
    highest: u64,
    highest_at: u64,
}

impl ObjState<'_> {
    fn line(&mut self, line: &[u8]) -> Result<(), MeshError> {
        self.line += 1;
        // Most lines of a mesh are `v`, `vn` or `f` from their first byte: decided without
        // looking further (other lines, and those with leading blanks, by their keyword).
        match line {
            [b'v', b' ', rest @ ..] => return self.position(rest),
            [b'v', b'n' | b't', b' ', ..] | [b'#', ..] => return Ok(()),
            [b'f', b' ', rest @ ..] if self.faces == ObjFaces::Check => return self.face(rest),
            [b'f', b' ', ..] => return Ok(()),
            _ => {}
        }
        let line = line.trim_ascii_start();
        let cut = line
            .iter()
            .position(|b| b.is_ascii_whitespace())
            .unwrap_or(line.len());
        let (keyword, rest) = line.split_at(cut);
        match keyword {
            b"v" => self.position(rest)?,
            b"f" if self.faces == ObjFaces::Check => self.face(rest)?,
            // Normals, texture coordinates, groups, materials, comments: not needed.
            _ => {}
        }
        Ok(())
    }

    /// Hands on a `v` line's position.
    fn position(&mut self, numbers: &[u8]) -> Result<(), MeshError> {
        let number = self.line;
        let p = obj_position(numbers).map_err(|e| obj_error(number, e))?;
        (self.vertex)(p).map_err(|e| obj_error(number, e))?;
        self.vertices += 1;
        Ok(())
    }

    /// Checks an `f` line's corners (`a`, `a/b`, `a//c`, `a/b/c`; a negative `a` counts
    /// back from the vertices read so far): one pass over the bytes, since faces are
    /// half of a mesh file.
    fn face(&mut self, words: &[u8]) -> Result<(), MeshError> {
        let (number, n) = (self.line, words.len());
        let (mut k, mut corners) = (0, 0);
        loop {
            while k < n && words[k].is_ascii_whitespace() {
                k += 1;
            }
            if k == n {
                break;
            }
            let start = k;
            let negative = words[k] == b'-';
            k += usize::from(negative || words[k] == b'+');
            let (digits, mut v) = (k, 0u64);
            while k < n && words[k].is_ascii_digit() && k - digits < 18 {
                v = 10 * v + u64::from(words[k] - b'0');
                k += 1;
            }
            let mut ended = k == n || words[k] == b'/' || words[k].is_ascii_whitespace();
            // The texture and normal indices after the vertex's: looked at, not kept.
            while k < n && !words[k].is_ascii_whitespace() {
                ended &= matches!(words[k], b'0'..=b'9' | b'/' | b'-');
                k += 1;
            }
            if k == digits || !ended || v == 0 {
                let word = String::from_utf8_lossy(&words[start..k]);
                return Err(obj_error(number, format!("`{word}` is not a vertex index")));
            }
            let index = match negative {
                false => v,
                true if v <= self.vertices => self.vertices + 1 - v,
                true => {
                    return Err(obj_error(
                        number,
                        format!(
                            "face index -{v} reaches before the first vertex ({} read so far)",
                            self.vertices
                        ),
                    ));
                }
            };
            if index > self.highest {
                (self.highest, self.highest_at) = (index, number);
            }
            corners += 1;
        }
        if corners < 3 {
            return Err(obj_error(
                number,
                format!("a face needs 3 or more vertices, got {corners}"),
            ));
        }
        Ok(())
    }

    fn finish(self) -> Result<u64, MeshError> {
        if self.highest > self.vertices {
            return Err(obj_error(
                self.highest_at,
                format!(
                    "face names vertex {}, but the file has {}",
                    self.highest, self.vertices
                ),
            ));
        }
        Ok(self.vertices)
    }
}

/// Clinger's fast path, for `[+-]digits[.digits]` with a significand `w` below 2^53 and at
/// most 22 digits after the point: `w` and `10^k` are exact in f64, so `w / 10^k` is the
/// decimal correctly rounded to f64, and rounding that to f32 is the decimal correctly
/// rounded to f32 unless the f64 lies exactly halfway between two f32s (the decimal may
/// then be just either side), which is left to `str::parse` (`None`), as are numbers out
/// of the normal f32 range. Reads the first word of `bytes` (up to ASCII whitespace) in
/// the one pass that finds its end, which it returns too.
fn fast_f32(bytes: &[u8]) -> (Option<f32>, usize) {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    let end = |from: usize| {
        from + bytes[from..]
            .iter()
            .position(|b| b.is_ascii_whitespace())
            .unwrap_or(bytes.len() - from)
    };
    let first = usize::from(matches!(bytes.first(), Some(b'-' | b'+')));
    let negative = first == 1 && bytes[0] == b'-';
    let (mut w, mut significant, mut any) = (0u64, 0, false);
    let mut after_point: Option<usize> = None;
    let mut k = first;
    while k < bytes.len() {
        match bytes[k] {
            b @ b'0'..=b'9' => {
                any = true;
                if w > 0 || b != b'0' {
                    significant += 1;
                    if significant > 19 {
                        return (None, end(k));
                    }
                }
                w = 10 * w + u64::from(b - b'0');
                if let Some(d) = after_point.as_mut() {
                    *d += 1;
                }
            }
            b'.' if after_point.is_none() => after_point = Some(0),
            b if b.is_ascii_whitespace() => break,
            _ => return (None, end(k)),
        }
        k += 1;
    }
    let d = after_point.unwrap_or(0);
    if !any || d >= POW10.len() || w > 1 << 53 {
        return (None, k);
    }
    let r = w as f64 / POW10[d];
    let r = if negative { -r } else { r };
    let normal = f64::from(f32::MIN_POSITIVE)..=f64::from(f32::MAX);
    // f64 keeps 29 more mantissa bits than f32: a midpoint has exactly the top one set.
    let halfway = r.to_bits() & ((1 << 29) - 1) == 1 << 28;
    if (r != 0.0 && !normal.contains(&r.abs())) || halfway {
        return (None, k);
    }
    (Some(r as f32), k)
}

/// `x y z` of a `v` line's numbers (an optional `w` or colour after them is ignored).
fn obj_position(numbers: &[u8]) -> Result<DVec3, String> {
    let mut xyz = [0.0f64; 3];
    let (mut n, mut rest) = (0, numbers.trim_ascii_start());
    while !rest.is_empty() {
        let (fast, end) = fast_f32(rest);
        let word = &rest[..end];
        let v = fast
            .or_else(|| std::str::from_utf8(word).ok()?.parse().ok())
            .ok_or_else(|| format!("`v` wants numbers, got `{}`", String::from_utf8_lossy(word)))?;
        if n < 3 {
            xyz[n] = f64::from(v);
        }
        n += 1;
        rest = rest[end..].trim_ascii_start();
    }
    if !matches!(n, 3 | 4 | 6 | 7) {
        return Err(format!("`v` wants x y z, got {n} numbers"));
    }
    Ok(DVec3::from(xyz))
}

fn ply_error(reason: impl Into<String>) -> MeshError {
    MeshError::Ply(reason.into())
}

/// How a PLY body is stored.
#[derive(Clone, Copy, PartialEq)]
enum PlyEncoding {
    Ascii,
    Little,
    Big,
}

/// A PLY scalar type.
#[derive(Clone, Copy)]
enum PlyType {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl PlyType {
    fn parse(name: &str) -> Option<PlyType> {
        Some(match name {
            "char" | "int8" => PlyType::I8,
            "uchar" | "uint8" => PlyType::U8,
            "short" | "int16" => PlyType::I16,
            "ushort" | "uint16" => PlyType::U16,
            "int" | "int32" => PlyType::I32,
            "uint" | "uint32" => PlyType::U32,
            "float" | "float32" => PlyType::F32,
            "double" | "float64" => PlyType::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            PlyType::I8 | PlyType::U8 => 1,
            PlyType::I16 | PlyType::U16 => 2,
            PlyType::I32 | PlyType::U32 | PlyType::F32 => 4,
            PlyType::F64 => 8,
        }
    }

    /// The value of an integer type's bytes as an index (`None` if negative; the callers
    /// refuse float indices before reading).
    fn index(self, b: &[u8], encoding: PlyEncoding) -> Option<u64> {
        let v = self.decode(b, encoding);
        (v >= 0.0).then_some(v as u64)
    }

    /// The value of its bytes (`b.len() == self.size()`).
    fn decode(self, b: &[u8], encoding: PlyEncoding) -> f64 {
        macro_rules! num {
            ($t:ty) => {{
                let bytes = b.try_into().expect("sized by the type");
                f64::from(if encoding == PlyEncoding::Big {
                    <$t>::from_be_bytes(bytes)
                } else {
                    <$t>::from_le_bytes(bytes)
                })
            }};
        }
        match self {
            PlyType::I8 => num!(i8),
            PlyType::U8 => num!(u8),
            PlyType::I16 => num!(i16),
            PlyType::U16 => num!(u16),
            PlyType::I32 => num!(i32),
            PlyType::U32 => num!(u32),
            PlyType::F32 => num!(f32),
            PlyType::F64 => num!(f64),
        }
    }
}

/// A property of a PLY element: a scalar, or a list with its count's and items' types.
struct PlyProperty {
    name: String,
    list: Option<PlyType>,
    kind: PlyType,
}

struct PlyElement {
    name: String,
    count: u64,
    properties: Vec<PlyProperty>,
}

fn stream_ply(
    input: impl Read,
    vertex: &mut dyn FnMut(DVec3) -> Result<(), String>,
) -> Result<u64, MeshError> {
    let xyz = Cell::new([0; 3]);
    let mut columns = |names: &[&str], _: &[bool]| {
        let found = scalar_columns(names, ["x", "y", "z"]);
        xyz.set(found.ok_or("the `vertex` element lacks scalar x, y, z")?);
        Ok(())
    };
    let mut each = |v: &[f64]| {
        let [x, y, z] = xyz.get();
        vertex(DVec3::new(v[x], v[y], v[z]))
    };
    let visit = PlyVisit {
        columns: &mut columns,
        vertex: &mut each,
        face: Some(&mut |_| Ok(())),
    };
    walk_ply(input, visit)
}

/// Where `wanted` are among a PLY element's property `names` (`None` if one is missing).
fn scalar_columns<const N: usize>(names: &[&str], wanted: [&str; N]) -> Option<[usize; N]> {
    let found = wanted.map(|w| names.iter().position(|n| *n == w));
    found
        .iter()
        .all(Option::is_some)
        .then(|| found.map(|k| k.expect("checked")))
}

/// What a walk over a PLY file hands on: the `vertex` element's property names (before
/// its first vertex; a list's is empty), each vertex's values in that order (lists stand as 0), and each
/// face's corners (checked against the vertex count); without `face`, the walk stops after
/// the vertices and needs no faces.
struct PlyVisit<'a> {
    columns: Columns<'a>,
    vertex: Visitor<'a, f64>,
    face: Option<Visitor<'a, u32>>,
}

/// A callback of a PLY walk, told a slice of `T` (a complaint stops the walk).
type Visitor<'a, T> = &'a mut dyn FnMut(&[T]) -> Result<(), String>;
/// The callback told the `vertex` element's property names, and which are integers.
type Columns<'a> = &'a mut dyn FnMut(&[&str], &[bool]) -> Result<(), String>;

/// Reads a PLY file's elements in order, handing their records to `visit`; returns the
/// number of vertices.
fn walk_ply(input: impl Read, mut visit: PlyVisit<'_>) -> Result<u64, MeshError> {
    let mut body = Blocks::new(input);
    let (encoding, elements) = ply_header(&mut body)?;
    let vertices = elements.iter().find(|e| e.name == "vertex");
    let vertex_count = vertices
        .ok_or_else(|| ply_error("no `vertex` element"))?
        .count;
    if vertex_count > u64::from(u32::MAX) {
        return Err(ply_error(format!(
            "{vertex_count} vertices: more than a u32 numbers"
        )));
    }
    let wants_faces = visit.face.is_some();
    if wants_faces && !elements.iter().any(|e| e.name == "face") {
        return Err(ply_error("no `face` element"));
    }
    let (mut values, mut corners) = (Vec::new(), Vec::new());
    for element in &elements {
        let (is_vertex, is_face) = (element.name == "vertex", element.name == "face");
        if is_vertex {
            // Lists stand as 0 among the values: nameless here, no column is taken from one.
            let names: Vec<&str> = (element.properties.iter())
                .map(|p| {
                    if p.list.is_some() {
                        ""
                    } else {
                        p.name.as_str()
                    }
                })
                .collect();
            let integers: Vec<bool> = (element.properties.iter())
                .map(|p| !matches!(p.kind, PlyType::F32 | PlyType::F64))
                .collect();
            (visit.columns)(&names, &integers).map_err(ply_error)?;
        }
        let indices = match is_face && wants_faces {
            true => Some((face_list(element)?, vertex_count)),
            false => None,
        };
        let record = Record {
            properties: &element.properties,
            encoding,
            indices,
        };
        values.resize(element.properties.len(), 0.0);
        for k in 0..element.count {
            let at = |e: String| ply_error(format!("{} {k}: {e}", element.name));
            record
                .read(&mut body, &mut values, &mut corners)
                .map_err(at)?;
            if is_vertex {
                (visit.vertex)(&values).map_err(at)?;
            } else if indices.is_some()
                && let Some(face) = visit.face.as_mut()
            {
                face(&corners).map_err(at)?;
            }
        }
        if is_vertex && !wants_faces {
            break;
        }
    }
    Ok(vertex_count)
}

/// Which property of a `face` element holds its vertex indices (an integer list).
fn face_list(element: &PlyElement) -> Result<usize, MeshError> {
    let list = element.properties.iter().position(|p| {
        p.list.is_some() && matches!(p.name.as_str(), "vertex_indices" | "vertex_index")
    });
    let list = list.ok_or_else(|| ply_error("the `face` element lacks a `vertex_indices` list"))?;
    if matches!(element.properties[list].kind, PlyType::F32 | PlyType::F64) {
        return Err(ply_error(
            "the `face` element's vertex indices are not integers",
        ));
    }
    Ok(list)
}

/// Reads the `vertex` element of a PLY file from `input`: `columns` is told its
/// properties' names (lists are read past, stand as 0 and go unnamed) and which of them
/// are integers, then `row` each vertex's
/// values in that order; other elements are not read. Returns how many vertices there
/// were. For point files, which need no faces.
pub(crate) fn ply_vertex_rows(
    input: impl Read,
    columns: Columns<'_>,
    row: &mut dyn FnMut(&[f64]) -> Result<(), String>,
) -> Result<u64, MeshError> {
    let visit = PlyVisit {
        columns,
        vertex: row,
        face: None,
    };
    walk_ply(input, visit)
}

/// A whole PLY mesh from `input`, read as a stream: positions, triangles (polygons fanned
/// from their first corner) and, when every vertex has `nx ny nz`, normals.
pub(crate) fn read_ply_mesh(input: impl Read) -> Result<crate::MeshData, MeshError> {
    let (mut positions, mut normals, mut triangles) = (Vec::new(), Vec::new(), Vec::new());
    let (xyz, nxyz) = (Cell::new([0; 3]), Cell::new(None));
    let mut columns = |names: &[&str], _: &[bool]| {
        let found = scalar_columns(names, ["x", "y", "z"]);
        xyz.set(found.ok_or("the `vertex` element lacks x, y, z")?);
        nxyz.set(scalar_columns(names, ["nx", "ny", "nz"]));
        Ok(())
    };
    let mut vertex = |v: &[f64]| {
        let [x, y, z] = xyz.get();
        positions.push(DVec3::new(v[x], v[y], v[z]));
        if let Some([x, y, z]) = nxyz.get() {
            normals.push(DVec3::new(v[x], v[y], v[z]));
        }
        Ok(())
    };
    let mut face = |c: &[u32]| {
        triangles.extend((1..c.len() - 1).map(|w| [c[0], c[w], c[w + 1]]));
        Ok(())
    };
    let visit = PlyVisit {
        columns: &mut columns,
        vertex: &mut vertex,
        face: Some(&mut face),
    };
    walk_ply(input, visit)?;
    let normals = (!normals.is_empty()).then_some(normals);
    Ok((positions, triangles, normals))
}

/// The body's encoding and elements, after `end_header`.
fn ply_header(input: &mut Blocks<impl Read>) -> Result<(PlyEncoding, Vec<PlyElement>), MeshError> {
    let mut next = |number: usize| -> Result<String, MeshError> {
        let line = input
            .line()
            .map_err(|e| ply_error(format!("header line {number}: {e}")))?;
        if line.is_empty() {
            return Err(ply_error("the header has no `end_header`"));
        }
        Ok(String::from_utf8_lossy(line).into_owned())
    };
    if next(1)?.trim_end() != "ply" {
        return Err(ply_error("does not start with `ply`"));
    }
    let (mut encoding, mut elements) = (None, Vec::<PlyElement>::new());
    for number in 2.. {
        let line = next(number)?;
        let words: Vec<&str> = line.split_whitespace().collect();
        let bad = |what: &str| {
            ply_error(format!(
                "header line {number}: {what}: `{}`",
                line.trim_end()
            ))
        };
        match words.as_slice() {
            ["end_header"] => break,
            ["comment" | "obj_info", ..] | [] => {}
            ["format", name, _version] => {
                encoding = Some(match *name {
                    "ascii" => PlyEncoding::Ascii,
                    "binary_little_endian" => PlyEncoding::Little,
                    "binary_big_endian" => PlyEncoding::Big,
                    _ => return Err(bad("unknown format")),
                });
            }
            ["element", name, count] => elements.push(PlyElement {
                name: name.to_string(),
                count: count.parse().map_err(|_| bad("bad element count"))?,
                properties: Vec::new(),
            }),
            ["property", rest @ ..] => {
                let property = match rest {
                    ["list", count, item, name] => {
                        let (Some(c), Some(i)) = (PlyType::parse(count), PlyType::parse(item))
                        else {
                            return Err(bad("unknown list types"));
                        };
                        PlyProperty {
                            name: name.to_string(),
                            list: Some(c),
                            kind: i,
                        }
                    }
                    [kind, name] => PlyProperty {
                        name: name.to_string(),
                        list: None,
                        kind: PlyType::parse(kind).ok_or_else(|| bad("unknown property type"))?,
                    },
                    _ => return Err(bad("not a PLY property")),
                };
                elements
                    .last_mut()
                    .ok_or_else(|| bad("a property before any element"))?
                    .properties
                    .push(property);
            }
            _ => return Err(bad("not a PLY header line")),
        }
    }
    let encoding = encoding.ok_or_else(|| ply_error("the header has no `format` line"))?;
    Ok((encoding, elements))
}

/// A file read in large blocks: the next bytes or line are handed out in place, copied
/// only when a block boundary splits them.
struct Blocks<R> {
    input: R,
    buf: Vec<u8>,
    /// The unread bytes are `buf[pos..end]`.
    pos: usize,
    end: usize,
}

impl<R: Read> Blocks<R> {
    fn new(input: R) -> Blocks<R> {
        Blocks {
            input,
            buf: vec![0; 1 << 20],
            pos: 0,
            end: 0,
        }
    }

    /// Reads until `buf[pos..end]` holds `n` bytes, or the file ends; returns whether it
    /// holds them.
    fn fill(&mut self, n: usize) -> Result<bool, String> {
        self.buf.copy_within(self.pos..self.end, 0);
        (self.end, self.pos) = (self.end - self.pos, 0);
        if self.buf.len() < n {
            self.buf.resize(n.max(2 * self.buf.len()), 0);
        }
        while self.end < n {
            match self.input.read(&mut self.buf[self.end..]) {
                Ok(0) => return Ok(false),
                Ok(k) => self.end += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e.to_string()),
            }
        }
        Ok(true)
    }

    /// The next `n` bytes.
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.end - self.pos < n && !self.fill(n)? {
            return Err("the file ends here".into());
        }
        self.pos += n;
        Ok(&self.buf[self.pos - n..self.pos])
    }

    /// The next line with its `\n` (without one at the end of the file; empty after it).
    fn line(&mut self) -> Result<&[u8], String> {
        let mut from = self.pos;
        loop {
            if let Some(k) = memchr::memchr(b'\n', &self.buf[from..self.end]) {
                let start = self.pos;
                self.pos = from + k + 1;
                return Ok(&self.buf[start..self.pos]);
            }
            let seen = self.end - self.pos;
            if !self.fill(seen + 1)? {
                let start = self.pos;
                self.pos = self.end;
                return Ok(&self.buf[start..self.end]);
            }
            from = self.pos + seen;
        }
    }
}

/// Most items of one list in a binary PLY (a polygon's corners), so that a corrupt count
/// cannot ask for gigabytes.
const MAX_LIST: usize = 1 << 16;

/// How to read one record of an element.
struct Record<'a> {
    properties: &'a [PlyProperty],
    encoding: PlyEncoding,
    /// For faces: which list holds the vertex indices, and how many vertices there are.
    indices: Option<(usize, u64)>,
}

impl Record<'_> {
    /// Reads one record, its scalars into `values` (by property); checks the face indices
    /// into `corners` and drops every other list.
    fn read(
        &self,
        input: &mut Blocks<impl Read>,
        values: &mut [f64],
        corners: &mut Vec<u32>,
    ) -> Result<(), String> {
        if self.encoding == PlyEncoding::Ascii {
            let line = String::from_utf8_lossy(input.line()?).into_owned();
            let mut words = line.split_whitespace();
            return self.read_with(values, corners, |kind| {
                let w = words.next().ok_or("the line ends early")?;
                let bad = || format!("`{w}` is not a number");
                // Each value read as its type, so a `float` reads as a binary file's f32.
                match kind {
                    PlyType::F32 => w.parse::<f32>().map(f64::from).map_err(|_| bad()),
                    _ => w.parse::<f64>().map_err(|_| bad()),
                }
            });
        }
        let encoding = self.encoding;
        if self.properties.iter().all(|p| p.list.is_none()) {
            // Scalars only (a vertex): the record's bytes at once, decoded in place.
            let size = self.properties.iter().map(|p| p.kind.size()).sum();
            let mut bytes = input.take(size)?;
            for (v, p) in values.iter_mut().zip(self.properties) {
                let (value, rest) = bytes.split_at(p.kind.size());
                *v = p.kind.decode(value, encoding);
                bytes = rest;
            }
            return Ok(());
        }
        for (k, p) in self.properties.iter().enumerate() {
            let Some(count_type) = p.list else {
                values[k] = p.kind.decode(input.take(p.kind.size())?, encoding);
                continue;
            };
            let n = count_type.decode(input.take(count_type.size())?, encoding);
            if !(n >= 0.0 && n.fract() == 0.0 && n <= MAX_LIST as f64) {
                return Err(format!(
                    "list `{}` has count {n} (at most {MAX_LIST} are read)",
                    p.name
                ));
            }
            // A list's items at once: one read for a face's indices.
            let items = input.take(n as usize * p.kind.size())?;
            if let Some((_, vertices)) = self.indices.filter(|&(list, _)| list == k) {
                check_face(
                    items
                        .chunks_exact(p.kind.size())
                        .map(|b| p.kind.index(b, encoding)),
                    vertices,
                    corners,
                )?;
            }
        }
        Ok(())
    }

    /// An ASCII record's values in order, each from `next(type)`.
    fn read_with(
        &self,
        values: &mut [f64],
        corners: &mut Vec<u32>,
        mut next: impl FnMut(PlyType) -> Result<f64, String>,
    ) -> Result<(), String> {
        for (k, p) in self.properties.iter().enumerate() {
            let Some(count_type) = p.list else {
                values[k] = next(p.kind)?;
                continue;
            };
            let n = next(count_type)?;
            if !(n >= 0.0 && n.fract() == 0.0) {
                return Err(format!("list `{}` has count {n}", p.name));
            }
            let items: Result<Vec<f64>, String> = (0..n as u64).map(|_| next(p.kind)).collect();
            if let Some((_, vertices)) = self.indices.filter(|&(list, _)| list == k) {
                let whole = |v: f64| (v >= 0.0 && v.fract() == 0.0).then_some(v as u64);
                check_face(items?.into_iter().map(whole), vertices, corners)?;
            } else {
                items?;
            }
        }
        Ok(())
    }
}

/// A face's vertex indices (`None` for one that is not a whole number): 3 or more, each
/// a vertex of the file; they go into `corners`.
fn check_face(
    indices: impl ExactSizeIterator<Item = Option<u64>>,
    vertices: u64,
    corners: &mut Vec<u32>,
) -> Result<(), String> {
    corners.clear();
    if indices.len() < 3 {
        return Err(format!(
            "a face needs 3 or more vertices, got {}",
            indices.len()
        ));
    }
    for (k, v) in indices.enumerate() {
        match v.filter(|&v| v < vertices) {
            // Under the vertex count, which a u32 holds (the header's count is checked).
            Some(v) => corners.push(v as u32),
            None => {
                return Err(format!(
                    "corner {k}'s index is not one of the {vertices} vertices"
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn positions(bytes: &[u8], ext: &str) -> Result<Vec<DVec3>, MeshError> {
        let mut out = Vec::new();
        let n = stream_vertices(bytes, ext, ObjFaces::Check, &mut |p| {
            out.push(p);
            Ok(())
        })?;
        assert_eq!(n, out.len() as u64);
        Ok(out)
    }

    /// The streams give the whole-mesh reader's positions, in the file's order.
    #[test]
    fn streams_match_the_whole_mesh_reader() {
        let obj =
            "# c\nv 0 0 0\nv 1 0.1 0\nvn 0 1 0\n\tv 1 1 0\nv\t0 1 0 1\nf 1//1 2//1 3//1 -1//1\n";
        let ascii = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0.1 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let mut binary = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty uchar extra\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n".to_vec();
        for p in [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.1, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ] {
            binary.extend(p.iter().flat_map(|v| v.to_le_bytes()));
            binary.push(7);
        }
        binary.push(4);
        binary.extend([0u32, 1, 2, 3].iter().flat_map(|v| v.to_le_bytes()));
        for (bytes, ext) in [
            (obj.as_bytes(), "obj"),
            (ascii.as_bytes(), "ply"),
            (&binary[..], "ply"),
        ] {
            let whole = crate::read_mesh(bytes, ext).unwrap();
            let streamed = positions(bytes, ext).unwrap();
            let mut a: Vec<[u64; 3]> = streamed
                .iter()
                .map(|p| p.to_array().map(f64::to_bits))
                .collect();
            let mut b: Vec<[u64; 3]> = whole
                .positions()
                .iter()
                .map(|p| p.to_array().map(f64::to_bits))
                .collect();
            a.sort();
            b.sort();
            assert_eq!(a, b, "{ext}");
            assert_eq!(
                streamed[1].y,
                f64::from(0.1f32),
                "{ext}: a float reads as f32"
            );
        }
    }

    /// The fast path gives `str::parse`'s bits on what writers print (every f32's
    /// shortest decimal) and on random decimals, halfway cases and edges included.
    #[test]
    fn fast_floats_are_the_bits_of_str_parse() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut words: Vec<String> = [
            "0",
            "-0",
            "1.",
            ".5",
            "0.1",
            "16777217",
            "16777219",
            "3.4028235e38",
            "340282350000000000000000000000000000000",
            "1e-40",
            "0.000000000000000000000001",
            "9007199254740993",
            "1.00000005960464477539062",
            "1.000000059604644775390625",
            "+2.5",
            "",
            ".",
            "-",
            "1..2",
            "1e5",
            "nan",
            "inf",
            "0x10",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for _ in 0..200_000 {
            let bits = next() as u32;
            let f = f32::from_bits(bits);
            if f.is_finite() {
                words.push(f.to_string());
            }
            let digits = (next() % 20) as usize + 1;
            let point = (next() % 24) as usize;
            let mut w: String = (0..digits)
                .map(|_| char::from(b'0' + (next() % 10) as u8))
                .collect();
            if point < digits {
                w.insert(point, '.');
            }
            words.push(w);
        }
        // Coordinates as terrain tiles print them: nearly all on the fast path.
        let mut fast = 0;
        for _ in 0..100_000 {
            let f = (next() % (1 << 24)) as f32 / 4096.0 - 2048.0 + (next() % 1000) as f32 * 1e-4;
            let w = f.to_string();
            fast += usize::from(fast_f32(w.as_bytes()).0.is_some());
            words.push(w);
        }
        assert!(fast > 99_000, "{fast} of 100000 on the fast path");
        for w in &words {
            // As a `v` line's first number (the others checked as well, to a few).
            let line = format!("{w} 0 0");
            let ours = obj_position(line.as_bytes()).map(|p| (p.x as f32).to_bits());
            let std = w.parse::<f32>().map(f32::to_bits);
            match (ours, std) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "`{w}`"),
                (Err(_), Err(_)) => {}
                (a, b) => panic!("`{w}`: {a:?} against {b:?}"),
            }
            let (fast, end) = fast_f32(line.as_bytes());
            assert_eq!(end, w.len(), "`{w}`");
            if let Some(f) = fast {
                assert_eq!(Ok(f.to_bits()), w.parse::<f32>().map(f32::to_bits), "`{w}`");
            }
        }
    }

    #[test]
    fn bad_files_say_where() {
        let cases: [(&[u8], &str, &str); 7] = [
            (b"v 0 0 0\nv 1 0 0\nf 1 2 3\n", "obj", "line 3: face names vertex 3, but the file has 2"),
            (b"v 0 0 0\n\nv 1 0\n", "obj", "line 3: `v` wants x y z, got 2 numbers"),
            (b"v 0 0 0\nf 1 -2 1\n", "obj", "line 2: face index -2 reaches before the first vertex"),
            (b"v 0 0 0\nf 1 1/x 1\n", "obj", "line 2: `1/x` is not a vertex index"),
            (b"v 0 nan 0\n", "obj", "line 1: vertex"),
            (b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nelement face 0\nproperty list uchar uint vertex_indices\nend_header\n\0\0\0\0", "ply", "vertex 0: the file ends here"),
            (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n3 0 0 1\n", "ply", "face 0: corner 2's index is not one of the 1 vertices"),
        ];
        for (bytes, ext, needle) in cases {
            let e = positions(bytes, ext).unwrap_err().to_string();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
