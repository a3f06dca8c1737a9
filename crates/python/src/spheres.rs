//! Sets of spheres from numpy arrays: `texfrac.spheres`, the objects `texfrac.render` adds
//! to a scene.

use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt};
use texfrac_geometry::SphereSet;

use crate::args::{self, Arg};
use crate::{detached, errors};

/// Adds the class and function of this module to `m`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Spheres>()?;
    m.add_function(wrap_pyfunction!(spheres, m)?)?;
    Ok(())
}

/// A set of spheres built from arrays (`texfrac.spheres`), to add to a scene with
/// `texfrac.render(scene, objects=[...])`: each sphere exactly a scene's `sphere` of its
/// radius at its centre, as a `shape = "spheres"` table's are.
#[pyclass(frozen, module = "texfrac._native")]
pub struct Spheres {
    pub(crate) set: Arc<SphereSet>,
    /// Each sphere's colour, in the set's order.
    pub(crate) colors: Option<Arc<Vec<[f32; 3]>>>,
    pub(crate) name: String,
    pub(crate) material: Option<String>,
}

#[pymethods]
impl Spheres {
    /// How many spheres there are.
    fn __len__(&self) -> usize {
        self.set.len()
    }

    /// The object's name in the scene.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The material it wears (None: the default, white Phong).
    #[getter]
    fn material(&self) -> Option<&str> {
        self.material.as_deref()
    }

    /// Bytes the set holds: its spheres and its BVH (about 47 a sphere), and its
    /// colours (12 a sphere) when it has them.
    #[getter]
    fn nbytes(&self) -> usize {
        self.set.bytes() + self.colors.as_ref().map_or(0, |c| 12 * c.len())
    }

    fn __repr__(&self) -> String {
        format!(
            "<texfrac.Spheres {:?}: {} spheres>",
            self.name,
            self.set.len()
        )
    }
}

/// A set of spheres: centres an (N, 3) array of x, y, z, radii one number or an (N,)
/// array of positive numbers, colors None or an (N, 3) array of linear RGB (each sphere
/// wears its own instead of the material's color); material names a [material.NAME] of
/// the scene it will be rendered in (None: the default material), name the object (in
/// errors and reports). The set's BVH is built here, once, with the GIL released; pass
/// the result to texfrac.render(scene, objects=[...]).
#[pyfunction]
#[pyo3(signature = (centres, radii, *, colors=None, material=None, name=None))]
fn spheres(
    py: Python<'_>,
    centres: Arg<'_, '_>,
    radii: Arg<'_, '_>,
    colors: Option<Arg<'_, '_>>,
    material: Option<Arg<'_, '_>>,
    name: Option<Arg<'_, '_>>,
) -> PyResult<Spheres> {
    let centres = args::rows::<3>(centres, "centres")?;
    let radii = radii_for(radii, centres.len())?;
    let colors = colors.map(|c| colors_for(c, centres.len())).transpose()?;
    let material = args::optional_text(material, "material")?;
    let name = args::optional_text(name, "name")?.unwrap_or_else(|| "spheres".to_owned());
    if centres.is_empty() {
        return Err(errors::parameter(
            "centres",
            "must hold at least one centre, got none",
        ));
    }
    let spheres: Vec<[f64; 4]> = (centres.iter().zip(&radii))
        .map(|(c, &r)| [c[0], c[1], c[2], r])
        .collect();
    // The limits of a scene file's spheres, named by the argument at fault.
    for (k, s) in spheres.iter().enumerate() {
        if let Some(why) = texfrac_scene::sphere_problem(s) {
            let field = if why.starts_with("centre") {
                "centres"
            } else {
                "radii"
            };
            return Err(errors::parameter(field, &format!("{why}, at index {k}")));
        }
    }
    let (set, order) = detached::run(py, None, move |_| SphereSet::new(&spheres), |_| Ok(()))?
        .map_err(|e| errors::parameter("centres", &e.to_string()))?;
    let colors = colors.map(|c| Arc::new(order.iter().map(|&i| c[i as usize]).collect()));
    Ok(Spheres {
        set: Arc::new(set),
        colors,
        name,
        material,
    })
}

/// Argument `colors`: an (N, 3) array of linear RGB, one a centre, each component finite
/// and at least 0 (as a scene's colours).
fn colors_for(colors: Arg<'_, '_>, n: usize) -> PyResult<Vec<[f32; 3]>> {
    let rows = args::rows::<3>(colors, "colors")?;
    if rows.len() != n {
        return Err(errors::parameter(
            "colors",
            &format!("must hold one colour a centre ({n}), got {}", rows.len()),
        ));
    }
    let rows: Vec<[f32; 3]> = rows.iter().map(|c| c.map(|v| v as f32)).collect();
    for (k, c) in rows.iter().enumerate() {
        if let Some(why) = texfrac_scene::color_problem(c) {
            return Err(errors::parameter("colors", &format!("{why}, at index {k}")));
        }
    }
    Ok(rows)
}

/// Argument `radii`: one positive number for all `n` spheres, or `n` of them.
fn radii_for(radii: Arg<'_, '_>, n: usize) -> PyResult<Vec<f64>> {
    let scalar = radii.is_instance_of::<PyFloat>()
        || (radii.is_instance_of::<PyInt>() && !radii.is_instance_of::<PyBool>());
    let given = if scalar {
        vec![args::number(radii, "radii")?; n]
    } else {
        args::samples(radii, "radii")?
    };
    if given.len() != n {
        return Err(errors::parameter(
            "radii",
            &format!(
                "must be one number or one a centre ({n}), got {}",
                given.len()
            ),
        ));
    }
    match given.iter().position(|&r| r <= 0.0) {
        Some(i) => Err(errors::parameter(
            "radii",
            &format!("must be positive, got {} at index {i}", given[i]),
        )),
        None => Ok(given),
    }
}
