//! Point files: sphere centres, and optionally radii, from a PLY vertex element, a CSV
//! table with a header, or a NumPy `.npy` array.

use std::fmt::Display;

/// Largest number of points a point file may hold (40 million, about 1.9 GB as a
/// [`texfrac_geometry::SphereSet`]).
pub const MAX_POINTS: usize = 40_000_000;

/// Centres and radii read from a point file.
#[derive(Clone, Debug, PartialEq)]
pub struct Points {
    /// `(x, y, z)` of each point, in file order.
    pub centres: Vec<[f64; 3]>,
    /// Each point's radius, when the file gives one.
    pub radii: Option<Vec<f64>>,
}

/// Why a point file could not be read: where (a line, a point) and what.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{reason}")]
pub struct PointsError {
    /// What is wrong, with the place it is wrong.
    pub reason: String,
}

fn bad(reason: impl Display) -> PointsError {
    PointsError {
        reason: reason.to_string(),
    }
}

/// Reads the points of `bytes`, whose format `ext` names:
/// - `ply`: the `vertex` element (the first element) of a PLY file, ASCII or binary of
///   either byte order, with numeric `x`, `y`, `z` and optionally `radius`; other scalar
///   properties are skipped;
/// - `csv`: a header naming the columns (`x`, `y`, `z`, optionally `radius`, in any
///   order), then one point a line; blank lines and lines starting with `#` are skipped;
/// - `npy`: a little-endian `float32` or `float64` array of shape `(N, 3)` or `(N, 4)`
///   (the fourth column the radius), in C order.
pub fn read_points(bytes: &[u8], ext: &str) -> Result<Points, PointsError> {
    let points = match ext {
        "ply" => read_ply(bytes)?,
        "csv" => read_csv(bytes)?,
        "npy" => read_npy(bytes)?,
        other => {
            return Err(bad(format!(
                "unknown point format `.{other}`, expected .ply, .csv or .npy"
            )));
        }
    };
    if points.centres.is_empty() {
        return Err(bad("holds no points"));
    }
    Ok(points)
}

fn check_count(n: usize) -> Result<(), PointsError> {
    if n > MAX_POINTS {
        return Err(bad(format!(
            "{n} points is over the cap of {MAX_POINTS} (a cap against runaway files: use \
             fewer points)"
        )));
    }
    Ok(())
}

/// Splits points of `row` values, `width` a point, into centres and radii.
fn from_rows(values: Vec<f64>, width: usize, radius: Option<usize>, xyz: [usize; 3]) -> Points {
    let rows = values.chunks_exact(width);
    let centres = rows.clone().map(|r| xyz.map(|c| r[c])).collect();
    let radii = radius.map(|c| rows.map(|r| r[c]).collect());
    Points { centres, radii }
}

/// Which of `names` are `x`, `y`, `z` and `radius`; `what` names a column in errors.
fn columns<S: AsRef<str>>(
    names: &[S],
    what: &str,
) -> Result<([usize; 3], Option<usize>), PointsError> {
    let find = |want: &str| names.iter().position(|n| n.as_ref() == want);
    let mut xyz = [0; 3];
    for (slot, axis) in xyz.iter_mut().zip(["x", "y", "z"]) {
        *slot = find(axis).ok_or_else(|| bad(format!("no `{axis}` {what}")))?;
    }
    Ok((xyz, find("radius")))
}

fn read_csv(bytes: &[u8]) -> Result<Points, PointsError> {
    let text = std::str::from_utf8(bytes).map_err(|e| bad(format!("not UTF-8 text: {e}")))?;
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (header_line, header) = lines.next().ok_or_else(|| bad("holds no points"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if let Some(odd) = names
        .iter()
        .find(|n| !["x", "y", "z", "radius"].contains(n))
    {
        return Err(bad(format!(
            "line {header_line}: unknown column `{odd}` in the header (columns: x, y, z, \
             radius)"
        )));
    }
    let (xyz, radius) = columns(&names, "column in the header")?;
    let mut values = Vec::new();
    for (line, l) in lines {
        let fields: Vec<&str> = l.split(',').collect();
        if fields.len() != names.len() {
            return Err(bad(format!(
                "line {line}: {} values, expected {} (one a column of the header)",
                fields.len(),
                names.len()
            )));
        }
        for (k, f) in fields.iter().enumerate() {
            let v: f64 = f.trim().parse().map_err(|_| {
                bad(format!(
                    "line {line}, column {}: `{}` is not a number",
                    k + 1,
                    f.trim()
                ))
            })?;
            values.push(v);
        }
        check_count(values.len() / names.len())?;
    }
    Ok(from_rows(values, names.len(), radius, xyz))
}

/// A scalar type of a PLY property: its size and how to read one.
#[derive(Clone, Copy, Debug)]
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
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// The value at the start of `b`, stored big-endian when `big`.
    fn read(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().expect("sized by the caller");
                f64::from(if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                })
            }};
        }
        match self {
            Scalar::I8 => f64::from(b[0] as i8),
            Scalar::U8 => f64::from(b[0]),
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        }
    }
}

/// A PLY header: the encoding, the vertex count and properties, and where the data
/// starts.
struct PlyHeader {
    encoding: String,
    count: usize,
    properties: Vec<(String, Scalar)>,
    data_start: usize,
}

fn ply_header(bytes: &[u8]) -> Result<PlyHeader, PointsError> {
    const END: &[u8] = b"end_header";
    let end = bytes
        .windows(END.len())
        .position(|w| w == END)
        .ok_or_else(|| bad("PLY: no `end_header` line"))?;
    let mut data_start = end + END.len();
    data_start += bytes[data_start..]
        .iter()
        .take_while(|&&b| b == b'\r')
        .count();
    if bytes.get(data_start) != Some(&b'\n') {
        return Err(bad("PLY: `end_header` is not a line of its own"));
    }
    let text = std::str::from_utf8(&bytes[..end]).map_err(|_| bad("PLY: header is not text"))?;
    let mut lines = text
        .lines()
        .map(str::trim)
        .enumerate()
        .map(|(i, l)| (i + 1, l));
    if lines.next().map(|l| l.1) != Some("ply") {
        return Err(bad("PLY: the file does not start with `ply`"));
    }
    let mut header = PlyHeader {
        encoding: String::new(),
        count: 0,
        properties: Vec::new(),
        data_start: data_start + 1,
    };
    let mut elements = 0;
    for (line, l) in lines {
        let words: Vec<&str> = l.split_whitespace().collect();
        match words.as_slice() {
            ["format", encoding, _version] => header.encoding = (*encoding).to_owned(),
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["element", name, count] => {
                elements += 1;
                if elements == 1 {
                    if *name != "vertex" {
                        return Err(bad(format!(
                            "PLY: line {line}: the first element is `{name}`, expected `vertex`"
                        )));
                    }
                    header.count = count
                        .parse()
                        .map_err(|_| bad(format!("PLY: line {line}: bad count `{count}`")))?;
                }
            }
            ["property", "list", ..] if elements == 1 => {
                return Err(bad(format!(
                    "PLY: line {line}: a list property in `vertex`; points take scalars"
                )));
            }
            ["property", ty, name] if elements == 1 => {
                let ty = Scalar::parse(ty)
                    .ok_or_else(|| bad(format!("PLY: line {line}: unknown type `{ty}`")))?;
                header.properties.push(((*name).to_owned(), ty));
            }
            ["property", ..] => {}
            _ => return Err(bad(format!("PLY: line {line}: cannot read `{l}`"))),
        }
    }
    Ok(header)
}

fn read_ply(bytes: &[u8]) -> Result<Points, PointsError> {
    let h = ply_header(bytes)?;
    check_count(h.count)?;
    let names: Vec<&str> = h.properties.iter().map(|p| p.0.as_str()).collect();
    let (xyz, radius) = columns(&names, "property in the `vertex` element")?;
    let width = h.properties.len();
    let data = &bytes[h.data_start.min(bytes.len())..];
    let values = match h.encoding.as_str() {
        "ascii" => ply_ascii(data, h.count, &h.properties)?,
        "binary_little_endian" => ply_binary(data, &h, false)?,
        "binary_big_endian" => ply_binary(data, &h, true)?,
        other => return Err(bad(format!("PLY: unknown format `{other}`"))),
    };
    Ok(from_rows(values, width, radius, xyz))
}

fn ply_binary(data: &[u8], h: &PlyHeader, big: bool) -> Result<Vec<f64>, PointsError> {
    let stride: usize = h.properties.iter().map(|p| p.1.size()).sum();
    let need = stride.checked_mul(h.count).filter(|&n| n <= data.len());
    if need.is_none() {
        return Err(bad(format!(
            "PLY: {} vertices of {stride} bytes need {} bytes, the file holds {}",
            h.count,
            stride as u128 * h.count as u128,
            data.len()
        )));
    }
    let mut values = Vec::with_capacity(h.count * h.properties.len());
    for vertex in data.chunks_exact(stride).take(h.count) {
        let mut at = 0;
        for &(_, ty) in &h.properties {
            values.push(ty.read(&vertex[at..], big));
            at += ty.size();
        }
    }
    Ok(values)
}

/// ASCII vertices, each value taken as its declared type holds it (a `float` rounded to
/// f32, as the binary encodings store it).
fn ply_ascii(
    data: &[u8],
    count: usize,
    properties: &[(String, Scalar)],
) -> Result<Vec<f64>, PointsError> {
    let width = properties.len();
    let text = std::str::from_utf8(data).map_err(|_| bad("PLY: ASCII data is not text"))?;
    let mut values = Vec::with_capacity(count * width);
    let mut lines = text.lines();
    for k in 0..count {
        let l = lines
            .next()
            .ok_or_else(|| bad(format!("PLY: {count} vertices declared, {k} given")))?;
        let before = values.len();
        for (w, (_, ty)) in l.split_whitespace().zip(properties.iter().cycle()) {
            let v: f64 = w
                .parse()
                .map_err(|_| bad(format!("PLY: vertex {k}: `{w}` is not a number")))?;
            values.push(if matches!(ty, Scalar::F32) {
                f64::from(v as f32)
            } else {
                v
            });
        }
        if values.len() - before != width {
            return Err(bad(format!(
                "PLY: vertex {k} has {} values, expected {width}",
                values.len() - before
            )));
        }
    }
    Ok(values)
}

/// The `.npy` header's fields: dtype, C order and shape.
fn npy_field<'h>(header: &'h str, key: &str) -> Result<&'h str, PointsError> {
    let at = header
        .find(&format!("'{key}'"))
        .ok_or_else(|| bad(format!("NPY: the header has no `{key}`")))?;
    let rest = header[at + key.len() + 2..].trim_start();
    let rest = rest
        .strip_prefix(':')
        .ok_or_else(|| bad("NPY: bad header"))?
        .trim_start();
    let end = match rest.chars().next() {
        Some('(') => rest.find(')').map(|e| e + 1),
        Some('\'') => rest[1..].find('\'').map(|e| e + 2),
        _ => rest.find([',', '}']),
    };
    Ok(rest[..end.ok_or_else(|| bad("NPY: bad header"))?].trim())
}

fn read_npy(bytes: &[u8]) -> Result<Points, PointsError> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("NPY: not a .npy file (no \\x93NUMPY magic)"));
    }
    let (len, start) = match bytes[6] {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 if bytes.len() >= 12 => {
            let n = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (n as usize, 12)
        }
        v => return Err(bad(format!("NPY: unknown format version {v}"))),
    };
    let header = bytes
        .get(start..start + len)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| bad("NPY: the header is cut short"))?;
    let size = match npy_field(header, "descr")? {
        "'<f8'" => 8,
        "'<f4'" => 4,
        other => {
            return Err(bad(format!(
                "NPY: dtype {other}, expected little-endian float64 ('<f8') or float32 ('<f4')"
            )));
        }
    };
    if npy_field(header, "fortran_order")? != "False" {
        return Err(bad("NPY: Fortran order; save the array in C order"));
    }
    let shape = npy_field(header, "shape")?;
    let dims: Vec<usize> = shape
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| {
            d.parse()
                .map_err(|_| bad(format!("NPY: bad shape {shape}")))
        })
        .collect::<Result<_, _>>()?;
    let (n, width) = match dims.as_slice() {
        [n, w @ (3 | 4)] => (*n, *w),
        _ => {
            return Err(bad(format!(
                "NPY: shape {shape}, expected (N, 3) or (N, 4)"
            )));
        }
    };
    check_count(n)?;
    let data = &bytes[start + len..];
    if data.len() != n * width * size {
        return Err(bad(format!(
            "NPY: shape {shape} needs {} bytes of data, the file holds {}",
            n * width * size,
            data.len()
        )));
    }
    let ty = if size == 8 { Scalar::F64 } else { Scalar::F32 };
    let values = data.chunks_exact(size).map(|b| ty.read(b, false)).collect();
    Ok(from_rows(
        values,
        width,
        (width == 4).then_some(3),
        [0, 1, 2],
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    const CENTRES: [[f64; 3]; 2] = [[1.0, -2.5, 3.25], [0.0, 1e-3, -7.0]];
    const RADII: [f64; 2] = [0.5, 2.0];

    fn ply(encoding: &str, body: &[u8], radius: bool) -> Vec<u8> {
        let mut h = format!(
            "ply\nformat {encoding} 1.0\ncomment points\nelement vertex 2\nproperty double x\n\
             property float y\nproperty double z\nproperty uchar flag\n"
        );
        if radius {
            h.push_str("property double radius\n");
        }
        h.push_str("element face 0\nproperty list uchar int vertex_indices\nend_header\n");
        [h.as_bytes(), body].concat()
    }

    fn binary(big: bool, radius: bool) -> Vec<u8> {
        let mut b = Vec::new();
        for (c, r) in CENTRES.iter().zip(RADII) {
            let f64s = |v: f64| {
                if big {
                    v.to_be_bytes()
                } else {
                    v.to_le_bytes()
                }
            };
            let y = c[1] as f32;
            b.extend(f64s(c[0]));
            b.extend(if big {
                y.to_be_bytes()
            } else {
                y.to_le_bytes()
            });
            b.extend(f64s(c[2]));
            b.push(7);
            if radius {
                b.extend(f64s(r));
            }
        }
        b
    }

    #[test]
    fn every_format_gives_the_same_points() {
        // y goes through f32 in the PLY files: keep it exact there.
        let centres = CENTRES
            .map(|c| [c[0], f64::from(c[1] as f32), c[2]])
            .to_vec();
        let with = Points {
            centres: centres.clone(),
            radii: Some(RADII.to_vec()),
        };
        let ascii: String = CENTRES
            .iter()
            .zip(RADII)
            .map(|(c, r)| format!("{} {} {} 7 {r}\n", c[0], c[1] as f32, c[2]))
            .collect();
        assert_eq!(
            read_points(&ply("ascii", ascii.as_bytes(), true), "ply").unwrap(),
            with
        );
        for big in [false, true] {
            let encoding = if big {
                "binary_big_endian"
            } else {
                "binary_little_endian"
            };
            let got = read_points(&ply(encoding, &binary(big, true), true), "ply").unwrap();
            assert_eq!(got, with, "{encoding}");
            let got = read_points(&ply(encoding, &binary(big, false), false), "ply").unwrap();
            assert_eq!(got.radii, None);
            assert_eq!(got.centres, centres);
        }
        let csv = format!(
            "# a comment\nradius, z,x,y\n\n{},{},{},{}\n{},{},{},{}\n",
            RADII[0],
            CENTRES[0][2],
            CENTRES[0][0],
            centres[0][1],
            RADII[1],
            CENTRES[1][2],
            CENTRES[1][0],
            centres[1][1],
        );
        assert_eq!(read_points(csv.as_bytes(), "csv").unwrap(), with);
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 4), }";
        let padded = format!("{header:<117}\n");
        npy.extend((padded.len() as u16).to_le_bytes());
        npy.extend(padded.as_bytes());
        for (c, r) in centres.iter().zip(RADII) {
            for v in [c[0], c[1], c[2], r] {
                npy.extend(v.to_le_bytes());
            }
        }
        assert_eq!(read_points(&npy, "npy").unwrap(), with);
    }

    #[test]
    fn bad_files_say_where_and_what() {
        let cases: [(&[u8], &str, &str); 9] = [
            (
                b"x,y,z\n1,2,3\n4,5\n",
                "csv",
                "line 3: 2 values, expected 3",
            ),
            (
                b"x,y,z\n1,2,oops\n",
                "csv",
                "line 2, column 3: `oops` is not a number",
            ),
            (b"x,y,w\n1,2,3\n", "csv", "line 1: unknown column `w`"),
            (b"x,y\n1,2\n", "csv", "no `z` column"),
            (b"x,y,z\n", "csv", "holds no points"),
            (
                b"ply\nformat binary_little_endian 1.0\nelement vertex 9\nproperty float x\n\
               property float y\nproperty float z\nend_header\n\0\0\0\0",
                "ply",
                "9 vertices of 12 bytes need 108 bytes, the file holds 4",
            ),
            (
                b"ply\nformat ascii 1.0\nelement face 1\nend_header\n",
                "ply",
                "line 3: the first element is `face`",
            ),
            (
                b"\x93NUMPY\x01\x00\x10\x00{'descr': '<i4'}",
                "npy",
                "dtype '<i4'",
            ),
            (b"x", "xyz", "unknown point format `.xyz`"),
        ];
        for (bytes, ext, want) in cases {
            let e = read_points(bytes, ext).unwrap_err().to_string();
            assert!(
                e.contains(want),
                "{ext} {:?}: {e}",
                String::from_utf8_lossy(bytes)
            );
        }
    }
}
