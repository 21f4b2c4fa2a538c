//! The one candidate number: what the overlay draws and the VLM answers.

/// The number of a candidate trajectory, from 0: the number drawn on the camera overlay, written
/// in the prompt and in the VLM's answer `{'trajectory': [n]}`, and the position of the
/// candidate in the goal-ordered list it names (0 ends closest to the goal).
///
/// Two lists are numbered this way and both use this type: the planner's shortlist
/// (`vltgs_candidates::Candidate::id`, every candidate in goal order) and the candidates drawn
/// and offered to a selector (`vltgs_vlm::OfferedCandidate::id`: only those in the camera's view,
/// renumbered in goal order without gaps). Whoever drops candidates between the two keeps the
/// map back (`vltgs_husky::Prepared::shown`).
///
/// A `usize` inside, because a candidate number is first of all a position: the ids are made
/// by enumerating a list and used to index it ([`CandidateId::index`]), so neither direction
/// can fail or truncate, on any platform. A `u32` would have bought nothing in exchange: the
/// serialised form is the same plain number (`3`, never `{"0": 3}`), and a number a model
/// writes that is not a candidate is rejected by its value whatever the width.
///
/// `Display` and `Debug` both print the bare number, so messages, prompts and logs read `3`,
/// and lists of ids read `[0, 1, 2]`. With the `serde` or `serde-id` feature it serialises as that number.
///
/// ```
/// use vltgs_core::CandidateId;
///
/// let paths = ["left", "straight", "right"];
/// let id = CandidateId::new(1);
/// assert_eq!(paths[id.index()], "straight");
/// assert_eq!(id.to_string(), "1");
/// assert_eq!(format!("{:?}", [CandidateId::new(0), id]), "[0, 1]");
/// assert_eq!(CandidateId::from(2), CandidateId::new(2));
/// assert!(CandidateId::new(0) < id); // ordered by number: goal order
/// ```
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
#[cfg_attr(feature = "serde-id", derive(serde::Serialize, serde::Deserialize), serde(transparent))]
pub struct CandidateId(usize);

impl CandidateId {
    /// The candidate numbered `number` (0 is the first, the one ending closest to the goal).
    pub const fn new(number: usize) -> Self {
        Self(number)
    }

    /// The position of the candidate in the list its number was given in, for indexing.
    pub const fn index(self) -> usize {
        self.0
    }
}

impl From<usize> for CandidateId {
    fn from(number: usize) -> Self {
        Self(number)
    }
}

impl From<CandidateId> for usize {
    fn from(id: CandidateId) -> Self {
        id.0
    }
}

impl std::fmt::Display for CandidateId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(&self.0, f)
    }
}

impl std::fmt::Debug for CandidateId {
    // The bare number: error messages list the valid ids as `[0, 1, 2]`, as they always have.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(&self.0, f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prints_and_orders_as_its_number() {
        let ids: Vec<CandidateId> = [2, 0, 10].into_iter().map(CandidateId::new).collect();
        assert_eq!(format!("{ids:?}"), "[2, 0, 10]");
        assert_eq!(format!("{} {:>3}", ids[2], ids[0]), "10   2");
        let mut sorted = ids.clone();
        sorted.sort();
        assert_eq!(sorted.iter().map(|id| id.index()).collect::<Vec<_>>(), vec![0, 2, 10]);
        assert_eq!(usize::from(ids[2]), 10);
        assert_eq!(CandidateId::default(), CandidateId::new(0));
    }

    #[cfg(feature = "serde-id")]
    #[test]
    fn serialises_as_a_plain_number() {
        #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
        struct Answer {
            trajectory: Vec<CandidateId>,
        }
        let answer = Answer { trajectory: vec![CandidateId::new(3)] };
        let json = serde_json::to_string(&answer).unwrap();
        assert_eq!(json, r#"{"trajectory":[3]}"#);
        assert_eq!(serde_json::from_str::<Answer>(&json).unwrap(), answer);
        assert!(serde_json::from_str::<CandidateId>("-1").is_err(), "numbers start at 0");
        assert!(serde_json::from_str::<CandidateId>("1.5").is_err());
    }
}
