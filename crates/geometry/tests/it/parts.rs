//! `Shape::parts` lists exactly the parts that `Shape::surface` evaluates: every listed
//! part evaluates, and the parts next to the list (a missing cap, the face or patch after
//! the last) do not.

use glam::{DVec2, DVec3};
use texfrac_geometry::{
    BezierSurface, Caps, Cone, Cylinder, Part, Parts, Plane, Shape, Sphere, ThetaRange, Transform,
    Transformed, TriangleMesh,
};

fn evaluates(shape: &dyn Shape, part: Part) -> bool {
    let uv = if part.is_triangle() { 0.25 } else { 0.5 };
    shape.surface(part, DVec2::splat(uv)).is_some()
}

fn check(name: &str, shape: &dyn Shape, want: Parts) {
    let parts = shape.parts();
    assert_eq!(parts, want, "{name}");
    for part in parts.iter() {
        assert!(
            evaluates(shape, part),
            "{name}: listed {part:?} does not evaluate"
        );
    }
    for (listed, part) in [
        (parts.body, Part::Body),
        (parts.bottom_cap, Part::BottomCap),
        (parts.top_cap, Part::TopCap),
    ] {
        assert_eq!(evaluates(shape, part), listed, "{name}: {part:?}");
    }
    assert!(
        !evaluates(shape, Part::Face(parts.faces)),
        "{name}: face past the end"
    );
    assert!(
        !evaluates(shape, Part::Patch(parts.patches)),
        "{name}: patch past the end"
    );
    assert_eq!(parts.count(), parts.iter().count() as u64, "{name}: count");
}

fn caps(bottom: bool, top: bool) -> Parts {
    Parts {
        bottom_cap: bottom,
        top_cap: top,
        ..Parts::BODY
    }
}

#[test]
fn parts_are_what_surface_evaluates() {
    let half = ThetaRange::new(0.0, 3.0).unwrap();
    check(
        "sphere",
        &Sphere::new(1.0).unwrap().with_theta(half),
        Parts::BODY,
    );
    check("plane", &Plane::rectangle(1.0, 2.0).unwrap(), Parts::BODY);
    for (c, want) in [
        (Caps::Both, caps(true, true)),
        (Caps::None, caps(false, false)),
        (Caps::Bottom, caps(true, false)),
        (Caps::Top, caps(false, true)),
    ] {
        let cyl = Cylinder::new(0.5, 2.0).unwrap().with_caps(c);
        check("cylinder", &cyl, want);
    }
    // A pointed cone has no top cap to show, whatever `caps` says.
    let cone = Cone::new(1.0, 0.0, 1.0).unwrap().with_caps(Caps::Both);
    check("pointed cone", &cone, caps(true, false));
    let placed = Transformed::new(cone, Transform::translate(DVec3::X).unwrap());
    check("placed cone", &placed, caps(true, false));

    let mesh = TriangleMesh::new(
        vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
        vec![[0, 1, 2], [0, 2, 3], [0, 3, 1]],
        None,
    )
    .unwrap();
    let three_faces = Parts {
        faces: 3,
        ..Parts::default()
    };
    check("mesh", &mesh, three_faces);

    let net = |dz: f64| -> [[DVec3; 4]; 4] {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| DVec3::new(i as f64, j as f64, dz + (i * j) as f64 * 0.1))
        })
    };
    let surface = BezierSurface::new(&[net(0.0), net(1.0)]).unwrap();
    let two_patches = Parts {
        patches: 2,
        ..Parts::default()
    };
    check("bezier surface", &surface, two_patches);
}
