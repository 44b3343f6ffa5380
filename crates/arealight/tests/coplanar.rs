//! Coplanar lights sharing one shadow computation, and the shared query
//! volume of a tile of points, against the per-light, per-point steps.
//!
//! Tanaka & Takahashi 1997 integrate D and S over the uncovered part of
//! each light; here three side-by-side lights in one plane (Fig. 9's flag)
//! must see the same visible parts whether they are computed one by one
//! ([`visible_region`]) or together ([`visible_regions_coplanar`]).

use arealight::{
    coplanar_groups, shadow_pyramid, shadow_pyramid_coplanar, shared_shadow_volume, visible_region,
    visible_regions_coplanar, weld_triangles, CoplanarPyramid, DVec3, Error, Kernel, Method,
    PolygonLight, Region, ShadingPoint, Visibility,
};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Three 0.4 × 1 stripes side by side in the plane z = 2, facing down.
fn flag() -> Vec<PolygonLight> {
    (0..3)
        .map(|i| {
            let x0 = -0.6 + 0.4 * i as f64;
            PolygonLight::new(vec![
                DVec3::new(x0, -0.5, 2.0),
                DVec3::new(x0, 0.5, 2.0),
                DVec3::new(x0 + 0.4, 0.5, 2.0),
                DVec3::new(x0 + 0.4, -0.5, 2.0),
            ])
            .unwrap()
        })
        .collect()
}

/// A welded, wavy grid of triangles between the points and the light.
fn wavy_sheet(rng: &mut Pcg64Mcg) -> Vec<[DVec3; 3]> {
    let (cx, cy) = (rng.gen_range(-0.4..0.4), rng.gen_range(-0.4..0.4));
    let at = |i: usize, j: usize| {
        let (x, y) = (cx + 0.06 * i as f64, cy + 0.05 * j as f64);
        DVec3::new(x, y, 1.0 + 0.1 * (7.0 * x).sin() * (5.0 * y).cos())
    };
    let mut triangles = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    triangles
}

#[test]
fn coplanar_group_matches_each_light_alone() {
    let lights = flag();
    let regions: Vec<&Region> = lights.iter().map(|l| l.region()).collect();
    assert_eq!(coplanar_groups(&regions), vec![vec![0, 1, 2]]);
    let kernel = Kernel::new(30.0, Method::Exact).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(3);
    let (mut partial, mut unoccluded, mut compared, mut several) = (0, 0, 0, 0);
    for _ in 0..60 {
        let occluders = weld_triangles(&wavy_sheet(&mut rng)).unwrap();
        let p = DVec3::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5), 0.0);
        let normal = DVec3::new(rng.gen_range(-0.6..0.6), 0.0, 1.0);
        let point = ShadingPoint::new(p, normal, DVec3::new(0.3, 0.2, 1.0)).unwrap();
        let group = visible_regions_coplanar(&regions, &point, &occluders).unwrap();
        assert_eq!(group.visibilities.len(), 3);
        // Two or three partial lights: the group's union is taken once.
        several += usize::from(group.visibilities.iter().filter(|v| v.is_partial()).count() >= 2);
        for (light, together) in lights.iter().zip(&group.visibilities) {
            let alone = visible_region(light, &point, &occluders).unwrap();
            let (a, b) = (
                kernel.shade_visibility(light, &point, &alone),
                kernel.shade_visibility(light, &point, together),
            );
            // The group's boolean snaps to a grid three times coarser
            // (~1e-8 of the flag), but vertices are put back in f64.
            for (what, x, y) in [("D", a.diffuse, b.diffuse), ("S", a.specular, b.specular)] {
                assert!(
                    (x - y).abs() <= 1e-10 * (1.0 + x.abs()),
                    "{what}: alone {x}, in the group {y}, P = {p:?}"
                );
            }
            partial += usize::from(alone.is_partial());
            unoccluded += usize::from(alone == Visibility::Unoccluded);
            compared += 1;
        }
    }
    // Both kinds of cases occur, and points with several partial lights:
    // the comparison means something.
    assert!(
        partial >= 20 && unoccluded >= 10 && several >= 10,
        "{partial} partial, {unoccluded} unoccluded of {compared}; {several} points with several partial"
    );
}

#[test]
fn pyramid_built_once_gives_the_planes_and_visible_parts_of_the_separate_steps() {
    let lights = flag();
    let regions: Vec<&Region> = lights.iter().map(|l| l.region()).collect();
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    let mut partial = 0;
    for _ in 0..30 {
        let occluders = weld_triangles(&wavy_sheet(&mut rng)).unwrap();
        let p = DVec3::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5), 0.0);
        let normal = DVec3::new(rng.gen_range(-0.6..0.6), 0.0, 1.0);
        let point = ShadingPoint::new(p, normal, DVec3::new(0.3, 0.2, 1.0)).unwrap();
        let pyramid = CoplanarPyramid::new(&regions, &point).unwrap();
        assert_eq!(pyramid.planes(), shadow_pyramid_coplanar(&regions, &point));
        let once = pyramid.visible(&occluders).unwrap();
        let separate = visible_regions_coplanar(&regions, &point, &occluders).unwrap();
        assert_eq!(once, separate, "P = {p:?}");
        partial += once.visibilities.iter().filter(|v| v.is_partial()).count();
    }
    assert!(partial >= 10, "only {partial} partial visibilities");
    // Above the light's plane nothing is seen: no planes, all unoccluded.
    let above = ShadingPoint::new(DVec3::new(0.0, 0.0, 3.0), DVec3::Z, DVec3::Z).unwrap();
    let pyramid = CoplanarPyramid::new(&regions, &above).unwrap();
    assert!(pyramid.planes().is_empty());
    let report = pyramid.visible(&[]).unwrap();
    assert_eq!(report.visibilities, vec![Visibility::Unoccluded; 3]);
}

#[test]
fn lights_in_other_planes_or_facing_away_form_their_own_groups() {
    let lights = flag();
    let lifted = PolygonLight::new(
        lights[0]
            .region()
            .contours()
            .next()
            .unwrap()
            .iter()
            .map(|&v| v + DVec3::new(0.0, 0.0, 1e-6))
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let reversed = PolygonLight::new(
        lights[1]
            .region()
            .contours()
            .next()
            .unwrap()
            .iter()
            .rev()
            .copied()
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let regions = [
        lights[0].region(),
        lifted.region(),
        lights[2].region(),
        reversed.region(),
    ];
    assert_eq!(
        coplanar_groups(&regions),
        vec![vec![0, 2], vec![1], vec![3]]
    );
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    let error = visible_regions_coplanar(&regions[..2], &point, &[]).unwrap_err();
    assert!(
        matches!(&error, Error::InvalidParameter { reason, .. } if reason.contains("light 1")),
        "{error}"
    );
    let error = CoplanarPyramid::new(&regions[..2], &point).err().unwrap();
    assert!(
        matches!(&error, Error::InvalidParameter { reason, .. } if reason.contains("light 1")),
        "{error}"
    );
}

#[test]
fn shared_volume_contains_every_points_pyramid() {
    let lights = flag();
    let regions: Vec<&Region> = lights.iter().map(|l| l.region()).collect();
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    for case in 0..20 {
        // A cluster of points, as a tile sees them, some across a depth step.
        let centre = DVec3::new(
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-1.0..1.5),
        );
        let points: Vec<DVec3> = (0..64)
            .map(|k| {
                let step = if k % 5 == 0 { 0.4 } else { 0.0 };
                centre
                    + DVec3::new(
                        rng.gen_range(-0.05..0.05),
                        rng.gen_range(-0.05..0.05),
                        rng.gen_range(-0.05..0.05) - step,
                    )
            })
            .collect();
        let volume = shared_shadow_volume(&regions, &points).unwrap();
        for &p in &points {
            let point = ShadingPoint::new(p, DVec3::new(0.2, -0.1, 1.0), DVec3::Z).unwrap();
            for light in &lights {
                if shadow_pyramid(light, &point).is_empty() {
                    continue;
                }
                // Points of the pyramid: between P and random light points.
                for _ in 0..50 {
                    let contour = light.region().contours().next().unwrap();
                    let (u, v) = (rng.gen::<f64>(), rng.gen::<f64>());
                    let target =
                        contour[0] + u * (contour[1] - contour[0]) + v * (contour[3] - contour[0]);
                    let x = p + rng.gen::<f64>() * (target - p);
                    for plane in &volume {
                        assert!(
                            plane.distance(x) >= -1e-12,
                            "case {case}: {x:?} is {:e} outside",
                            plane.distance(x)
                        );
                    }
                }
            }
        }
    }
    // No point in front of the lights: nothing to query.
    assert!(shared_shadow_volume(&regions, &[DVec3::new(0.0, 0.0, 3.0)]).is_none());
}
