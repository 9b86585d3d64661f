//! Contact modes: which fingertips a stage keeps on the screwdriver (the reference's contact
//! flags, +1 in contact and -1 lifted, one per finger: index, middle, thumb).

use serde::{Deserialize, Serialize};

/// Which of the three fingertips (index, middle, thumb) are meant to touch the screwdriver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ContactMode {
    /// Index, middle, thumb: true in contact, false lifted.
    pub in_contact: [bool; 3],
}

impl ContactMode {
    /// Every fingertip holds: a turn (+1, +1, +1).
    pub const TURN: ContactMode = ContactMode {
        in_contact: [true, true, true],
    };
    /// The index lifts, middle and thumb hold (-1, +1, +1).
    pub const INDEX_REGRASP: ContactMode = ContactMode {
        in_contact: [false, true, true],
    };
    /// Middle and thumb lift, the index holds the top (+1, -1, -1).
    pub const THUMB_MIDDLE_REGRASP: ContactMode = ContactMode {
        in_contact: [true, false, false],
    };
    /// The thumb is put back on the handle after it lost contact in a turn, index and middle
    /// holding (+1, +1, -1): the expert's recovery.
    pub const THUMB_RECOVERY: ContactMode = ContactMode {
        in_contact: [true, true, false],
    };
    /// The middle is put back after it lost contact in a turn, index and thumb holding
    /// (+1, -1, +1): the expert's recovery.
    pub const MIDDLE_RECOVERY: ContactMode = ContactMode {
        in_contact: [true, false, true],
    };
    /// No fingertip touches yet (-1, -1, -1).
    pub const PREGRASP: ContactMode = ContactMode {
        in_contact: [false, false, false],
    };
    /// The four modes of the reference's screwdriver episode.
    pub const ALL: [ContactMode; 4] = [
        ContactMode::TURN,
        ContactMode::INDEX_REGRASP,
        ContactMode::THUMB_MIDDLE_REGRASP,
        ContactMode::PREGRASP,
    ];
    /// Values of [`ContactMode::flags`].
    pub const WIDTH: usize = 3;

    /// Its name in records and reports.
    pub fn name(self) -> &'static str {
        match self.in_contact {
            [true, true, true] => "turn",
            [false, true, true] => "index-regrasp",
            [true, false, false] => "thumb-middle-regrasp",
            [true, true, false] => "thumb-recovery",
            [true, false, true] => "middle-recovery",
            [false, false, false] => "pregrasp",
            _ => "other",
        }
    }

    /// The reference's flags: +1 for a fingertip in contact, -1 for a lifted one.
    pub fn flags(self) -> [f64; 3] {
        self.in_contact.map(|c| if c { 1.0 } else { -1.0 })
    }

    /// The mode with fingertip `f` (0 index, 1 middle, 2 thumb) lifted and the others held:
    /// the mode that puts back a fingertip lost in a turn (the index's is the index regrasp).
    pub fn lifting(f: usize) -> Self {
        let mut in_contact = [true; 3];
        in_contact[f.min(2)] = false;
        ContactMode { in_contact }
    }

    /// Whether some fingertip lifts (a regrasp or the pregrasp).
    pub fn lifts_any(self) -> bool {
        self.in_contact.iter().any(|c| !c)
    }
}

impl Default for ContactMode {
    /// [`ContactMode::TURN`]: every fingertip holds, as in the paper's turn.
    fn default() -> Self {
        ContactMode::TURN
    }
}

impl std::fmt::Display for ContactMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_and_names_are_the_references() {
        assert_eq!(ContactMode::TURN.flags(), [1.0, 1.0, 1.0]);
        assert_eq!(ContactMode::INDEX_REGRASP.flags(), [-1.0, 1.0, 1.0]);
        assert_eq!(ContactMode::THUMB_MIDDLE_REGRASP.flags(), [1.0, -1.0, -1.0]);
        assert_eq!(ContactMode::PREGRASP.flags(), [-1.0, -1.0, -1.0]);
        let names: Vec<_> = ContactMode::ALL.iter().map(|m| m.name()).collect();
        assert_eq!(
            names,
            ["turn", "index-regrasp", "thumb-middle-regrasp", "pregrasp"]
        );
        assert!(!ContactMode::TURN.lifts_any());
        assert!(ContactMode::INDEX_REGRASP.lifts_any());
    }
}
