//! Held-out evaluation: walkable IoU and per-pixel accuracy at the label images' resolution,
//! beside the constant answer a model must beat.

use super::dataset::LabelledFrame;
use crate::{WalkableError, WalkableModel};

/// Walkable-class figures over a set of frames (pixels pooled).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Evaluation {
    /// Frames scored.
    pub frames: usize,
    /// Pixels scored.
    pub pixels: usize,
    /// Intersection over union of the walkable class (predicted ≥ 0.5 against the labels).
    pub walkable_iou: f64,
    /// Share of pixels classified right (walkable or not).
    pub accuracy: f64,
    /// Share of pixels that are walkable in the labels.
    pub walkable_share: f64,
}

#[derive(Default)]
struct Counts {
    tp: usize,
    fp: usize,
    fn_: usize,
    tn: usize,
}

impl Counts {
    fn add(&mut self, predicted: bool, truth: bool) {
        match (predicted, truth) {
            (true, true) => self.tp += 1,
            (true, false) => self.fp += 1,
            (false, true) => self.fn_ += 1,
            (false, false) => self.tn += 1,
        }
    }

    fn evaluation(&self, frames: usize) -> Evaluation {
        let n = self.tp + self.fp + self.fn_ + self.tn;
        let union = self.tp + self.fp + self.fn_;
        Evaluation {
            frames,
            pixels: n,
            walkable_iou: if union == 0 { 1.0 } else { self.tp as f64 / union as f64 },
            accuracy: (self.tp + self.tn) as f64 / n.max(1) as f64,
            walkable_share: (self.tp + self.fn_) as f64 / n.max(1) as f64,
        }
    }
}

/// The model's figures on `frames` (no augmentation: the images as rendered).
pub fn evaluate(model: &WalkableModel, frames: &[LabelledFrame]) -> Result<Evaluation, WalkableError> {
    let mut c = Counts::default();
    for f in frames {
        let mask = model.predict(&f.image)?;
        let (w, _) = f.labels.dimensions();
        for (i, truth) in f.walkable().into_iter().enumerate() {
            let (u, v) = ((i % w as usize) as f64, (i / w as usize) as f64);
            c.add(mask.at(u, v).unwrap_or(0.0) >= 0.5, truth);
        }
    }
    Ok(c.evaluation(frames.len()))
}

/// The constant answer: each pixel walkable where at least half of the `train` frames have it
/// walkable (the same mask for every image), scored on `test`. Frames of both sets must share
/// the label size.
pub fn constant_mask_evaluation(train: &[LabelledFrame], test: &[LabelledFrame]) -> Result<Evaluation, WalkableError> {
    let Some(first) = train.first() else {
        return Err(WalkableError::Training("no training frames for the constant mask".into()));
    };
    let size = first.labels.dimensions();
    let mut share = vec![0usize; (size.0 * size.1) as usize];
    for f in train.iter().chain(test) {
        if f.labels.dimensions() != size {
            return Err(WalkableError::Image {
                what: format!("labels of scene {} ({:?})", f.source.seed, f.source.scenario),
                reason: format!("{:?}, the other frames are {size:?}", f.labels.dimensions()),
            });
        }
    }
    for f in train {
        for (k, w) in f.walkable().into_iter().enumerate() {
            share[k] += usize::from(w);
        }
    }
    let constant: Vec<bool> = share.iter().map(|&s| 2 * s >= train.len()).collect();
    let mut c = Counts::default();
    for f in test {
        for (k, truth) in f.walkable().into_iter().enumerate() {
            c.add(constant[k], truth);
        }
    }
    Ok(c.evaluation(test.len()))
}
