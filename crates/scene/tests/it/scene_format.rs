//! The scene format's schema (`texfrac_scene::format`) against the file model, the
//! validator and `docs/scene-format.md`: every key's example value is accepted where the
//! schema puts it, every key the model reads has a schema entry and every entry a key,
//! and the documentation is the schema's (set `TEXFRAC_BLESS=1` to rewrite it).

use std::collections::BTreeSet;
use std::path::Path;

use texfrac_scene::format::{Key, TABLES, Table, markdown};
use texfrac_scene::parse_scene_in;

const CAMERA: &str = "[camera]\neye = [0.0, 2.0, 8.0]\nlook_at = [0.0, 1.0, 0.0]\nfov_deg = 40.0\n";
const LIGHT: &str = "[[light]]\ntype = \"point\"\nposition = [3.0, 5.0, 4.0]\n";
const BALL_NAMED: &str =
    "[[object]]\nshape = \"sphere\"\nradius = 1.0\nname = \"ball\"\nmaterial = \"m\"\n";
const BALL: &str = "[[object]]\nshape = \"sphere\"\nradius = 1.0\nmaterial = \"m\"\n";

fn required(keys: &[Key]) -> impl Iterator<Item = &Key> {
    keys.iter().filter(|k| k.default == "required")
}

/// The table a kind belongs to (or the first kind of a tagged table's common keys).
fn kind_table(t: &Table) -> Option<&'static Table> {
    let mut kinds = TABLES
        .iter()
        .filter(|k| k.path == t.path && k.kind.is_some());
    match t.kind {
        Some(own) => kinds.find(|k| k.kind == Some(own)),
        None => kinds.next(),
    }
}

fn common_table(path: &str) -> &'static Table {
    TABLES
        .iter()
        .find(|t| t.path == path && t.kind.is_none())
        .expect("every path has a common table")
}

/// The lines of table `t` holding its required keys (and its kind's) plus `key`.
fn lines(t: &Table, key: &Key) -> String {
    let common = common_table(t.path);
    let kind = kind_table(t);
    let mut out: Vec<String> = Vec::new();
    if let Some((tag, name)) = kind.and_then(|k| k.kind) {
        out.push(format!("{tag} = \"{name}\""));
    }
    // A terrain from a tile set takes none of the generator's keys.
    let from_tiles = key.name == "tiles" || key.name == "level";
    let tiles = kind.and_then(|k| k.keys.iter().find(|k| k.name == "tiles"));
    let keys = required(common.keys)
        .chain(
            kind.into_iter()
                .filter(|_| !from_tiles)
                .flat_map(|k| required(k.keys)),
        )
        .chain(tiles.filter(|_| from_tiles))
        .chain([key]);
    for k in keys {
        let line = format!("{} = {}", k.name, k.example);
        if !out.contains(&line) && !out.iter().any(|l| l.starts_with(&format!("{} =", k.name))) {
            out.push(line);
        }
    }
    // A point set takes `radius` only from a file without radii.
    let spheres = kind.is_some_and(|k| k.kind == Some(("shape", "spheres")));
    if spheres && key.name == "radius" {
        out = (out.into_iter())
            .map(|l| l.replace("\"points.csv\"", "\"centres.csv\""))
            .collect();
    }
    out.join("\n") + "\n"
}

/// A whole scene in which table `t` holds `body`.
fn scene(t: &Table, key: &Key, body: &str) -> String {
    match t.path {
        "camera" => format!("[camera]\n{body}{LIGHT}"),
        "render" => format!("{CAMERA}[render]\n{body}"),
        "light" => format!("{CAMERA}[[light]]\n{body}"),
        "material.NAME" => format!("{CAMERA}{LIGHT}[material.m]\n{body}{BALL}"),
        "material.NAME.texture" => format!("{CAMERA}[material.m.texture]\n{body}{BALL}"),
        "material.NAME.bump" => format!("{CAMERA}[material.m.bump]\n{body}{BALL}"),
        "material.NAME.mapping" => {
            let object = match key.name {
                "theta_deg" | "phi_deg" => "shape = \"sphere\"\nradius = 1.0",
                "h" => "shape = \"cylinder\"\naxis = [0.0, 2.0, 0.0]\nradius = 1.0",
                _ => "shape = \"plane\"",
            };
            format!(
                "{CAMERA}[material.m.texture]\ntype = \"checker\"\n[material.m.mapping]\n{body}\
                 [[object]]\n{object}\nmaterial = \"m\"\n"
            )
        }
        // A template is drawn only where an instance places it.
        "object" if key.name == "template" => format!(
            "{CAMERA}{LIGHT}[material.m]\n[[object]]\n{body}name = \"ball\"\n\
             [[instance]]\nobject = \"ball\"\n"
        ),
        "object" => format!("{CAMERA}{LIGHT}[material.m]\n[[object]]\n{body}"),
        "object.transform" => format!(
            "{CAMERA}[[object]]\nshape = \"sphere\"\nradius = 1.0\n[object.transform]\n{body}"
        ),
        "instance" => format!("{CAMERA}{BALL_NAMED}[material.m]\n[[instance]]\n{body}"),
        "instance.transform" => format!(
            "{CAMERA}{BALL_NAMED}[material.m]\n[[instance]]\nobject = \"ball\"\n\
             [instance.transform]\n{body}"
        ),
        "verify" => format!("{CAMERA}[verify]\n{body}"),
        other => panic!("no scene template for `{other}`"),
    }
}

#[test]
fn every_key_example_is_accepted_where_the_schema_puts_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("mesh.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("points.csv"), "x,y,z,radius\n0,0,0,1\n").unwrap();
    std::fs::write(dir.path().join("centres.csv"), "x,y,z\n0,0,0\n").unwrap();
    // The tile set the `tiles` and `level` examples name: levels 6 and 5.
    let terrain = texfrac_fractal::TerrainParams {
        levels: 6,
        h: 0.8,
        sigma: 0.3,
        schedule: texfrac_fractal::Schedule::Paper,
        seed: 1,
    };
    let spec = texfrac_tiles::TileSetSpec {
        lod: 1,
        ..texfrac_tiles::TileSetSpec::new(terrain, texfrac_tiles::TileFormat::Png16, 32)
    };
    texfrac_tiles::write_tile_set(&spec, &dir.path().join("island"), &|_| {}, &|| false).unwrap();
    let mut checked = 0;
    for t in TABLES {
        for key in t.keys {
            let text = scene(t, key, &lines(t, key));
            if let Err(e) = parse_scene_in(&text, "example.toml", dir.path()) {
                panic!("{} `{}` = {}: {e}\n{text}", t.path, key.name, key.example);
            }
            checked += 1;
        }
    }
    assert!(checked > 80, "{checked} keys");
}

/// The fields the model reads in the table at `path`, from serde's list in the error
/// for an unknown key (tagged tables get a tag no kind has, so that the kind check
/// leaves the key to serde).
fn model_fields(path: &str) -> BTreeSet<String> {
    let t = common_table(path);
    let body = match t
        .keys
        .iter()
        .find(|k| k.default == "required" && k.ty == "string")
    {
        Some(tag) if kind_table(t).is_some() => format!("{} = \"no-such-kind\"\n", tag.name),
        _ => String::new(),
    };
    let text = scene(t, &t.keys[0], &format!("{body}not_a_key = 1\n"));
    let err = parse_scene_in(&text, "fields.toml", Path::new(".")).unwrap_err();
    let list = err
        .reason
        .split_once("expected")
        .unwrap_or_else(|| panic!("{path}: {err}"))
        .1;
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_owned)
        .collect()
}

#[test]
fn the_schema_lists_exactly_the_keys_the_model_reads() {
    let paths: BTreeSet<&str> = TABLES.iter().map(|t| t.path).collect();
    for path in paths {
        let schema: BTreeSet<String> = TABLES
            .iter()
            .filter(|t| t.path == path)
            .flat_map(|t| t.keys.iter().map(|k| k.name.to_owned()))
            .collect();
        assert_eq!(model_fields(path), schema, "{path}");
    }
}

#[test]
fn docs_scene_format_is_the_schema() {
    // The page is the repository's: a crate's package (which has no workspace two folders
    // up) carries this test but not the page.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if !root.join("Cargo.toml").is_file() {
        eprintln!("not in the texfrac repository: no docs/scene-format.md to compare");
        return;
    }
    let path = root.join("docs/scene-format.md");
    let want = markdown();
    if std::env::var_os("TEXFRAC_BLESS").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "{} differs from the schema: run `TEXFRAC_BLESS=1 cargo test -p texfrac-scene scene_format`",
        path.display()
    );
}
