//! Turning rods and walls into plain-data viewer items.

use crate::math::DVec3;
use crate::preset::ColorBy;
use crate::rod::{Contact, RodWorld};
use crate::viz::frame::{f32x3, heat};
use crate::viz::{Fill, Item, Rgba};
use crate::walls::WallOutline;

/// Colour of the channel walls (translucent blue-grey).
const WALL: Rgba = [150, 170, 200, 60];
/// Colour of wireframe walls.
const WALL_LINE: Rgba = [140, 160, 190, 255];

/// Static items for a wall outline: a translucent surface of revolution
/// for a tube, translucent boxes for a channel.
pub fn walls(outline: &WallOutline) -> Vec<Item> {
    match outline {
        WallOutline::Tube(profile) => {
            // Rings at the profile points and lines along the tube: a
            // wireframe, so the filament inside stays visible.
            let seg = 32usize;
            let ring = |z: f64, r: f64| -> Vec<[f32; 3]> {
                (0..=seg)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / seg as f64;
                        [(r * a.cos()) as f32, (r * a.sin()) as f32, z as f32]
                    })
                    .collect()
            };
            let (z0, z1) = (profile[0].0, profile[profile.len() - 1].0);
            // Rings every tenth of the length, plus at every profile point of a narrowing.
            let mut zs: Vec<f64> = (0..=10).map(|k| z0 + (z1 - z0) * k as f64 / 10.0).collect();
            zs.extend(profile.iter().map(|p| p.0));
            zs.sort_by(f64::total_cmp);
            zs.dedup_by(|a, b| (*a - *b).abs() < 1e-9 * (z1 - z0));
            let radius_at = |z: f64| crate::walls::TubeProfile { points: profile.clone() }.radius_at(z);
            let rings: Vec<Vec<[f32; 3]>> = zs.iter().map(|&z| ring(z, radius_at(z))).collect();
            let lines: Vec<Vec<[f32; 3]>> = (0..12)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / 12.0;
                    profile.iter().map(|&(z, r)| [(r * a.cos()) as f32, (r * a.sin()) as f32, z as f32]).collect()
                })
                .collect();
            let width = (0.004 * (z1 - z0).abs().max(1e-9)).min(0.01 * profile[0].1) as f32;
            vec![
                Item::LineStrips {
                    path: "walls/tube/rings".into(),
                    strips: rings,
                    radius: width,
                    colors: vec![WALL_LINE],
                },
                Item::LineStrips {
                    path: "walls/tube/lines".into(),
                    strips: lines,
                    radius: width,
                    colors: vec![WALL_LINE],
                },
            ]
        }
        WallOutline::Boxes(boxes) => vec![Item::Boxes {
            path: "walls/channel".into(),
            centers: boxes.iter().map(|(a, b)| f32x3(0.5 * (*a + *b))).collect(),
            half_sizes: boxes.iter().map(|(a, b)| f32x3(0.5 * (*b - *a))).collect(),
            color: WALL,
            fill: Fill::Translucent,
        }],
    }
}

/// The centreline, one strip per edge coloured by curvature or twist
/// density relative to `scale`.
pub fn centerline(w: &RodWorld, color_by: ColorBy, scale: f64, radius: f32) -> Item {
    let x = &w.rod.x;
    let ne = w.rod.edges();
    let vertex_value = |i: usize| -> f64 {
        if i == 0 || i >= ne {
            return 0.0;
        }
        let lbar = w.rod.rest[i - 1] + w.rod.rest[i];
        match color_by {
            ColorBy::Curvature => 2.0 * w.geo.kb[i].length() / lbar,
            ColorBy::Twist => 2.0 * (w.rod.theta[i] - w.rod.theta[i - 1]).abs() / lbar,
        }
    };
    let strips = (0..ne).map(|i| vec![f32x3(x[i]), f32x3(x[i + 1])]).collect();
    let colors = (0..ne).map(|i| heat(0.5 * (vertex_value(i) + vertex_value(i + 1)) / scale)).collect();
    Item::LineStrips { path: "rod/centerline".into(), strips, radius, colors }
}

/// Material frame arrows (m₁ red, m₂ green) at the midpoints of every
/// `every`-th edge.
pub fn material_frames(w: &RodWorld, every: usize, length: f64) -> Vec<Item> {
    if every == 0 {
        return Vec::new();
    }
    let (mut o, mut m1s, mut m2s) = (Vec::new(), Vec::new(), Vec::new());
    for i in (0..w.rod.edges()).step_by(every) {
        let (m1, m2) = w.geo.material_frame(i, w.rod.theta[i]);
        o.push(f32x3(0.5 * (w.rod.x[i] + w.rod.x[i + 1])));
        m1s.push(f32x3(m1 * length));
        m2s.push(f32x3(m2 * length));
    }
    vec![
        Item::Arrows { path: "rod/frame/m1".into(), origins: o.clone(), vectors: m1s, color: [230, 60, 60, 255] },
        Item::Arrows { path: "rod/frame/m2".into(), origins: o, vectors: m2s, color: [60, 200, 90, 255] },
    ]
}

/// Wall contacts as points (or a clear when there are none).
pub fn contacts(contacts: &[Contact], radius: f32) -> Item {
    if contacts.is_empty() {
        return Item::Clear { path: "rod/contacts".into() };
    }
    Item::Points {
        path: "rod/contacts".into(),
        points: contacts.iter().map(|c| f32x3(c.point)).collect(),
        radius,
        colors: contacts
            .iter()
            .map(|c| if c.force.length() > 0.0 { [255, 140, 0, 255] } else { [255, 200, 40, 255] })
            .collect(),
    }
}

/// A polyline as an item.
pub fn polyline(path: &str, pts: &[DVec3], radius: f32, color: Rgba) -> Item {
    Item::LineStrips {
        path: path.into(),
        strips: vec![pts.iter().map(|p| f32x3(*p)).collect()],
        radius,
        colors: vec![color],
    }
}

/// Colour of the edges in self-contact.
const SELF_CONTACT: Rgba = [255, 60, 200, 255];

/// The edges in self-contact in the last step, drawn over the centreline
/// (a pair's two edges, thicker, in magenta), at `rod/self_contacts`.
pub fn self_contacts(w: &RodWorld, radius: f32) -> Item {
    let x = &w.rod.x;
    let mut strips = Vec::with_capacity(2 * w.self_contacts.len());
    for p in &w.self_contacts {
        for e in [p.i, p.j] {
            if e + 1 < x.len() {
                strips.push(vec![f32x3(x[e]), f32x3(x[e + 1])]);
            }
        }
    }
    if strips.is_empty() {
        return Item::Clear { path: "rod/self_contacts".into() };
    }
    Item::LineStrips { path: "rod/self_contacts".into(), strips, radius, colors: vec![SELF_CONTACT] }
}
