//! Where an episode is in its schedule.

use crate::task::Stage;

/// The stage (its index in the schedule) and the step within it of the next control cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StageCursor {
    /// The stage's index in the schedule.
    pub stage: usize,
    /// The step within the stage (0-based).
    pub t: usize,
}

impl StageCursor {
    /// The cursor moved past the stages whose steps are all run (and those of no steps);
    /// `None` past the last stage.
    pub fn settle(mut self, stages: &[Stage]) -> Option<Self> {
        while let Some(stage) = stages.get(self.stage) {
            if self.t < stage.steps {
                return Some(self);
            }
            self = Self {
                stage: self.stage + 1,
                t: 0,
            };
        }
        None
    }

    /// The next step of the same stage.
    pub fn next(self) -> Self {
        Self {
            t: self.t + 1,
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::Task;

    #[test]
    fn the_cursor_skips_the_pregrasp_and_ends_after_the_last_stage() {
        let stages = Task::QuarterTurnTwo.schedule(0, 2);
        let first = StageCursor::default().settle(&stages);
        assert_eq!(first, Some(StageCursor { stage: 1, t: 0 }));
        let mut at = first;
        let mut steps = 0;
        while let Some(c) = at {
            steps += 1;
            at = c.next().settle(&stages);
        }
        assert_eq!(steps, Task::QuarterTurnTwo.total_steps(2));
    }
}
