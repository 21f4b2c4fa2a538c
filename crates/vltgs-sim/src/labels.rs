//! What each camera pixel shows, as a class: the labels a walkable-ground model learns from.
//! [`Camera::render_labels`] casts exactly the rays of [`Camera::render`], so label pixel
//! `(i, j)` is the truth of image pixel `(i, j)`, from the same scene truth that scores the
//! benchmarks (the ground raster's classes).

use image::{GrayImage, Luma};
use rayon::prelude::*;
use vltgs_core::{ClassTable, Pose2, SemanticClass};

use crate::camera::Camera;
use crate::render::Rays;
use crate::scene::Tag;
use crate::world::World;

/// The label of a pixel that sees sky (or has no ray): one past [`SemanticClass`]'s ids.
pub const SKY_LABEL: u8 = 9;

/// Whether a label of [`Camera::render_labels`] is ground a person walks on (sidewalk,
/// crosswalk: the semantic class table's traversable classes). Curb faces, obstacles,
/// buildings and sky are not.
pub fn is_walkable_label(label: u8) -> bool {
    label < SKY_LABEL && ClassTable::semantic().is_traversable(label)
}

impl Camera {
    /// The class each pixel of [`Camera::render`]'s image shows: the top of the ground its ray
    /// hits carries the raster's [`SemanticClass`] id there (sidewalk, crosswalk, road, grass,
    /// flower bed, ...), a vertical ground face (a curb's or a bed border's side) is
    /// [`SemanticClass::Curb`], objects are [`SemanticClass::Obstacle`], buildings
    /// [`SemanticClass::Building`], and sky or a pixel without a ray is [`SKY_LABEL`].
    pub fn render_labels(&self, world: &World, world_from_robot: &Pose2) -> GrayImage {
        let k = self.model.intrinsics();
        let (w, h) = (k.width as usize, k.height as usize);
        let rays = Rays::new(&self.model, world, world_from_robot);
        let mut buf = vec![SKY_LABEL; w * h];
        buf.par_chunks_mut(w).enumerate().for_each(|(row, out)| {
            for (col, label) in out.iter_mut().enumerate() {
                let Some(dir) = rays.dir(col as u32, row as u32) else { continue };
                let Some(hit) = world.scene.cast(rays.origin, dir, 400.0) else { continue };
                *label = match hit.tag {
                    Tag::Ground { .. } if hit.normal.z > 0.7 => {
                        let p = rays.origin + dir * hit.toi;
                        let class = world.class_at(&vltgs_core::Point2::new(f64::from(p.x), f64::from(p.y)));
                        // outside the painted area the ground is the background, not "unknown"
                        if class == SemanticClass::Unknown { SemanticClass::Grass.id() } else { class.id() }
                    }
                    Tag::Ground { .. } => SemanticClass::Curb.id(),
                    Tag::Object { .. } => SemanticClass::Obstacle.id(),
                    Tag::Building { .. } => SemanticClass::Building.id(),
                };
            }
        });
        GrayImage::from_raw(k.width, k.height, buf)
            .unwrap_or_else(|| GrayImage::from_pixel(k.width, k.height, Luma([SKY_LABEL])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ScenarioKind, WorldConfig, generate};

    #[test]
    fn labels_match_the_ground_truth_under_the_robot_and_sky_above() {
        let config = WorldConfig::default();
        let world = generate(ScenarioKind::Curb, 3, &config).unwrap();
        let camera = config.camera.resized(160, 90).unwrap();
        let pose = world.start_pose();
        let labels = camera.render_labels(&world, &pose);
        assert_eq!(labels.dimensions(), (160, 90));
        // the robot starts on the sidewalk: the bottom centre pixel sees walkable ground
        let bottom = labels.get_pixel(80, 89)[0];
        assert!(is_walkable_label(bottom), "bottom centre label {bottom}");
        // a ray that hits the ground is labelled by the class where it lands
        for (col, row) in [(80u32, 89u32), (20, 80), (140, 70)] {
            let label = labels.get_pixel(col, row)[0];
            if let Some(hit) = camera.hit_robot(&world, &pose, col, row)
                && hit.z.abs() < 0.02
            {
                let p = pose.transform_point(&vltgs_core::Point2::new(hit.x, hit.y));
                let class = world.class_at(&p);
                if class != SemanticClass::Unknown {
                    assert_eq!(label, class.id(), "pixel ({col}, {row})");
                }
            }
        }
        // the top row looks above the horizon somewhere
        assert!((0..160).any(|c| labels.get_pixel(c, 0)[0] == SKY_LABEL || labels.get_pixel(c, 0)[0] == 7));
        assert!(!is_walkable_label(SKY_LABEL));
        assert!(is_walkable_label(SemanticClass::Crosswalk.id()));
        assert!(!is_walkable_label(SemanticClass::Grass.id()));
    }
}
