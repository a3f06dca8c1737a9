//! The other six published crates, the way a program that reads scene files uses them: a
//! scene parsed by `texfrac-scene`, drawn by both renderers of `texfrac-render`, exported
//! to POV-Ray by `texfrac-export`, one light's shading by `texfrac-shading` checked
//! against the Phong formula, a terrain written and read back by `texfrac-meshio`, and a
//! tile set written and checked by `texfrac-tiles`.

use std::path::Path;

use texfrac_fractal::{Schedule, Terrain, TerrainParams};
use texfrac_geometry::glam::DVec3;
use texfrac_geometry::{Hit, Ray, Shape, Sphere};
use texfrac_meshio::{MeshFormat, read_mesh, write_mesh};
use texfrac_render::{Control, Renderer, render};
use texfrac_shading::{Light, Material, Whitted, World};
use texfrac_tiles::{TileFormat, TileSetSpec, check_tile_sets, write_tile_set};

use crate::check;

const SCENE: &str = r#"
[camera]
eye = [0.0, 0.5, 5.0]
look_at = [0.0, 0.0, 0.0]
fov_deg = 40.0
[render]
width = 48
height = 32
[[light]]
type = "point"
position = [3.0, 4.0, 5.0]
[[object]]
shape = "sphere"
radius = 1.0
[[object]]
shape = "plane"
point = [0.0, -1.0, 0.0]
normal = [0.0, 1.0, 0.0]
size = [20.0, 20.0]
"#;

/// One sphere lit head-on: the world `texfrac-shading` shades through.
struct Lone(Sphere, Material, Vec<Light>);

impl World for Lone {
    fn intersect(&self, r: &Ray, t: f64) -> Option<Hit> {
        self.0.intersect(r, t)
    }
    fn occluded(&self, r: &Ray, t: f64) -> bool {
        self.0.occluded(r, t)
    }
    fn material(&self, _: u32) -> &Material {
        &self.1
    }
    fn lights(&self) -> &[Light] {
        &self.2
    }
    fn ambient(&self) -> DVec3 {
        DVec3::ONE
    }
    fn background(&self, _: DVec3) -> DVec3 {
        DVec3::ZERO
    }
}

pub fn run(out: &Path, failures: &mut Vec<String>) -> Result<(), String> {
    let mut scene =
        texfrac_scene::parse_scene(SCENE, "consumer.toml").map_err(|e| e.to_string())?;
    let (traced, _) = render(&scene, &Control::new()).map_err(|e| e.to_string())?;
    scene.settings.renderer = Renderer::Priority;
    let (pieces, _) = render(&scene, &Control::new()).map_err(|e| e.to_string())?;
    check(
        "both renderers see the sphere in the centre and the floor at the bottom",
        [&traced, &pieces]
            .iter()
            .all(|fb| fb.get(24, 16).id == 1 && fb.get(2, 31).id == 2),
        failures,
    );
    let pov = texfrac_export::to_povray(&scene, "consumer").map_err(|e| e.to_string())?;
    check(
        "the POV-Ray export has the sphere and the floor (a finite plane: two triangles)",
        pov.text.contains("sphere {") && pov.text.contains("mesh2 {"),
        failures,
    );

    let light = Light::Point {
        position: DVec3::new(0.0, 0.0, 10.0),
        intensity: DVec3::ONE,
    };
    let m = Material::default();
    let world = Lone(Sphere::new(1.0).map_err(|e| e.to_string())?, m, vec![light]);
    let c = Whitted::default().radiance(&world, &Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z));
    check(
        "head-on, a sphere's colour is ambient + diffuse + the whole highlight",
        (c - (m.ka * m.color + m.kd * m.color + DVec3::splat(m.ks))).length() < 1e-9,
        failures,
    );

    let terrain = TerrainParams {
        levels: 5,
        h: 0.8,
        sigma: 0.3,
        schedule: Schedule::Paper,
        seed: 2,
    };
    let mesh = Terrain::generate(&terrain)
        .map_err(|e| e.to_string())?
        .mesh(1.0);
    let ply = out.join("terrain.ply");
    let format = MeshFormat::from_path(&ply).map_err(|e| e.to_string())?;
    write_mesh(
        &ply,
        format,
        "consumer",
        &mesh.positions,
        &mesh.normals,
        &mesh.triangles,
    )
    .map_err(|e| e.to_string())?;
    let bytes = std::fs::read(&ply).map_err(|e| format!("{}: {e}", ply.display()))?;
    let back = read_mesh(&bytes, "ply").map_err(|e| e.to_string())?;
    check(
        "the terrain's PLY reads back with its 2048 triangles",
        back.triangles().len() == mesh.triangles.len() && mesh.triangles.len() == 2048,
        failures,
    );

    let tiles = out.join("tiles");
    let _ = std::fs::remove_dir_all(&tiles);
    let spec = TileSetSpec::new(terrain, TileFormat::Png16, 16);
    let (_, report) =
        write_tile_set(&spec, &tiles, &|_| {}, &|| false).map_err(|e| e.to_string())?;
    let checked =
        check_tile_sets(std::slice::from_ref(&tiles), &|_| {}).map_err(|e| e.to_string())?;
    check(
        "a level-5 tile set of 4 tiles writes and checks clean",
        report.tiles == 4 && checked.is_clean(),
        failures,
    );
    Ok(())
}
