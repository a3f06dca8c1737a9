//! The scene format's schema: every table and key with its type, default, unit and
//! range, in one place. The loader checks kind-specific keys against it before reading
//! values (so a key of another shape, light, texture or bump kind is reported as such,
//! whatever its value), `docs/scene-format.md` is generated from it, and tests hold it to
//! the file model and the validator (every key's example parses; every model field has
//! an entry and every entry a field).

use std::fmt::Write as _;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// One key of a table.
#[derive(Clone, Copy, Debug)]
pub struct Key {
    /// The key as written.
    pub name: &'static str,
    /// Its TOML type.
    pub ty: &'static str,
    /// Its default, `required`, or a note on when it may be left out.
    pub default: &'static str,
    /// Unit and range (what the validator enforces).
    pub rule: &'static str,
    /// What it means.
    pub doc: &'static str,
    /// A valid value, as TOML.
    pub example: &'static str,
}

/// A table of the format, or one kind of a table whose keys depend on a tag key (the
/// `shape` of an object, the `type` of a light, texture or bump).
#[derive(Clone, Copy, Debug)]
pub struct Table {
    /// Where it stands, as a field path (`object`, `material.NAME.texture`).
    pub path: &'static str,
    /// The tag key and the kind's name, for a kind.
    pub kind: Option<(&'static str, &'static str)>,
    /// What it is.
    pub doc: &'static str,
    /// Its keys (for a kind, beyond the table's common keys).
    pub keys: &'static [Key],
}

const fn key(
    name: &'static str,
    ty: &'static str,
    default: &'static str,
    rule: &'static str,
    doc: &'static str,
    example: &'static str,
) -> Key {
    Key {
        name,
        ty,
        default,
        rule,
        doc,
        example,
    }
}

const VEC3: &str = "array of 3 floats";
const PAIR: &str = "array of 2 floats";
const RGB: &str = "linear RGB, each component finite and >= 0";
const LIMIT: &str = "inline table {limit, reason}";

#[rustfmt::skip]
const THETA: Key = key("theta_deg", PAIR, "[0.0, 360.0]", "degrees, min < max <= min + 360", "Azimuths kept (about the local +y axis, from +z toward +x).", "[0.0, 180.0]");
#[rustfmt::skip]
const BASE: Key = key("base", VEC3, "[0.0, 0.0, 0.0]", "finite", "Centre of the bottom end.", "[0.0, 0.0, 0.0]");
#[rustfmt::skip]
const AXIS: Key = key("axis", VEC3, "required", "non-zero; its length is the height", "From the bottom end's centre to the top's.", "[0.0, 2.0, 0.0]");
#[rustfmt::skip]
const CAPS: Key = key("caps", "string", "\"both\"", "`both`, `none`, `bottom` or `top`", "End caps (a pointed end has none).", "\"both\"");
#[rustfmt::skip]
const WRAP: Key = key("wrap", "string", "\"repeat\"", "`repeat`, `clamp` or `mirror`", "What lies outside the texture square.", "\"repeat\"");
#[rustfmt::skip]
const PATTERN_FILTER: Key = key("filter", "string", "\"box\"", "`box` or `none`", "The exact mean of the pattern over the box around the pixel's footprint, or the pattern at one point.", "\"box\"");
#[rustfmt::skip]
const TABLE_FILTER: Key = key("filter", "string", "\"box\"", "`box`, `trilinear` or `bilinear`", "Heights (and their gradient) over the pixel's footprint: the exact mean of the bilinear table over it, or read from the table's MIP levels around its size; or bilinearly at one point.", "\"box\"");

const TRANSFORM_DOC: &str = "`translate * rotate_z * rotate_y * rotate_x * scale`: scale first, then the rotations about x, y and z, then the translation; or a `matrix` instead of the three.";
#[rustfmt::skip]
const TRANSFORM_KEYS: &[Key] = &[
    key("translate", VEC3, "[0.0, 0.0, 0.0]", "finite", "Translation.", "[1.0, 0.0, 0.0]"),
    key("rotate_deg", VEC3, "[0.0, 0.0, 0.0]", "degrees, finite", "Rotations about x, y and z.", "[0.0, 30.0, 0.0]"),
    key("scale", VEC3, "[1.0, 1.0, 1.0]", "finite, non-zero (negative mirrors)", "Scale factors.", "[1.0, 2.0, 1.0]"),
    key("matrix", "array of 4 arrays of 4 floats", "none", "rows of an invertible affine map: finite, the last `[0.0, 0.0, 0.0, 1.0]`; not with the three above", "The map row by row, acting on columns `(x, y, z, 1)`.", "[[0.0, 0.0, 1.0, 2.0], [0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]"),
];

/// Every table, in the order the format documentation lists them.
#[rustfmt::skip]
pub const TABLES: &[Table] = &[
    Table {
        path: "camera",
        kind: None,
        doc: "Where the eye is and what it sees (required).",
        keys: &[
            key("eye", VEC3, "required", "world units, finite", "Eye position.", "[0.0, 2.0, 8.0]"),
            key("look_at", VEC3, "required", "finite, not `eye`", "The point at the image centre.", "[0.0, 1.0, 0.0]"),
            key("up", VEC3, "[0.0, 1.0, 0.0]", "non-zero, not along the view", "Upward direction of the image.", "[0.0, 1.0, 0.0]"),
            key("fov_deg", "float", "required", "degrees, strictly between 0 and 180", "Vertical field of view.", "40.0"),
        ],
    },
    Table {
        path: "render",
        kind: None,
        doc: "How to render (optional; the command line may override size and samples).",
        keys: &[
            key("width", "integer", "512", "pixels, 1 to 16384; width x height at most 8192^2", "Image width.", "320"),
            key("height", "integer", "512", "pixels, 1 to 16384", "Image height.", "240"),
            key("spp", "integer", "1", "1 to 4096", "Samples a pixel: 1 is one ray through each pixel centre, more are stratified jittered.", "4"),
            key("max_depth", "integer", "5", "0 to 64", "Mirror and refraction bounces after the primary hit.", "5"),
            key("seed", "integer", "0", ">= 0", "Seed of the sample jitter.", "7"),
            key("shadows", "boolean", "true", "", "Whether lights cast shadows.", "true"),
            key("renderer", "string", "\"raytrace\"", "`raytrace` or `priority`", "Ray tracing, or the paper's visible-priority sort of sub-pixel pieces (needs finite planes).", "\"raytrace\""),
            key("bump_shading", "string", "\"blinn\"", "`blinn` or `shadowed`", "Bumped normals as Blinn shades them, or with the shadowing term of Estevez et al. 2019 and invalid normals flipped, as Mitsuba 3 shades bump maps.", "\"blinn\""),
            key("background", VEC3, "[0.0, 0.0, 0.0]", RGB, "Colour of rays that hit nothing.", "[0.1, 0.1, 0.2]"),
            key("ambient", VEC3, "[1.0, 1.0, 1.0]", RGB, "Ambient light `Ia`.", "[1.0, 1.0, 1.0]"),
        ],
    },
    Table {
        path: "light",
        kind: None,
        doc: "A light (`[[light]]`, any number up to 1000); its keys depend on `type`.",
        keys: &[
            key("type", "string", "required", "`point` or `directional`", "The kind of light.", "\"point\""),
            key("color", VEC3, "[1.0, 1.0, 1.0]", RGB, "Colour, multiplied by `intensity`.", "[1.0, 0.9, 0.8]"),
            key("intensity", "float", "1.0", "finite, >= 0", "Brightness (point lights do not fall off with distance, as in the paper).", "1.0"),
        ],
    },
    Table {
        path: "light",
        kind: Some(("type", "point")),
        doc: "A point light.",
        keys: &[key("position", VEC3, "required", "world units, finite", "Where it is.", "[-5.0, 8.0, 6.0]")],
    },
    Table {
        path: "light",
        kind: Some(("type", "directional")),
        doc: "A light at infinity.",
        keys: &[key("direction", VEC3, "required", "non-zero", "The direction the light travels.", "[-1.0, -2.0, -1.0]")],
    },
    Table {
        path: "material.NAME",
        kind: None,
        doc: "A named material (`[material.NAME]`); objects refer to it by name. Objects that name none get white Phong defaults.",
        keys: &[
            key("color", VEC3, "[1.0, 1.0, 1.0]", RGB, "Surface colour `Od`.", "[0.8, 0.1, 0.1]"),
            key("ka", "float", "0.1", "finite, >= 0", "Ambient coefficient.", "0.1"),
            key("kd", "float", "0.7", "finite, >= 0", "Diffuse coefficient.", "0.7"),
            key("ks", "float", "0.3", "finite, >= 0", "Specular coefficient (white highlights).", "0.3"),
            key("shininess", "float", "40.0", "finite, >= 0", "Phong exponent `n`.", "40.0"),
            key("reflect", "float", "0.0", "0 to 1; reflect + transmit at most 1", "Weight of the mirror ray.", "0.2"),
            key("transmit", "float", "0.0", "0 to 1; reflect + transmit at most 1", "Weight of the refracted ray.", "0.5"),
            key("ior", "float", "1.5", "finite, > 0", "Index of refraction.", "1.5"),
            key("texture", "table", "none", "see `material.NAME.texture`", "A texture blended into the colour (not with `ramp`).", "{ type = \"checker\" }"),
            key("bump", "table", "none", "see `material.NAME.bump`", "A bump function perturbing the shading normal.", "{ type = \"sine\", k1 = 0.05, k2 = 8.0 }"),
            key("mapping", "table", "the shape's full range", "see `material.NAME.mapping`", "Where the texture square lands on each object (the paper's corner correspondence).", "{}"),
            key("ramp", "array of [height, r, g, b]", "none", "heights finite and increasing; colours as `color`", "Colour by world height (`y`) instead of `color`, interpolated between stops.", "[[0.0, 0.1, 0.3, 0.8], [1.0, 1.0, 1.0, 1.0]]"),
        ],
    },
    Table {
        path: "material.NAME.texture",
        kind: None,
        doc: "A texture over the paper's texture square `(x_i, y_i)` in [0, 1]^2; its keys depend on `type`. Textures cover bodies and Bezier patches (not caps or mesh faces).",
        keys: &[
            key("type", "string", "required", "`grid`, `checker` or `image`", "The kind of texture.", "\"grid\""),
            key("weight", "float", "1.0", "0 to 1", "How much of the texture replaces the material colour.", "1.0"),
            WRAP,
        ],
    },
    Table {
        path: "material.NAME.texture",
        kind: Some(("type", "grid")),
        doc: "The paper's red lines on white.",
        keys: &[
            key("cells", PAIR, "[8.0, 8.0]", "each > 0", "Cells across and down the square.", "[8.0, 5.0]"),
            key("line_width", "float", "0.1", "fraction of a cell, strictly between 0 and 1", "Width of the lines.", "0.16"),
            key("line_color", VEC3, "[0.8, 0.05, 0.05]", RGB, "Colour of the lines.", "[0.8, 0.05, 0.05]"),
            key("fill_color", VEC3, "[1.0, 1.0, 1.0]", RGB, "Colour between the lines.", "[1.0, 1.0, 1.0]"),
            PATTERN_FILTER,
        ],
    },
    Table {
        path: "material.NAME.texture",
        kind: Some(("type", "checker")),
        doc: "A checkerboard.",
        keys: &[
            key("cells", PAIR, "[8.0, 8.0]", "each > 0", "Squares across and down.", "[8.0, 8.0]"),
            key("colors", "array of 2 colours", "[[0.9, 0.9, 0.9], [0.1, 0.1, 0.1]]", RGB, "The two colours.", "[[0.9, 0.9, 0.9], [0.1, 0.1, 0.1]]"),
            PATTERN_FILTER,
        ],
    },
    Table {
        path: "material.NAME.texture",
        kind: Some(("type", "image")),
        doc: "An image (PNG or JPEG, sRGB-decoded to linear), top row at `y_i = 0`.",
        keys: &[
            key("path", "string", "required", "a file relative to the scene file, or `builtin:bricks.png`", "The image.", "\"builtin:bricks.png\""),
            key("filter", "string", "\"box\"", "`box`, `ewa`, `trilinear`, `bilinear` or `nearest`", "How the image is read: over the pixel's footprint from the image's MIP pyramid (the exact mean of the bilinear image over it, an elliptically weighted average, or trilinearly), or at one point, bilinearly or from the nearest texel.", "\"box\""),
        ],
    },
    Table {
        path: "material.NAME.bump",
        kind: None,
        doc: "A bump function `F` over the shape's natural parameters; Blinn's formula perturbs the shading normal by its gradient. Its keys depend on `type`.",
        keys: &[key("type", "string", "required", "`sine`, `image` or `fbm`", "The kind of bump.", "\"sine\"")],
    },
    Table {
        path: "material.NAME.bump",
        kind: Some(("type", "sine")),
        doc: "The paper's `F = K1 sin(K2 theta) sin(K2 phi)`.",
        keys: &[
            key("k1", "float", "required", "length units of the shape, finite", "Amplitude `K1`.", "0.06"),
            key("k2", "float", "required", "finite", "Frequency `K2`.", "16.0"),
            key("filter", "string", "\"fade\"", "`fade` or `none`", "Fade each sine by its mean over the pixel's footprint (to flat where the footprint holds a period), or take `F` at one point.", "\"fade\""),
        ],
    },
    Table {
        path: "material.NAME.bump",
        kind: Some(("type", "image")),
        doc: "A height table read from a greyscale image over the texture square.",
        keys: &[
            key("amplitude", "float", "required", "length units, finite", "Height of white over black.", "0.02"),
            key("path", "string", "required", "a file relative to the scene file, or `builtin:bricks-height.png`", "The height image.", "\"builtin:bricks-height.png\""),
            WRAP,
            TABLE_FILTER,
        ],
    },
    Table {
        path: "material.NAME.bump",
        kind: Some(("type", "fbm")),
        doc: "Seeded periodic fractal noise (2-D midpoint displacement) over the texture square.",
        keys: &[
            key("amplitude", "float", "required", "length units, finite", "Height scale.", "0.02"),
            WRAP,
            key("seed", "integer", "0", ">= 0", "Seed of the noise.", "3"),
            key("h", "float", "0.7", "strictly between 0 and 1", "Hurst exponent (smaller is rougher).", "0.7"),
            key("levels", "integer", "8", "1 to 12", "The table is `2^levels` a side.", "6"),
            TABLE_FILTER,
        ],
    },
    Table {
        path: "material.NAME.mapping",
        kind: None,
        doc: "Which natural-parameter values the texture square's edges land on; a key left out spans the shape's own range, with the texture's top row at the top of the shape. Each pair is two different finite numbers.",
        keys: &[
            key("theta_deg", PAIR, "the shape's azimuth range", "degrees; spheres, cylinders, cones", "`theta` at `x_i = 0` and `x_i = 1`.", "[-90.0, 90.0]"),
            key("phi_deg", PAIR, "[90.0, -90.0]", "degrees; spheres", "Latitude at `y_i = 0` and `y_i = 1`.", "[60.0, -60.0]"),
            key("h", PAIR, "[height, 0.0]", "length units; cylinders, cones", "Height along the axis at `y_i = 0` and `y_i = 1`.", "[2.0, 0.0]"),
            key("u", PAIR, "[0.0, 1.0]", "planes, Bezier surfaces, meshes, terrains", "Surface `u` at `x_i = 0` and `x_i = 1`.", "[0.0, 1.0]"),
            key("v", PAIR, "[1.0, 0.0]", "planes, Bezier surfaces, meshes, terrains", "Surface `v` at `y_i = 0` and `y_i = 1`.", "[1.0, 0.0]"),
        ],
    },
    Table {
        path: "object",
        kind: None,
        doc: "An object (`[[object]]`, any number up to 1000000); its keys depend on `shape`.",
        keys: &[
            key("shape", "string", "required", "`sphere`, `spheres`, `cylinder`, `cone`, `plane`, `bezier`, `mesh` or `terrain`", "The kind of shape.", "\"sphere\""),
            key("name", "string", "`object[i]`", "unique among objects that instances place", "Name in messages and reports, and by which `[[instance]]` tables place it.", "\"ball\""),
            key("template", "boolean", "false", "needs `name` and an `[[instance]]` placing it", "Whether the object is drawn only where instances place it (not where it stands itself).", "false"),
            key("material", "string", "white Phong defaults", "a `[material.NAME]` of this file", "The material.", "\"m\""),
            key("transform", "table", "identity", "see `object.transform`", "Placement after the shape's own.", "{ rotate_deg = [0.0, 30.0, 0.0] }"),
        ],
    },
    Table {
        path: "object.transform",
        kind: None,
        doc: TRANSFORM_DOC,
        keys: TRANSFORM_KEYS,
    },
    Table {
        path: "object",
        kind: Some(("shape", "sphere")),
        doc: "A sphere, poles on local +y.",
        keys: &[
            key("center", VEC3, "[0.0, 0.0, 0.0]", "finite", "Centre.", "[0.0, 1.0, 0.0]"),
            key("radius", "float", "required", "finite, > 0", "Radius.", "1.0"),
            THETA,
        ],
    },
    Table {
        path: "object",
        kind: Some(("shape", "spheres")),
        doc: "A set of spheres from a point file (at most 40 M points, about 47 bytes a sphere loaded): each exactly the `sphere` of its radius at its point, so the set renders as the same spheres given one object each would (unless `transform` moves the set). Textures and bumps map onto each sphere as onto a `sphere`; a file with colours colours each sphere instead of the material's `color` (12 bytes more a sphere; the material may then have no texture or ramp). The ray tracer only.",
        keys: &[
            key("path", "string", "required", "a point file relative to the scene file: binary or ASCII PLY (`vertex` with `x`, `y`, `z`, optionally `radius` and `red`, `green`, `blue`: integers are sRGB bytes, floats linear), CSV with a header naming `x`, `y`, `z` and optionally `radius` and `red`, `green`, `blue` (linear), or NumPy `.npy` (float32 or float64, shape (N, 3), (N, 4) with radii, (N, 6) with linear colours or (N, 7) with both, in that order)", "Centres, and radii and colours if the file has them.", "\"points.csv\""),
            key("radius", "float", "required unless the file has radii", "finite, > 0; not when the file has radii", "Radius of every sphere.", "0.1"),
        ],
    },
    Table {
        path: "object",
        kind: Some(("shape", "cylinder")),
        doc: "A cylinder from `base` to `base + axis`.",
        keys: &[
            BASE,
            AXIS,
            key("radius", "float", "required", "finite, > 0", "Radius.", "0.5"),
            CAPS,
            THETA,
        ],
    },
    Table {
        path: "object",
        kind: Some(("shape", "cone")),
        doc: "A cone or frustum from `base` (radius `radius_base`) to `base + axis` (`radius_top`).",
        keys: &[
            BASE,
            AXIS,
            key("radius_base", "float", "required", "finite, >= 0", "Radius at `base`.", "1.0"),
            key("radius_top", "float", "0.0", "finite, >= 0; not both radii 0", "Radius at `base + axis` (0: pointed).", "0.0"),
            CAPS,
            THETA,
        ],
    },
    Table {
        path: "object",
        kind: Some(("shape", "plane")),
        doc: "A plane, or a rectangle when `size` is given (the visible-priority renderer needs a size).",
        keys: &[
            key("point", VEC3, "[0.0, 0.0, 0.0]", "finite", "A point of the plane (the rectangle's centre).", "[0.0, 0.0, 0.0]"),
            key("normal", VEC3, "[0.0, 1.0, 0.0]", "non-zero", "Normal (shading is two-sided).", "[0.0, 1.0, 0.0]"),
            key("size", PAIR, "none (infinite)", "each finite, > 0", "Full extents of the rectangle along its local x and z.", "[10.0, 10.0]"),
        ],
    },
    Table {
        path: "object",
        kind: Some(("shape", "bezier")),
        doc: "A surface of bicubic Bezier patches, given inline or in a patch file (exactly one of the two).",
        keys: &[
            key("patches", "array of arrays of 16 points", "one of `patches` and `path`", "1 to 1000000 patches of 16 finite points (row `i` along `u`)", "Control points.", "[[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [2.0, 1.0, 1.0], [3.0, 0.0, 1.0], [0.0, 0.0, 2.0], [1.0, 1.0, 2.0], [2.0, 1.0, 2.0], [3.0, 0.0, 2.0], [0.0, 0.0, 3.0], [1.0, 0.0, 3.0], [2.0, 0.0, 3.0], [3.0, 0.0, 3.0]]]"),
            key("path", "string", "one of `patches` and `path`", "a teapot-format patch file relative to the scene file, or `builtin:wavy-sheet.patches`", "Patch file.", "\"builtin:wavy-sheet.patches\""),
        ],
    },
    Table {
        path: "object",
        kind: Some(("shape", "mesh")),
        doc: "A triangle mesh from a file (OBJ or PLY, by extension; at most 40 M triangles).",
        keys: &[key("path", "string", "required", "an .obj or .ply file relative to the scene file", "The mesh.", "\"mesh.obj\"")],
    },
    Table {
        path: "object",
        kind: Some(("shape", "terrain")),
        doc: "A fractal terrain by the paper's triangle midpoint subdivision over a square, heights along y; or, with `tiles`, a tile set written by `texfrac terrain --tile` (ray-traced tile by tile, read as rays reach them, so it may be larger than memory; shaded with face normals; the ray tracer only).",
        keys: &[
            key("center", VEC3, "[0.0, 0.0, 0.0]", "finite", "Centre of the square (heights add to its y).", "[0.0, 0.0, 0.0]"),
            key("size", PAIR, "[1.0, 1.0]", "each finite, > 0", "Extents along x and z.", "[4.0, 4.0]"),
            key("h", "float", "required", "strictly between 0 and 1", "Hurst exponent (smaller is rougher); not with `tiles`, as none of these keys but `level`.", "0.8"),
            key("levels", "integer", "required", "1 to 10 (2 x 4^levels triangles)", "Subdivision levels (not with `tiles`).", "5"),
            key("seed", "integer", "0", ">= 0", "Seed; each edge's random number is keyed by it.", "1"),
            key("sigma", "float", "0.25", "finite, > 0", "Spread of the first displacement.", "0.25"),
            key("schedule", "string", "\"paper\"", "`paper` or `exact`", "Variance schedule of the displacements.", "\"paper\""),
            key("sea_level", "float", "none", "finite", "Height below which the terrain is flooded flat.", "0.0"),
            key("tiles", "string", "none", "a tile-set folder (with its tiles.json) relative to the scene file; alone but for `level` and the object's own keys", "A tile set to render instead of generating a terrain: vertex (x, z) of level L at (x, height, z) * root_size / 2^L, placed by the object's transform.", "\"island\""),
            key("level", "integer", "the finest", "a level of the tile set", "Which level of detail of `tiles` to render.", "5"),
        ],
    },
    Table {
        path: "instance",
        kind: None,
        doc: "An instance (`[[instance]]`; objects and instances together up to 1000000): a named object drawn once more under a further transform, wearing its material, its shape shared rather than copied (a mesh's triangles and BVH are held once however many instances place it). Textures, bumps and height ramps move with the instance.",
        keys: &[
            key("object", "string", "required", "the `name` of one `[[object]]` of this file", "The object placed.", "\"ball\""),
            key("name", "string", "`instance[i]`", "", "Name in messages and reports.", "\"ball, again\""),
            key("transform", "table", "identity", "see `instance.transform`", "Placement after the object's own (its `transform` included).", "{ translate = [2.0, 0.0, 0.0] }"),
        ],
    },
    Table {
        path: "instance.transform",
        kind: None,
        doc: TRANSFORM_DOC,
        keys: TRANSFORM_KEYS,
    },
    Table {
        path: "verify",
        kind: None,
        doc: "Limits of this scene's cross-validation against POV-Ray and Mitsuba (`texfrac verify SCENE`), each replacing the default for scenes and each with the reason this scene needs it: `{ limit = L, reason = \"...\" }`.",
        keys: &[
            key("povray_psnr_db", LIMIT, "33.0", "dB, finite, >= 0", "Least PSNR against POV-Ray away from silhouettes.", "{ limit = 30.0, reason = \"a bump table: POV-Ray differentiates the interpolated heights\" }"),
            key("povray_over", LIMIT, "0.03", "fraction, finite, >= 0", "Largest fraction of pixels more than 8 codes from POV-Ray's, away from silhouettes.", "{ limit = 0.05, reason = \"a rough surface at grazing light\" }"),
            key("povray_flip", LIMIT, "0.025", "finite, >= 0", "Largest mean FLIP against POV-Ray.", "{ limit = 0.03, reason = \"fine texture detail\" }"),
            key("mitsuba_depth_p99", LIMIT, "2e-4", "relative, finite, >= 0", "Largest 99th percentile of the relative depth error against Mitsuba.", "{ limit = 1e-5, reason = \"spheres and meshes only: no tessellation\" }"),
            key("mitsuba_normal_p99_deg", LIMIT, "0.2", "degrees, finite, >= 0", "Largest 99th percentile of the angle between Mitsuba's shading normal and ours.", "{ limit = 0.05, reason = \"spheres only\" }"),
            key("mitsuba_diffuse_over", LIMIT, "0.01", "fraction, finite, >= 0", "Largest fraction of pixels more than 3% of the peak from Mitsuba's diffuse render.", "{ limit = 0.08, reason = \"bump tables: Mitsuba differentiates the interpolated heights\" }"),
        ],
    },
];

/// The kind tables of `path`, and its common table.
fn kinds_of(path: &str) -> impl Iterator<Item = &'static Table> + '_ {
    TABLES
        .iter()
        .filter(move |t| t.path == path && t.kind.is_some())
}

/// The keys a table of `path` of kind `kind` accepts: its common keys and the kind's.
pub(crate) fn keys_of(path: &str, kind: &str) -> Option<Vec<&'static str>> {
    let common = TABLES.iter().find(|t| t.path == path && t.kind.is_none())?;
    let own = kinds_of(path).find(|t| t.kind.is_some_and(|(_, k)| k == kind))?;
    Some(common.keys.iter().chain(own.keys).map(|k| k.name).collect())
}

fn get<'t, 'i>(t: &'t DeTable<'i>, key: &str) -> Option<&'t DeValue<'i>> {
    t.iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
        .map(|(_, v)| v.get_ref())
}

/// A key of a tagged table that its kind does not take: the key's byte offset, its field
/// path, and the reason.
pub(super) struct WrongKind {
    pub offset: usize,
    pub path: String,
    pub reason: String,
}

/// Checks every tagged table (objects by `shape`, lights, textures and bumps by `type`)
/// for keys its kind does not take. Tables whose tag is missing or unknown are left to
/// the validator, which names the tag's problem.
pub(super) fn check_kinds(root: &DeTable<'_>) -> Result<(), WrongKind> {
    let array = |name: &str| match get(root, name) {
        Some(DeValue::Array(a)) => &a[..],
        _ => &[],
    };
    for (i, o) in array("object").iter().enumerate() {
        check_table(o, "object", "shape", &format!("object[{i}]"))?;
    }
    for (i, l) in array("light").iter().enumerate() {
        check_table(l, "light", "type", &format!("light[{i}]"))?;
    }
    if let Some(DeValue::Table(materials)) = get(root, "material") {
        for (name, m) in materials.iter() {
            let DeValue::Table(m) = m.get_ref() else {
                continue;
            };
            for sub in ["texture", "bump"] {
                if let Some((_, t)) = m.iter().find(|(k, _)| k.get_ref().as_ref() == sub) {
                    let path = format!("material.{}.{sub}", name.get_ref());
                    check_table(t, &format!("material.NAME.{sub}"), "type", &path)?;
                }
            }
        }
    }
    Ok(())
}

fn check_table(
    value: &Spanned<DeValue<'_>>,
    schema_path: &str,
    tag: &str,
    path: &str,
) -> Result<(), WrongKind> {
    let DeValue::Table(t) = value.get_ref() else {
        return Ok(());
    };
    let kind = t.iter().find(|(k, _)| k.get_ref().as_ref() == tag);
    let Some(DeValue::String(kind)) = kind.map(|(_, v)| v.get_ref()) else {
        return Ok(());
    };
    let Some(allowed) = keys_of(schema_path, kind) else {
        return Ok(());
    };
    for (k, _) in t.iter() {
        let name = k.get_ref().as_ref();
        if !allowed.contains(&name) {
            let what = schema_path.rsplit('.').next().unwrap_or(schema_path);
            return Err(WrongKind {
                offset: k.span().start,
                path: format!("{path}.{name}"),
                reason: format!(
                    "is not a key of a {kind} {what} (its keys: {})",
                    allowed.join(", ")
                ),
            });
        }
    }
    Ok(())
}

/// The format's reference in Markdown: `docs/scene-format.md` (a test keeps the file
/// equal to this).
pub fn markdown() -> String {
    let mut s = String::from(
        "# The scene file format\n\n\
         Generated from the scene crate's schema (`crates/scene/src/file/schema.rs`) by \
         `cargo test -p texfrac-scene --test it scene_format` with `TEXFRAC_BLESS=1`; the \
         test fails when this file and the validator part. Every error names the file, \
         line, column, field and reason; unknown keys and keys of another kind are errors.\n\n\
         Units: world lengths are the scene's own; angles in keys ending `_deg` are \
         degrees; colours are linear RGB. Coordinates and lengths are at most 1e50 in \
         magnitude and positive lengths at least 1e-50: the intersection tests multiply \
         squared lengths, which past that overflow or underflow f64. `texfrac scene NAME` \
         prints a built-in figure's file, the best starting point.\n",
    );
    for t in TABLES {
        let title = match t.kind {
            Some((tag, kind)) => format!("`{}` with `{tag} = \"{kind}\"`", t.path),
            None => format!("`[{}]`", t.path),
        };
        let _ = write!(
            s,
            "\n## {title}\n\n{}\n\n| key | type | default | unit and range | meaning |\n| --- | --- | --- | --- | --- |\n",
            t.doc
        );
        for k in t.keys {
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} | {} |",
                k.name, k.ty, k.default, k.rule, k.doc
            );
        }
        let example: Vec<String> = t
            .keys
            .iter()
            .filter(|k| k.ty != "table" && k.name != "patches")
            .map(|k| format!("{} = {}", k.name, k.example))
            .collect();
        let header = match t.kind {
            Some((tag, kind)) => format!("{tag} = \"{kind}\"\n"),
            None => String::new(),
        };
        let _ = write!(s, "\n```toml\n{header}{}\n```\n", example.join("\n"));
    }
    s
}
