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
    /// Each point's colour, linear RGB, when the file gives one.
    pub colors: Option<Vec<[f64; 3]>>,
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
/// - `ply`: the `vertex` element of a PLY file, ASCII or binary of either byte order,
///   with numeric `x`, `y`, `z` and optionally `radius` and a colour `red`, `green`,
///   `blue` (integers 0 to 255 are sRGB-encoded, as point clouds store them, and decoded;
///   floats are linear); other properties are skipped;
/// - `csv`: a header naming the columns (`x`, `y`, `z`, optionally `radius` and a linear
///   colour `red`, `green`, `blue`, in any order), then one point a line; blank lines and
///   lines starting with `#` are skipped;
/// - `npy`: a little-endian `float32` or `float64` array in C order of shape `(N, 3)`
///   (centres), `(N, 4)` (and radii), `(N, 6)` (centres and linear colours) or `(N, 7)`
///   (centres, radii and colours).
///
/// Colours must be finite and at least 0.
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

/// Where a point's values lie in a row of them.
#[derive(Clone, Copy)]
struct Layout {
    /// Values a point.
    width: usize,
    xyz: [usize; 3],
    radius: Option<usize>,
    rgb: Option<[usize; 3]>,
    /// Whether the colour is sRGB-encoded bytes (PLY integers) rather than linear.
    srgb_bytes: bool,
}

/// Splits `values`, a point each `layout.width`, into centres, radii and colours.
fn from_rows(values: Vec<f64>, layout: Layout) -> Result<Points, PointsError> {
    let rows = values.chunks_exact(layout.width);
    let centres = rows.clone().map(|r| layout.xyz.map(|c| r[c])).collect();
    let radii = layout.radius.map(|c| rows.clone().map(|r| r[c]).collect());
    let colors = match layout.rgb {
        None => None,
        Some(rgb) => Some(
            rows.enumerate()
                .map(|(k, r)| {
                    color(rgb.map(|c| r[c]), layout.srgb_bytes)
                        .map_err(|why| bad(format!("point {k}: {why}")))
                })
                .collect::<Result<_, _>>()?,
        ),
    };
    Ok(Points {
        centres,
        radii,
        colors,
    })
}

/// A point's colour from its three values, linear.
fn color(c: [f64; 3], srgb_bytes: bool) -> Result<[f64; 3], String> {
    if let Some(v) = c.iter().find(|v| !v.is_finite() || **v < 0.0) {
        return Err(format!("colour {c:?}: {v} is not a finite number >= 0"));
    }
    if !srgb_bytes {
        return Ok(c);
    }
    if let Some(v) = c.iter().find(|v| **v > 255.0) {
        return Err(format!("colour {c:?}: {v} is over 255, the largest byte"));
    }
    Ok(c.map(|v| f64::from(texfrac_framebuffer::srgb_decode((v / 255.0) as f32))))
}

/// Which of `names` are `x`, `y`, `z`, `radius` and `red`, `green`, `blue` (a linear
/// colour); `what` names a column in errors.
fn columns<S: AsRef<str>>(names: &[S], what: &str) -> Result<Layout, PointsError> {
    let find = |want: &str| names.iter().position(|n| n.as_ref() == want);
    let mut xyz = [0; 3];
    for (slot, axis) in xyz.iter_mut().zip(["x", "y", "z"]) {
        *slot = find(axis).ok_or_else(|| bad(format!("no `{axis}` {what}")))?;
    }
    let rgb = ["red", "green", "blue"].map(find);
    let rgb = match rgb {
        [Some(r), Some(g), Some(b)] => Some([r, g, b]),
        [None, None, None] => None,
        _ => {
            return Err(bad(format!(
                "a colour needs all of `red`, `green` and `blue` ({what}s), or none"
            )));
        }
    };
    Ok(Layout {
        width: names.len(),
        xyz,
        radius: find("radius"),
        rgb,
        srgb_bytes: false,
    })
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
    const KNOWN: [&str; 7] = ["x", "y", "z", "radius", "red", "green", "blue"];
    if let Some(odd) = names.iter().find(|n| !KNOWN.contains(n)) {
        return Err(bad(format!(
            "line {header_line}: unknown column `{odd}` in the header (columns: {})",
            KNOWN.join(", ")
        )));
    }
    let layout = columns(&names, "column in the header")?;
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
    from_rows(values, layout)
}

fn read_ply(bytes: &[u8]) -> Result<Points, PointsError> {
    let mut picked = None;
    let mut pick = |names: &[&str], integers: &[bool]| {
        let layout = columns(names, "property in the `vertex` element").map_err(|e| e.reason)?;
        let srgb_bytes = match layout.rgb {
            Some(c) if c.iter().all(|&k| integers[k]) => true,
            Some(c) if c.iter().any(|&k| integers[k]) => {
                return Err(
                    "`red`, `green` and `blue` are of different types: give all three \
                            as integers (sRGB bytes) or as floats (linear)"
                        .into(),
                );
            }
            _ => false,
        };
        picked = Some(Layout {
            srgb_bytes,
            ..layout
        });
        Ok(())
    };
    let (mut values, mut rows) = (Vec::new(), 0);
    let mut row = |v: &[f64]| {
        rows += 1;
        check_count(rows).map_err(|e| e.reason)?;
        values.extend_from_slice(v);
        Ok(())
    };
    crate::stream::ply_vertex_rows(bytes, &mut pick, &mut row).map_err(bad)?;
    from_rows(
        values,
        picked.expect("the vertex element's columns come first"),
    )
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
        [n, w @ (3 | 4 | 6 | 7)] => (*n, *w),
        _ => {
            return Err(bad(format!(
                "NPY: shape {shape}, expected (N, 3), (N, 4), (N, 6) or (N, 7)"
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
    let values = match size {
        8 => (data.chunks_exact(8))
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect(),
        _ => (data.chunks_exact(4))
            .map(|b| f64::from(f32::from_le_bytes(b.try_into().expect("4 bytes"))))
            .collect(),
    };
    let radius = matches!(width, 4 | 7).then_some(3);
    let first = 3 + usize::from(radius.is_some());
    let layout = Layout {
        width,
        xyz: [0, 1, 2],
        radius,
        rgb: (width >= 6).then_some([first, first + 1, first + 2]),
        srgb_bytes: false,
    };
    from_rows(values, layout)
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
            colors: None,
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
                "vertex 0: the file ends here",
            ),
            (
                b"ply\nformat ascii 1.0\nelement face 1\nend_header\n\n",
                "ply",
                "no `vertex` element",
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

    #[test]
    fn colours_are_read_linear_and_bytes_decoded_from_srgb() {
        let decoded = |b: f64| f64::from(texfrac_framebuffer::srgb_decode((b / 255.0) as f32));
        let bytes = read_points(
            b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
              property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
              end_header\n0 0 0 255 128 0\n1 2 3 10 20 30\n",
            "ply",
        )
        .unwrap();
        let want = [
            [1.0, decoded(128.0), 0.0],
            [decoded(10.0), decoded(20.0), decoded(30.0)],
        ];
        assert_eq!(bytes.colors.as_deref(), Some(&want[..]));
        assert!(
            (want[0][1] - 0.2158605).abs() < 1e-6,
            "sRGB 128 is linear 0.216"
        );
        let floats = read_points(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
              property float z\nproperty float red\nproperty float green\nproperty float blue\n\
              end_header\n0 0 0 0.5 0.25 2\n",
            "ply",
        )
        .unwrap();
        assert_eq!(floats.colors, Some(vec![[0.5, 0.25, 2.0]]));
        let csv = read_points(b"blue,x,y,z,red,green\n0.3,1,2,3,0.1,0.2\n", "csv").unwrap();
        assert_eq!(csv.colors, Some(vec![[0.1, 0.2, 0.3]]));
        assert_eq!(csv.centres, vec![[1.0, 2.0, 3.0]]);
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        let header = format!(
            "{:<117}\n",
            "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 7), }"
        );
        npy.extend((header.len() as u16).to_le_bytes());
        npy.extend(header.as_bytes());
        for v in [1.0f64, 2.0, 3.0, 0.5, 0.1, 0.2, 0.3] {
            npy.extend(v.to_le_bytes());
        }
        let npy = read_points(&npy, "npy").unwrap();
        assert_eq!(npy.radii, Some(vec![0.5]));
        assert_eq!(npy.colors, Some(vec![[0.1, 0.2, 0.3]]));
    }

    #[test]
    fn bad_colours_say_which_point_and_why() {
        let ply = |types: [&str; 3], row: &str| {
            format!(
                "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
                 property float z\nproperty {} red\nproperty {} green\nproperty {} blue\n\
                 end_header\n0 0 0 1 1 1\n{row}\n",
                types[0], types[1], types[2]
            )
        };
        let cases = [
            (
                ply(["ushort"; 3], "0 0 0 300 0 0"),
                "ply",
                "point 1: colour [300.0, 0.0, 0.0]: 300 is over 255",
            ),
            (
                ply(["uchar", "float", "uchar"], "0 0 0 1 1 1"),
                "ply",
                "of different types",
            ),
            (
                "x,y,z,red,green\n0,0,0,1,1\n".to_owned(),
                "csv",
                "needs all of `red`, `green` and `blue`",
            ),
            (
                "x,y,z,red,green,blue\n0,0,0,1,-1,1\n".to_owned(),
                "csv",
                "point 0: colour [1.0, -1.0, 1.0]: -1 is not",
            ),
            (
                "x,y,z,rgb\n0,0,0,1\n".to_owned(),
                "csv",
                "unknown column `rgb`",
            ),
        ];
        for (text, ext, want) in cases {
            let e = read_points(text.as_bytes(), ext).unwrap_err().to_string();
            assert!(e.contains(want), "{text}: {e}");
        }
    }
}
