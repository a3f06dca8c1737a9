//! The paper's figures as built-in scenes.
//!
//! Each figure is a TOML scene file compiled into the library, so `texfrac scene NAME`
//! prints exactly what `texfrac figures` renders and users can start from it.

use crate::{Scene, SceneError, parse_scene};

/// A built-in figure scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Figure {
    /// Name, also the output file's stem (`quadrics` -> `quadrics.png`).
    pub name: &'static str,
    /// What the figure shows.
    pub caption: &'static str,
    /// The scene file.
    pub toml: &'static str,
}

/// Every built-in figure, in the paper's order.
pub const FIGURES: &[Figure] = &[
    Figure {
        name: "quadrics",
        caption: "Phong-shaded sphere, cylinder and cone with shadows on a ground plane (section 2)",
        toml: include_str!("../figures/quadrics.toml"),
    },
    Figure {
        name: "texture-cylinder",
        caption: "a red-and-white grid mapped onto half a cylinder by the paper's linear map (3.1)",
        toml: include_str!("../figures/texture-cylinder.toml"),
    },
    Figure {
        name: "bump-sphere",
        caption: "Blinn bump mapping with F = K1 sin(K2 theta) sin(K2 phi) on a sphere (3.2)",
        toml: include_str!("../figures/bump-sphere.toml"),
    },
    Figure {
        name: "bezier",
        caption: "a Bezier surface of 6 patches shown by the paper's visible-priority method (2)",
        toml: include_str!("../figures/bezier.toml"),
    },
    Figure {
        name: "terrain",
        caption: "fractal terrain by triangle midpoint subdivision, coloured by height with a sea level, by visible priority (4.3)",
        toml: include_str!("../figures/terrain.toml"),
    },
    Figure {
        name: "terrain-raytrace",
        caption: "the same fractal terrain ray traced, with shadows (4.3)",
        toml: include_str!("../figures/terrain-raytrace.toml"),
    },
    Figure {
        name: "textured",
        caption: "image texture and height-map bump on a cone, fractal-noise bump on a sphere",
        toml: include_str!("../figures/textured.toml"),
    },
    Figure {
        name: "minification",
        caption: "a grid, a checker and an image on a floor seen from 1x to 64x minification: the texture filters",
        toml: include_str!("../figures/minification.toml"),
    },
];

/// The figure called `name`.
pub fn figure(name: &str) -> Option<&'static Figure> {
    FIGURES.iter().find(|f| f.name == name)
}

impl Figure {
    /// Parses the figure's scene.
    pub fn scene(&self) -> Result<Scene, SceneError> {
        parse_scene(self.toml, &format!("<builtin {}>", self.name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_figure_parses() {
        for f in FIGURES {
            let s = f.scene().unwrap_or_else(|e| panic!("{e}"));
            assert!(!s.objects.is_empty() && !s.lights.is_empty(), "{}", f.name);
        }
        assert!(figure("quadrics").is_some() && figure("nope").is_none());
    }
}
