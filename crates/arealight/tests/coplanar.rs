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
    Occluder, PolygonLight, Region, ShadingPoint, Visibility,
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
        // Two or three partial lights: booleans for several lights at once.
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

#[test]
fn a_group_of_lights_with_holes_matches_each_light_alone_to_rounding() {
    // Found by a randomised comparison: three stripes with holes, in a
    // tilted plane, and three triangles near the point. Taking the
    // shadows' union once for the group, for each light to subtract, put
    // a corner of light 2's visible part a grid cell (4e-8) off and its D
    // 1.5e-6 off; each light subtracting the f64 edges matches to 1e-12.
    let lights: Vec<Region> = vec![
        Region::new(vec![
            vec![
                DVec3::new(
                    -0.4530720136035445,
                    2.9493364309705927,
                    -0.21788078254190338,
                ),
                DVec3::new(
                    -0.4530720136035445,
                    2.8692648267613268,
                    -0.40440914886820645,
                ),
                DVec3::new(-1.3013998278745433, 2.814062332019018, -0.3807122045512338),
                DVec3::new(-1.0469014835932438, 2.8706588825463433, -0.2945571046831741),
                DVec3::new(-1.3013998278745433, 2.894133936228284, -0.19418383822493077),
            ],
            vec![
                DVec3::new(-0.5803211857441943, 2.917034575496467, -0.27028475079224845),
                DVec3::new(-0.7924031393119441, 2.887219630969036, -0.3016661879782659),
                DVec3::new(-0.5803211857441943, 2.8850059338127605, -0.3448960973227696),
            ],
        ])
        .unwrap(),
        Region::new(vec![
            vec![
                DVec3::new(
                    -0.4530720136035445,
                    2.8685076486083743,
                    -0.40617301016813817,
                ),
                DVec3::new(-0.4530720136035445, 2.7884360443991083, -0.5927013764944412),
                DVec3::new(-1.3013998278745433, 2.7332335496567994, -0.5690044321774687),
                DVec3::new(-1.0469014835932438, 2.789830100184125, -0.48284933230940885),
                DVec3::new(-1.3013998278745433, 2.8133051538660654, -0.3824760658511655),
            ],
            vec![
                DVec3::new(
                    -0.5803211857441943,
                    2.8362057931342486,
                    -0.45857697841848316,
                ),
                DVec3::new(
                    -0.7924031393119441,
                    2.8063908486068176,
                    -0.48995841560450065,
                ),
                DVec3::new(-0.5803211857441943, 2.804177151450542, -0.5331883249490044),
            ],
        ])
        .unwrap(),
        Region::new(vec![
            vec![
                DVec3::new(-0.4530720136035445, 2.787678866246156, -0.5944652377943729),
                DVec3::new(-0.4530720136035445, 2.70760726203689, -0.780993604120676),
                DVec3::new(-1.3013998278745433, 2.652404767294581, -0.7572966598037034),
                DVec3::new(-1.3013998278745433, 2.732476371503847, -0.5707682934774003),
            ],
            vec![
                DVec3::new(-0.638664508043178, 2.75808434271981, -0.6300886009276845),
                DVec3::new(-1.0870460235411479, 2.7289072040766604, -0.6175636410869585),
                DVec3::new(-1.0870460235411479, 2.6846891152872896, -0.7205705427895512),
                DVec3::new(-0.638664508043178, 2.7138662539304392, -0.7330955026302772),
            ],
        ])
        .unwrap(),
    ];
    let point = ShadingPoint::new(
        DVec3::new(-1.3200057811347001, 3.872665925867157, -0.41446184805111347),
        DVec3::new(-0.10605450338221976, -0.5679968470496216, 0.816169114861644),
        DVec3::new(
            0.36113492831215654,
            -0.9324742378079166,
            -0.00856500890359853,
        ),
    )
    .unwrap();
    let occluders: Vec<Occluder> = vec![
        Occluder::triangle([
            DVec3::new(-0.9995575153317376, 3.527366122616968, -0.46222363151344303),
            DVec3::new(-1.169356133490911, 3.7129250185248006, -0.7057092785588199),
            DVec3::new(-1.150568835926566, 3.5285193580911405, -0.4627186844443547),
        ]),
        Occluder::triangle([
            DVec3::new(-1.3327097023110102, 2.662508871926499, -0.4830983049819351),
            DVec3::new(-1.5089704071334242, 2.9537871314215596, -0.7770637807964662),
            DVec3::new(-1.0611611952808664, 3.4766954763162516, -0.5274403681629204),
        ]),
        Occluder::triangle([
            DVec3::new(-1.3327097023110102, 2.662508871926499, -0.4830983049819351),
            DVec3::new(-1.0611611952808664, 3.4766954763162516, -0.5274403681629204),
            DVec3::new(-0.8849004904584524, 3.185417216821191, -0.23347489234838928),
        ]),
    ];
    let regions: Vec<&Region> = lights.iter().collect();
    let kernel = Kernel::new(10.0, Method::Exact).unwrap();
    let group = visible_regions_coplanar(&regions, &point, &occluders).unwrap();
    for (i, light) in regions.iter().enumerate() {
        let alone = visible_region(*light, &point, &occluders).unwrap();
        assert!(alone.is_partial(), "light {i}");
        let a = kernel.shade_visibility(*light, &point, &alone);
        let b = kernel.shade_visibility(*light, &point, &group.visibilities[i]);
        for (what, x, y) in [("D", a.diffuse, b.diffuse), ("S", a.specular, b.specular)] {
            assert!(
                (x - y).abs() <= 1e-10 * x.abs(),
                "light {i}, {what}: alone {x}, in the group {y}"
            );
        }
    }
}
