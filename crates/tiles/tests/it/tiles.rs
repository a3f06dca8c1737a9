//! Tile sets: every format read back, the checker finding what is wrong, index errors
//! with their place, parts from several runs checked as one, and a tile set rendering as
//! the one mesh of its grid.

use std::path::{Path, PathBuf};

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use texfrac_fractal::{Schedule, TerrainParams, Tile, TileWindow, grid_triangles};
use texfrac_geometry::{Ray, Shape, TriangleMesh};
use texfrac_tiles::{
    TILE_FORMATS, TileError, TileFormat, TilePlace, TileSetIndex, TileSetShape, TileSetSpec,
    check_tile_sets, read_tile_heights, write_tile_set,
};

fn terrain(levels: u32) -> TerrainParams {
    TerrainParams {
        levels,
        h: 0.7,
        sigma: 0.3,
        schedule: Schedule::Exact,
        seed: 12,
    }
}

fn write(spec: &TileSetSpec, dir: &Path) -> TileSetIndex {
    write_tile_set(spec, dir, &|_| {}, &|| false).unwrap().0
}

#[test]
fn every_format_reads_back_what_was_made_and_checks_clean() {
    let root = tempfile::tempdir().unwrap();
    for format in TILE_FORMATS {
        let dir = root.path().join(format.name());
        let spec = TileSetSpec {
            lod: 1,
            root_size: 100.0,
            ..TileSetSpec::new(terrain(6), format, 16)
        };
        let index = write(&spec, &dir);
        assert_eq!(index.levels.len(), 2);
        assert_eq!(index.levels[0].tiles.len(), 16);
        let back = TileSetIndex::read(&dir).unwrap();
        assert_eq!(back, index);
        for t in &index.levels[0].tiles {
            let place = TilePlace {
                spacing: 100.0 / 64.0,
                window: t.window(),
            };
            let stored =
                read_tile_heights(&dir.join(&t.file), format, &place, index.quantisation).unwrap();
            let made = Tile::generate(&terrain(6), t.window()).unwrap();
            for (s, m) in stored.iter().zip(made.heights()) {
                let err = (s - m).abs();
                match (index.quantisation, index.height_step) {
                    (Some(q), _) => {
                        assert!(err <= 0.5 * q.scale * (1.0 + 1e-9), "{format:?} {err}")
                    }
                    (_, Some(step)) => assert!(err <= 0.5 * step, "{format:?} {err}"),
                    _ => assert_eq!(*s, f64::from(*m as f32), "{format:?}"),
                }
            }
            let (lo, hi) = stored
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            assert_eq!((t.min, t.max), (lo, hi));
        }
        let report = check_tile_sets(std::slice::from_ref(&dir), &|_| {}).unwrap();
        assert!(report.is_clean(), "{format:?}: {:?}", report.described);
        assert_eq!((report.tiles, report.edges), (20, 24 + 4));
        assert_eq!(report.edge_vertices, 24 * 17 + 4 * 17);
        assert_eq!(report.lod_vertices, 4 * 17 * 17);
    }
}

/// A tile file replaced by the tile one vertex along: the checker names it.
#[test]
fn the_checker_finds_a_tile_shifted_by_one_vertex_and_a_wrong_level() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("set");
    let index = write(
        &TileSetSpec {
            lod: 1,
            ..TileSetSpec::new(terrain(6), TileFormat::Exr, 16)
        },
        &dir,
    );
    let victim = &index.levels[0].tiles[5];
    let w = victim.window();
    let shifted = Tile::generate(&terrain(6), TileWindow { x0: w.x0 + 1, ..w }).unwrap();
    let values: Vec<f32> = shifted.heights().iter().map(|&h| h as f32).collect();
    texfrac_framebuffer::write_exr_channels(&dir.join(&victim.file), 17, 17, &[("Y", &values)])
        .unwrap();
    let r = check_tile_sets(std::slice::from_ref(&dir), &|_| {}).unwrap();
    assert!(r.edge_mismatches >= 4 * 16, "{r:?}");
    assert!(r.lod_mismatches > 0);
    assert!(
        r.described.iter().any(|d| d.contains(&victim.file)),
        "{:?}",
        r.described
    );

    // A coarse tile of another seed: only the levels disagree.
    let dir2 = root.path().join("set2");
    let index = write(
        &TileSetSpec {
            lod: 1,
            ..TileSetSpec::new(terrain(6), TileFormat::Exr, 16)
        },
        &dir2,
    );
    let coarse = &index.levels[1].tiles[0];
    let other = Tile::generate(
        &TerrainParams {
            seed: 13,
            ..terrain(5)
        },
        coarse.window(),
    )
    .unwrap();
    let values: Vec<f32> = other.heights().iter().map(|&h| h as f32).collect();
    texfrac_framebuffer::write_exr_channels(&dir2.join(&coarse.file), 17, 17, &[("Y", &values)])
        .unwrap();
    let r = check_tile_sets(&[dir2], &|_| {}).unwrap();
    assert!(r.lod_mismatches > 200 && r.edge_mismatches > 0, "{r:?}");
}

/// Parts written apart (as by several machines) check as one set; a part of another
/// terrain is refused by name.
#[test]
fn parts_of_one_extent_check_as_one_set() {
    let root = tempfile::tempdir().unwrap();
    let range = Some((-2.0, 2.0));
    let part = |name: &str, x0: i64, seed: u64| {
        let dir = root.path().join(name);
        let spec = TileSetSpec {
            extent: TileWindow {
                x0,
                z0: -32,
                nx: 32,
                nz: 64,
            },
            height_range: range,
            ..TileSetSpec::new(TerrainParams { seed, ..terrain(6) }, TileFormat::Png16, 16)
        };
        write(&spec, &dir);
        dir
    };
    let (a, b) = (part("a", -32, 12), part("b", 0, 12));
    let r = check_tile_sets(&[a.clone(), b], &|_| {}).unwrap();
    assert!(r.is_clean());
    assert_eq!(r.tiles, 16);
    // 4 x 4 tiles: 12 joins across, 12 down; the 4 across the parts' seam among them.
    assert_eq!(r.edges, 24);
    let c = part("c", 0, 99);
    let e = check_tile_sets(&[a, c], &|_| {}).unwrap_err();
    assert!(
        matches!(&e, TileError::Mismatch { reason, .. } if reason.contains("terrain")),
        "{e}"
    );
}

/// `text` with the `n`-th (0-based) `from` replaced by `to`.
fn replace_nth(text: &str, from: &str, to: &str, n: usize) -> String {
    let (at, _) = text.match_indices(from).nth(n).unwrap();
    format!("{}{to}{}", &text[..at], &text[at + from.len()..])
}

#[test]
fn index_errors_name_line_column_and_field() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("set");
    write(&TileSetSpec::new(terrain(5), TileFormat::Tiff, 16), &dir);
    let path = dir.join("tiles.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let cases = [
        (
            text.replace("\"seed\": 12", "\"seed\": \"twelve\""),
            "terrain.seed",
        ),
        (
            replace_nth(&text, "\"nx\": 16", "\"nx\": 0", 2),
            "levels[0].tiles[2].nx",
        ),
        (
            text.replace("\"root_size\": 1.0", "\"root_size\": -1.0"),
            "root_size",
        ),
        (text.replace("L5/", "../"), "levels[0].tiles[0].file"),
        (
            text.replace("\"format\": \"tiff\"", "\"format\": \"jpeg\""),
            "format",
        ),
    ];
    for (bad, field) in cases {
        let e = TileSetIndex::parse(&bad, &path).unwrap_err();
        let TileError::Index {
            line,
            column,
            field: f,
            ..
        } = &e
        else {
            panic!("{e}")
        };
        assert_eq!(f, field, "{e}");
        assert!(*line > 1 && *column > 1, "{e}");
        let shown = bad.lines().nth(line - 1).unwrap();
        let key = field.rsplit('.').next().unwrap().split('[').next().unwrap();
        assert!(shown.contains(key), "{e} points at `{shown}`");
    }
}

#[test]
fn a_used_folder_is_refused_and_a_failed_write_leaves_nothing() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("set");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("keep.txt"), "mine").unwrap();
    let spec = TileSetSpec::new(terrain(5), TileFormat::Png16, 16);
    let e = write_tile_set(&spec, &dir, &|_| {}, &|| false).unwrap_err();
    assert!(matches!(e, TileError::Exists { .. }));
    let fresh = root.path().join("fresh");
    let e = write_tile_set(&spec, &fresh, &|_| {}, &|| true).unwrap_err();
    assert_eq!(e, TileError::Cancelled);
    assert_eq!(
        std::fs::read_dir(root.path()).unwrap().count(),
        1,
        "only `set` is left"
    );
    // A staging folder a killed run left is replaced.
    std::fs::create_dir(root.path().join(".fresh.partial")).unwrap();
    std::fs::write(root.path().join(".fresh.partial/junk"), "x").unwrap();
    write(&spec, &fresh);
    assert!(!root.path().join(".fresh.partial").exists());
    assert!(!fresh.join("junk").exists());
    let bad = TileSetSpec {
        lod: 1,
        extent: TileWindow::square(1, 0, 8),
        ..spec
    };
    let e = write_tile_set(&bad, &root.path().join("x"), &|_| {}, &|| false).unwrap_err();
    assert!(
        matches!(&e, TileError::Spec { field, .. } if field == "extent"),
        "{e}"
    );
}

/// The set renders as one mesh of its whole grid: same hits, bit for bit.
#[test]
fn a_tile_set_renders_as_the_one_mesh_of_its_grid() {
    let root = tempfile::tempdir().unwrap();
    let dir: PathBuf = root.path().join("set");
    let spec = TileSetSpec {
        root_size: 8.0,
        ..TileSetSpec::new(terrain(6), TileFormat::Exr, 16)
    };
    write(&spec, &dir);
    // A small budget, so tiles are dropped and read again along the way.
    let set = TileSetShape::open(&dir, None, 300_000).unwrap();
    let whole = Tile::generate(&terrain(6), TileWindow::square(0, 0, 64)).unwrap();
    let s = 8.0 / 64.0;
    let positions = whole
        .heights()
        .iter()
        .enumerate()
        .map(|(k, &y)| {
            DVec3::new(
                (k % 65) as f64 * s,
                f64::from(y as f32),
                (k / 65) as f64 * s,
            )
        })
        .collect();
    let mesh = TriangleMesh::new(positions, grid_triangles(65, 65), None).unwrap();
    let mut rng = Pcg64::seed_from_u64(3);
    let mut hits = 0;
    for _ in 0..4000 {
        let o = DVec3::new(
            rng.random_range(-2.0..10.0),
            rng.random_range(1.0..4.0),
            rng.random_range(-2.0..10.0),
        );
        let target = DVec3::new(rng.random_range(0.0..8.0), 0.0, rng.random_range(0.0..8.0));
        let ray = Ray::new(o, target - o);
        let (a, b) = (
            set.basic_intersect(&ray, f64::INFINITY),
            mesh.basic_intersect(&ray, f64::INFINITY),
        );
        assert_eq!(a.map(|h| h.t.to_bits()), b.map(|h| h.t.to_bits()));
        assert_eq!(set.occluded(&ray, f64::INFINITY), b.is_some());
        if let Some(h) = a {
            hits += 1;
            let rec = set.hit_record(&ray, &h);
            let want = mesh.hit_record(&ray, &b.unwrap());
            assert_eq!((rec.p, rec.ng), (want.p, want.ng));
        }
    }
    assert!(hits > 3000, "{hits}");
    assert!(set.held_bytes() <= 300_000 + 200_000);
    assert_eq!(set.failure(), None);
}

/// A glb's JSON and binary chunks.
fn glb_chunks(path: &Path) -> (serde_json::Value, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    let n = word(12);
    let json = serde_json::from_slice(&bytes[20..20 + n]).unwrap();
    (json, bytes[20 + n + 8..].to_vec())
}

/// Accessor `k`'s elements as f64 (float, short, unsigned short and byte components;
/// normalised ones divided as glTF says).
fn accessor(json: &serde_json::Value, bin: &[u8], k: u64) -> Vec<Vec<f64>> {
    let a = &json["accessors"][k as usize];
    let v = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let width = match a["type"].as_str().unwrap() {
        "VEC3" => 3,
        "VEC2" => 2,
        _ => 1,
    };
    let (size, norm) = match a["componentType"].as_u64().unwrap() {
        5126 | 5125 => (4, 1.0),
        5122 => (2, 32767.0),
        5123 => (2, 65535.0),
        5120 => (1, 127.0),
        c => panic!("component {c}"),
    };
    let norm = if a["normalized"].as_bool() == Some(true) {
        norm
    } else {
        1.0
    };
    let stride = v["byteStride"]
        .as_u64()
        .map_or(width * size, |s| s as usize);
    let at = v["byteOffset"].as_u64().unwrap() as usize;
    let c = a["componentType"].as_u64().unwrap();
    (0..a["count"].as_u64().unwrap() as usize)
        .map(|e| {
            (0..width)
                .map(|i| {
                    let b = &bin[at + e * stride + i * size..];
                    let x = match c {
                        5126 => f64::from(f32::from_le_bytes(b[..4].try_into().unwrap())),
                        5125 => f64::from(u32::from_le_bytes(b[..4].try_into().unwrap())),
                        5122 => f64::from(i16::from_le_bytes([b[0], b[1]])),
                        5123 => f64::from(u16::from_le_bytes([b[0], b[1]])),
                        _ => f64::from(b[0] as i8),
                    };
                    x / norm
                })
                .collect()
        })
        .collect()
}

/// A terrain whose heights are large beside one tile's range: the relative layout keeps
/// more precision than `f32` heights would, every height is a whole number of steps, and
/// the check still finds edges and levels equal bit for bit, plain and quantised.
#[test]
fn glb_heights_are_relative_to_each_node_and_keep_precision_far_from_the_origin() {
    let root = tempfile::tempdir().unwrap();
    let p = TerrainParams {
        h: 0.9,
        sigma: 3000.0,
        ..terrain(9)
    };
    for quantized in [false, true] {
        let dir = root.path().join(format!("q{quantized}"));
        let spec = TileSetSpec {
            lod: 1,
            root_size: 1000.0,
            extent: TileWindow::square(128, 192, 64),
            glb_quantized: quantized,
            ..TileSetSpec::new(p, TileFormat::Glb, 16)
        };
        let index = write(&spec, &dir);
        let step = index.height_step.unwrap();
        assert_eq!(step, 2f64.powi(step.log2() as i32), "a power of two");
        let (mut err, mut f32_err, mut far) = (0f64, 0f64, 0f64);
        for t in &index.levels[0].tiles {
            let place = TilePlace {
                spacing: 1000.0 / 512.0,
                window: t.window(),
            };
            let path = dir.join(&t.file);
            let stored = read_tile_heights(&path, TileFormat::Glb, &place, None).unwrap();
            let made = Tile::generate(&p, t.window()).unwrap();
            for (s, m) in stored.iter().zip(made.heights()) {
                assert_eq!((s / step).fract(), 0.0);
                err = err.max((s - m).abs());
                f32_err = f32_err.max((f64::from(*m as f32) - m).abs());
                far = far.max(m.abs());
            }
            let (json, _) = glb_chunks(&path);
            let base = json["nodes"][0]["translation"][1].as_f64().unwrap();
            assert!((base - (t.min + t.max) / 2.0).abs() <= step, "{base} {t:?}");
        }
        assert!(err <= step / 2.0, "{err} {step}");
        if !quantized {
            assert!(
                far > 2000.0 && err * 4.0 < f32_err,
                "{far}: {err} against {f32_err}"
            );
        }
        let r = check_tile_sets(std::slice::from_ref(&dir), &|_| {}).unwrap();
        assert!(
            r.is_clean() && r.edge_vertices > 0 && r.lod_vertices > 0,
            "{r:?}"
        );
    }
}

/// Skirts hang the stated depth below the border and face outwards; UVs run 0 to 1 over
/// the set; the material is a rough non-metal.
#[test]
fn glb_tiles_have_uvs_over_the_set_a_material_and_skirts() {
    let root = tempfile::tempdir().unwrap();
    for quantized in [false, true] {
        let dir = root.path().join(format!("q{quantized}"));
        let spec = TileSetSpec {
            root_size: 64.0,
            skirts: Some(0.5),
            glb_quantized: quantized,
            ..TileSetSpec::new(terrain(6), TileFormat::Glb, 16)
        };
        let index = write(&spec, &dir);
        let step = index.height_step.unwrap();
        let mut corners = Vec::new();
        for t in &index.levels[0].tiles {
            let (json, bin) = glb_chunks(&dir.join(&t.file));
            let node = &json["nodes"][0];
            let scale: Vec<f64> = (0..3)
                .map(|k| node["scale"][k].as_f64().unwrap_or(1.0))
                .collect();
            let prim = &json["meshes"][0]["primitives"][0];
            let material = &json["materials"][prim["material"].as_u64().unwrap() as usize];
            assert_eq!(material["pbrMetallicRoughness"]["metallicFactor"], 0.0);
            let at = |name: &str| prim["attributes"][name].as_u64().unwrap();
            let pos: Vec<Vec<f64>> = accessor(&json, &bin, at("POSITION"))
                .into_iter()
                .map(|p| (0..3).map(|k| p[k] * scale[k]).collect())
                .collect();
            let uv = accessor(&json, &bin, at("TEXCOORD_0"));
            let tri = accessor(&json, &bin, prim["indices"].as_u64().unwrap());
            let grid = 17 * 17;
            assert_eq!(pos.len(), grid + 4 * 16, "one skirt vertex a border vertex");
            assert_eq!(tri.len(), 3 * (2 * 16 * 16 + 2 * 4 * 16));
            for k in grid..pos.len() {
                // Each skirt vertex lies under a border vertex, 0.5 deep (in steps).
                let b = (0..grid)
                    .find(|&g| pos[g][0] == pos[k][0] && pos[g][2] == pos[k][2])
                    .unwrap();
                assert!((pos[b][1] - pos[k][1] - 0.5).abs() <= step, "{k}");
                assert_eq!(uv[b], uv[k]);
            }
            // Skirt triangles face away from the tile's centre.
            let centre = [8.0, 8.0];
            for f in tri.chunks(3).skip(2 * 16 * 16) {
                let v: Vec<&Vec<f64>> = f.iter().map(|i| &pos[i[0] as usize]).collect();
                let (a, b) = (
                    [v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]],
                    [v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]],
                );
                // The face normal's horizontal part, a x b's x and z.
                let (nx, nz) = (a[1] * b[2] - a[2] * b[1], a[0] * b[1] - a[1] * b[0]);
                let mid = [
                    (v[0][0] + v[1][0]) / 2.0 - centre[0],
                    (v[0][2] + v[1][2]) / 2.0 - centre[1],
                ];
                assert!(nx * mid[0] + nz * mid[1] > 0.0, "{f:?} faces inwards");
            }
            for (k, p) in pos[..grid].iter().enumerate() {
                let (i, j) = ((k % 17) as f64, (k / 17) as f64);
                let want = [(t.x0 as f64 + i) / 64.0, (t.z0 as f64 + j) / 64.0];
                assert!((uv[k][0] - want[0]).abs() < 1e-5 && (uv[k][1] - want[1]).abs() < 1e-5);
                if (i, j) == (0.0, 0.0) || (i, j) == (16.0, 16.0) {
                    corners.push(uv[k].clone());
                }
                assert_eq!(p[0], i, "x runs along rows (spacing 1)");
            }
        }
        assert!(corners.contains(&vec![0.0, 0.0]) && corners.contains(&vec![1.0, 1.0]));
        let r = check_tile_sets(std::slice::from_ref(&dir), &|_| {}).unwrap();
        assert!(r.is_clean(), "{r:?}");
    }
}

/// EXR tiles carry their place in the header.
#[test]
fn exr_tiles_carry_their_place() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("set");
    let spec = TileSetSpec {
        root_size: 8.0,
        extent: TileWindow {
            x0: -32,
            z0: 16,
            nx: 32,
            nz: 16,
        },
        ..TileSetSpec::new(terrain(6), TileFormat::Exr, 16)
    };
    let index = write(&spec, &dir);
    let t = &index.levels[0].tiles[1];
    let meta = exr::meta::MetaData::read_from_file(dir.join(&t.file), false).unwrap();
    let other = &meta.headers[0].own_attributes.other;
    let get = |k: &str| other.get(&exr::meta::attribute::Text::from(k)).cloned();
    use exr::meta::attribute::AttributeValue::{F64, I32};
    assert_eq!(get("texfrac:x0"), Some(F64(-16.0)));
    assert_eq!(get("texfrac:z0"), Some(F64(16.0)));
    assert_eq!(get("texfrac:nx"), Some(I32(16)));
    assert_eq!(get("texfrac:nz"), Some(I32(16)));
    assert_eq!(get("texfrac:level"), Some(I32(6)));
    assert_eq!(get("texfrac:spacing"), Some(F64(0.125)));
    assert_eq!(get("texfrac:world_x"), Some(F64(-2.0)));
    assert_eq!(get("texfrac:world_z"), Some(F64(2.0)));
}

/// GeoTIFF tiles: DEFLATE with the float predictor, a metre unit and a no-data value in
/// GDAL's tags, and with an EPSG code that CRS and the map origin in the tie point.
#[test]
fn geotiff_tiles_are_compressed_and_carry_unit_nodata_and_crs() {
    use tiff::decoder::Decoder;
    use tiff::tags::Tag;
    let root = tempfile::tempdir().unwrap();
    for epsg in [None, Some(32633)] {
        let dir = root.path().join(format!("{epsg:?}"));
        let spec = TileSetSpec {
            root_size: 64.0,
            map: texfrac_tiles::MapPlace {
                epsg,
                origin: (500_000.0, 4_000_000.0),
            },
            ..TileSetSpec::new(terrain(7), TileFormat::Tiff, 64)
        };
        let index = write(&spec, &dir);
        let t = &index.levels[0].tiles[3];
        let path = dir.join(&t.file);
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(size < 65 * 65 * 4 * 9 / 10, "{size} bytes");
        let mut d = Decoder::new(std::fs::File::open(&path).unwrap()).unwrap();
        let tag = |d: &mut Decoder<std::fs::File>, t: u16| {
            d.get_tag(Tag::from_u16_exhaustive(t)).unwrap()
        };
        assert_eq!(tag(&mut d, 259).into_u16().unwrap(), 8, "DEFLATE");
        assert_eq!(tag(&mut d, 317).into_u16().unwrap(), 3, "float predictor");
        assert_eq!(
            tag(&mut d, 42113).into_string().unwrap(),
            texfrac_tiles::TIFF_NODATA
        );
        assert!(
            tag(&mut d, 42112)
                .into_string()
                .unwrap()
                .contains("unittype\">metre<")
        );
        let keys = tag(&mut d, 34735).into_u16_vec().unwrap();
        let key = |k: u16| keys.chunks(4).find(|e| e[0] == k).map(|e| e[3]);
        assert_eq!(key(3072), epsg, "ProjectedCSTypeGeoKey");
        assert_eq!(key(1024), Some(if epsg.is_some() { 1 } else { 32767 }));
        assert_eq!(key(4099), Some(9001), "heights in metres");
        let tie = tag(&mut d, 33922).into_f64_vec().unwrap();
        assert_eq!(
            &tie[3..5],
            &[500_000.0 + 64.0 * 0.5, 4_000_000.0 - 64.0 * 0.5]
        );
        let heights = read_tile_heights(
            &path,
            TileFormat::Tiff,
            &TilePlace {
                spacing: 0.5,
                window: t.window(),
            },
            None,
        )
        .unwrap();
        let made = Tile::generate(&terrain(7), t.window()).unwrap();
        assert!(
            heights
                .iter()
                .zip(made.heights())
                .all(|(a, b)| *a == f64::from(*b as f32))
        );
    }
}

/// OBJ and PLY tiles are streamed (no mesh is built): a tile of another seed swapped in
/// is still found along its edges and against the coarser level, and named.
#[test]
fn the_streaming_check_finds_a_swapped_obj_or_ply_tile() {
    let root = tempfile::tempdir().unwrap();
    for format in [TileFormat::Obj, TileFormat::Ply] {
        let set = |name: &str, seed: u64| {
            let dir = root.path().join(format!("{}-{name}", format.name()));
            let spec = TileSetSpec {
                lod: 1,
                ..TileSetSpec::new(TerrainParams { seed, ..terrain(6) }, format, 16)
            };
            (write(&spec, &dir), dir)
        };
        let ((index, good), (_, other)) = (set("good", 12), set("other", 13));
        let clean = check_tile_sets(std::slice::from_ref(&good), &|_| {}).unwrap();
        assert!(clean.is_clean(), "{format:?}: {:?}", clean.described);
        let victim = &index.levels[0].tiles[5];
        std::fs::copy(other.join(&victim.file), good.join(&victim.file)).unwrap();
        let r = check_tile_sets(std::slice::from_ref(&good), &|_| {}).unwrap();
        // Tile 5 of 4 x 4 is inside: its 4 edges of 17 vertices, all but the shared
        // corners (which another tile also holds) differing in nearly every vertex.
        assert!(r.edge_mismatches >= 4 * 15, "{format:?}: {r:?}");
        assert!(r.lod_mismatches > 0, "{format:?}: {r:?}");
        assert!(
            r.described.iter().any(|d| d.contains(&victim.file)),
            "{format:?}: {:?}",
            r.described
        );
    }
}

/// A malformed OBJ or PLY tile is refused with its file named (and the line, for OBJ).
#[test]
fn a_malformed_mesh_tile_is_named_with_its_line() {
    let root = tempfile::tempdir().unwrap();
    for format in [TileFormat::Obj, TileFormat::Ply] {
        let dir = root.path().join(format.name());
        let index = write(&TileSetSpec::new(terrain(5), format, 16), &dir);
        let victim = dir.join(&index.levels[0].tiles[2].file);
        let bytes = std::fs::read(&victim).unwrap();
        let (broken, needle) = match format {
            // Line 1 is the comment, so the tenth vertex is on line 11.
            TileFormat::Obj => {
                let text = String::from_utf8(bytes).unwrap();
                let tenth = text.lines().nth(10).unwrap().to_string();
                assert!(tenth.starts_with("v "), "{tenth}");
                let bad = text.replacen(&tenth, "v 0.5 zero 0.25", 1);
                (bad.into_bytes(), "line 11: `v` wants numbers, got `zero`")
            }
            // Cut inside the faces.
            _ => (bytes[..bytes.len() - 20].to_vec(), "the file ends here"),
        };
        std::fs::write(&victim, broken).unwrap();
        let e = check_tile_sets(std::slice::from_ref(&dir), &|_| {})
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&victim.display().to_string()) && e.contains(needle),
            "{format:?}: {e}"
        );
    }
}

/// Parts written apart with the default quantisation check as one set: the png16 codes'
/// range depends on the terrain's parameters, not on the part's window.
#[test]
fn parts_with_the_default_quantisation_check_as_one_set() {
    let root = tempfile::tempdir().unwrap();
    let part = |name: &str, x0: i64, nx: usize| {
        let dir = root.path().join(name);
        let spec = TileSetSpec {
            extent: TileWindow {
                x0,
                z0: 0,
                nx,
                nz: 64,
            },
            lod: 1,
            ..TileSetSpec::new(terrain(6), TileFormat::Png16, 16)
        };
        let (index, report) = write_tile_set(&spec, &dir, &|_| {}, &|| false).unwrap();
        assert_eq!(report.clamped, 0, "{name}");
        (index, dir)
    };
    let ((ia, a), (ib, b)) = (part("a", 0, 16), part("b", 16, 112));
    assert_eq!(ia.quantisation, ib.quantisation);
    let r = check_tile_sets(&[a.clone(), b], &|_| {}).unwrap();
    assert!(r.is_clean(), "{:?}", r.described);
    // Level 6: 1 + 7 columns of 4 tiles; level 5: 1 + 4 columns of 2 (the parts' seam at
    // x 8 of level 5 is inside no tile of either), over two root squares.
    assert_eq!(r.tiles, 4 + 28 + 2 + 8);
}

/// Parts of other png16 quantisations are refused with what to pass.
#[test]
fn parts_of_other_quantisations_are_told_what_to_pass() {
    let root = tempfile::tempdir().unwrap();
    let part = |name: &str, x0: i64, range| {
        let dir = root.path().join(name);
        let spec = TileSetSpec {
            extent: TileWindow::square(x0, 0, 32),
            height_range: range,
            ..TileSetSpec::new(terrain(6), TileFormat::Png16, 16)
        };
        write(&spec, &dir);
        dir
    };
    let (a, b) = (part("a", 0, None), part("b", 32, Some((-1.0, 1.0))));
    let e = check_tile_sets(&[a, b], &|_| {}).unwrap_err().to_string();
    assert!(
        e.contains("`quantisation` differs") && e.contains("the same `--height-range LO HI`"),
        "{e}"
    );
}
