//! Building blocks shared by the generators: streets with curbs, ramps and zebra crossings,
//! flower beds and street furniture.

use crate::layout::{Building, Layout, Obstacle, ObstacleKind, Patch, Rect};
use crate::texture::Material;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use vltgs_core::{Point2, Pose2, SemanticClass as C};

/// Width of a curb stone's top, metres.
pub const CURB_WIDTH: f64 = 0.15;

/// A street running along world y at `x ∈ [x0, x0 + width]`, with curbs, sidewalks of width
/// `sidewalk` on both sides (tops at `curb_h`), grass verges of `verge` metres behind them, zebra
/// crossings `(y_centre, width)` and curb ramps spanning the sidewalk at each crossing.
pub struct Street {
    pub x0: f64,
    pub width: f64,
    pub curb_h: f64,
    pub sidewalk: f64,
    pub verge: f64,
    pub y_min: f64,
    pub y_max: f64,
    pub crossings: Vec<(f64, f64)>,
}

impl Street {
    pub fn near_curb(&self) -> f64 {
        self.x0
    }
    pub fn far_curb(&self) -> f64 {
        self.x0 + self.width
    }
    /// x of the near sidewalk's middle.
    pub fn near_walk(&self) -> f64 {
        self.x0 - CURB_WIDTH - 0.5 * self.sidewalk
    }
    /// x of the far sidewalk's middle.
    pub fn far_walk(&self) -> f64 {
        self.far_curb() + CURB_WIDTH + 0.5 * self.sidewalk
    }

    pub fn add(&self, l: &mut Layout) {
        let (x0, x1) = (self.x0, self.far_curb());
        l.patch(Rect::aabb(x0, self.y_min, x1, self.y_max), C::Road, Material::Asphalt, 0.0);
        // dashed centre line, 3 m dashes every 6 m
        let xc = 0.5 * (x0 + x1);
        let mut y = self.y_min + 1.0;
        while y + 3.0 < self.y_max {
            if !self.crossings.iter().any(|&(yc, w)| (y + 1.5 - yc).abs() < 0.5 * w + 2.5) {
                l.patch(Rect::aabb(xc - 0.06, y, xc + 0.06, y + 3.0), C::Road, Material::LanePaint, 0.0);
            }
            y += 6.0;
        }
        for &(yc, w) in &self.crossings {
            l.patch(Rect::aabb(x0, yc - 0.5 * w, x1, yc + 0.5 * w), C::Crosswalk, Material::Zebra, 0.0);
        }
        // sidewalk + curb on each side, cut around the ramps
        for side in [-1.0, 1.0] {
            let (curb_a, curb_b, walk_a, walk_b, verge_a, verge_b) = if side < 0.0 {
                (
                    x0 - CURB_WIDTH,
                    x0,
                    x0 - CURB_WIDTH - self.sidewalk,
                    x0 - CURB_WIDTH,
                    x0 - CURB_WIDTH - self.sidewalk - self.verge,
                    x0 - CURB_WIDTH - self.sidewalk,
                )
            } else {
                (
                    x1,
                    x1 + CURB_WIDTH,
                    x1 + CURB_WIDTH,
                    x1 + CURB_WIDTH + self.sidewalk,
                    x1 + CURB_WIDTH + self.sidewalk,
                    x1 + CURB_WIDTH + self.sidewalk + self.verge,
                )
            };
            let mut cuts: Vec<(f64, f64)> =
                self.crossings.iter().map(|&(yc, w)| (yc - 0.5 * w, yc + 0.5 * w)).collect();
            cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut y = self.y_min;
            for &(a, b) in cuts.iter().chain(std::iter::once(&(self.y_max, self.y_max))) {
                if a > y + 0.05 {
                    l.patch(Rect::aabb(walk_a, y, walk_b, a), C::Sidewalk, Material::Concrete, self.curb_h);
                    l.patch(Rect::aabb(curb_a, y, curb_b, a), C::Curb, Material::CurbStone, self.curb_h);
                }
                y = y.max(b);
            }
            for &(a, b) in &cuts {
                // the ramp falls from the sidewalk's back edge to the road over sidewalk + curb
                let rect = Rect::aabb(walk_a.min(curb_a), a, walk_b.max(curb_b), b);
                let run = rect.half_length * 2.0;
                let slope = side * self.curb_h / run; // descends towards the road
                l.patches.push(Patch {
                    rect,
                    class: C::Sidewalk,
                    material: Material::Concrete,
                    top: 0.5 * self.curb_h,
                    slope,
                });
            }
            l.patch(Rect::aabb(verge_a, self.y_min, verge_b, self.y_max), C::Grass, Material::Grass, self.curb_h);
        }
    }
}

/// Adds what `draw` puts into a layout of its own (`local` frame), moved by `world_from_local`:
/// the one way to lay a part that is drawn along one axis (a [`Street`] runs along y) in any
/// direction. Patch slopes run along their rectangle's length axis, so they turn with it.
pub fn place(l: &mut Layout, world_from_local: &Pose2, draw: impl FnOnce(&mut Layout)) {
    let mut local = Layout::new(l.min, l.max, l.background_class, l.background_material);
    draw(&mut local);
    let moved = |r: Rect| Rect {
        center: world_from_local.transform_point(&r.center),
        yaw: r.yaw + world_from_local.theta,
        ..r
    };
    l.patches.extend(local.patches.into_iter().map(|p| Patch { rect: moved(p.rect), ..p }));
    l.buildings.extend(local.buildings.into_iter().map(|b| Building { rect: moved(b.rect), ..b }));
    l.obstacles.extend(local.obstacles.into_iter().map(|o| Obstacle {
        position: world_from_local.transform_point(&o.position),
        yaw: o.yaw + world_from_local.theta,
        ..o
    }));
}

/// A rectangular flower bed: mulch with irregular plants and flowers inside a low border.
pub fn flower_bed(l: &mut Layout, rng: &mut ChaCha8Rng, rect: Rect, ground: f64, border_h: f64) {
    l.patches.push(Patch::flat(rect, C::FlowerBed, Material::Mulch, ground + 0.02));
    let bw = 0.1;
    let (hl, hw) = (rect.half_length, rect.half_width);
    let ax = rect.axis();
    let nx = vltgs_core::Vector2::new(-ax.y, ax.x);
    for (du, dv, l_half, w_half) in [
        (0.0, hw - 0.5 * bw, hl, 0.5 * bw),
        (0.0, -hw + 0.5 * bw, hl, 0.5 * bw),
        (hl - 0.5 * bw, 0.0, 0.5 * bw, hw),
        (-hl + 0.5 * bw, 0.0, 0.5 * bw, hw),
    ] {
        let r =
            Rect { center: rect.center + ax * du + nx * dv, half_length: l_half, half_width: w_half, yaw: rect.yaw };
        l.patches.push(Patch::flat(r, C::FlowerBed, Material::CurbStone, ground + border_h));
    }
    let flowers: [[u8; 3]; 6] =
        [[205, 40, 50], [235, 200, 40], [225, 110, 175], [145, 70, 175], [240, 240, 235], [240, 130, 40]];
    let spacing = rng.random_range(0.32..0.45);
    let mut u = -hl + 0.25;
    while u < hl - 0.2 {
        let mut v = -hw + 0.25;
        while v < hw - 0.2 {
            let p = rect.center + ax * (u + rng.random_range(-0.1..0.1)) + nx * (v + rng.random_range(-0.1..0.1));
            let r = rng.random_range(0.1..0.24);
            let h = rng.random_range(0.15..0.45);
            let g = rng.random_range(0..3);
            let green = [[52, 105, 40], [74, 120, 48], [40, 88, 44]][g];
            l.obstacles.push(Obstacle {
                kind: ObstacleKind::Plant,
                position: p,
                base_z: ground,
                radius: r,
                height: h,
                yaw: 0.0,
                colour: green,
            });
            if rng.random_bool(0.55) {
                let c = flowers[rng.random_range(0..flowers.len())];
                for _ in 0..rng.random_range(1..4) {
                    let q =
                        p + vltgs_core::Vector2::new(rng.random_range(-0.6..0.6) * r, rng.random_range(-0.6..0.6) * r);
                    l.obstacles.push(Obstacle {
                        kind: ObstacleKind::Plant,
                        position: q,
                        base_z: ground,
                        radius: 0.06,
                        height: h + 0.05,
                        yaw: 0.0,
                        colour: c,
                    });
                }
            }
            v += spacing;
        }
        u += spacing;
    }
}

pub fn tree(l: &mut Layout, rng: &mut ChaCha8Rng, p: Point2, ground: f64) {
    let r = rng.random_range(1.2..2.4);
    let green = [[48, 92, 38], [62, 104, 44], [40, 80, 36]][rng.random_range(0..3)];
    l.obstacles.push(Obstacle {
        kind: ObstacleKind::Tree,
        position: p,
        base_z: ground,
        radius: r,
        height: rng.random_range(4.5..8.0),
        yaw: 0.0,
        colour: green,
    });
}

pub fn pole(l: &mut Layout, p: Point2, ground: f64) {
    l.obstacles.push(Obstacle {
        kind: ObstacleKind::Pole,
        position: p,
        base_z: ground,
        radius: 0.07,
        height: 4.5,
        yaw: 0.0,
        colour: [70, 74, 80],
    });
}

pub fn bollard(l: &mut Layout, p: Point2, ground: f64) {
    l.obstacles.push(Obstacle {
        kind: ObstacleKind::Bollard,
        position: p,
        base_z: ground,
        radius: 0.1,
        height: 0.9,
        yaw: 0.0,
        colour: [150, 150, 145],
    });
}

pub fn bench(l: &mut Layout, p: Point2, yaw: f64, ground: f64) {
    l.obstacles.push(Obstacle {
        kind: ObstacleKind::Bench,
        position: p,
        base_z: ground,
        radius: 0.9,
        height: 0.9,
        yaw,
        colour: [150, 105, 60],
    });
}

pub fn pedestrian(l: &mut Layout, rng: &mut ChaCha8Rng, p: Point2, ground: f64) {
    let shirts: [[u8; 3]; 5] = [[180, 40, 40], [40, 80, 170], [230, 230, 230], [60, 140, 80], [240, 190, 40]];
    l.obstacles.push(Obstacle {
        kind: ObstacleKind::Pedestrian,
        position: p,
        base_z: ground,
        radius: 0.25,
        height: rng.random_range(1.6..1.85),
        yaw: 0.0,
        colour: shirts[rng.random_range(0..shirts.len())],
    });
}

pub fn building(l: &mut Layout, rng: &mut ChaCha8Rng, rect: Rect) {
    let facades: [[u8; 3]; 4] = [[165, 82, 62], [196, 180, 150], [150, 150, 150], [180, 120, 90]];
    l.buildings.push(Building {
        rect,
        height: rng.random_range(9.0..16.0),
        facade: facades[rng.random_range(0..facades.len())],
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn place_turns_and_moves_everything_it_draws() {
        let mut l = Layout::new(Point2::new(-10.0, -10.0), Point2::new(10.0, 10.0), C::Grass, Material::Grass);
        let world_from_local = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        place(&mut l, &world_from_local, |local| {
            local.patches.push(Patch {
                slope: 0.1,
                ..Patch::flat(Rect::aabb(2.0, 0.0, 4.0, 1.0), C::Road, Material::Asphalt, 0.0)
            });
            pole(local, Point2::new(3.0, 0.0), 0.0);
            let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
            building(local, &mut rng, Rect::aabb(-1.0, -1.0, 1.0, 3.0));
        });
        // local (x, y) → world (1 - y, 2 + x)
        let p = &l.patches[0];
        assert!((p.rect.center - Point2::new(0.5, 5.0)).norm() < 1e-12, "{:?}", p.rect.center);
        assert!((p.rect.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!((p.rect.half_length, p.rect.half_width, p.slope), (1.0, 0.5, 0.1));
        // the patch now runs along world y: its far end is 2 m north of its near end
        assert!(p.rect.contains(&Point2::new(0.5, 5.9)) && !p.rect.contains(&Point2::new(1.9, 5.0)));
        assert!((l.obstacles[0].position - Point2::new(1.0, 5.0)).norm() < 1e-12);
        assert!((l.buildings[0].rect.center - Point2::new(0.0, 2.0)).norm() < 1e-12);
    }
}
