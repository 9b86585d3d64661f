//! The task crate's error: one variant per library, plus files and bad arguments.

use thiserror::Error;

/// Everything that can go wrong in the task crate.
#[derive(Debug, Error)]
pub enum TaskError {
    /// The simulator or the robot model.
    #[error("hand-sim: {0}")]
    Sim(#[from] hand_sim::HandSimError),
    /// Pose estimation.
    #[error("perception: {0}")]
    Perception(#[from] perception_icp::PerceptionError),
    /// The SDF or the contact projection.
    #[error("sdf-contact: {0}")]
    Sdf(#[from] sdf_contact::SdfError),
    /// The grasp LP.
    #[error("grasp-lp: {0}")]
    Grasp(#[from] grasp_lp::GraspError),
    /// The dynamical system.
    #[error("ds-attractor: {0}")]
    Ds(#[from] ds_attractor::DsError),
    /// The diffusion model.
    #[error("diffusion-traj: {0}")]
    Diffusion(#[from] diffusion_traj::DiffusionError),
    /// A file that could not be read or written, or whose content is wrong.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A parameter or argument out of its domain.
    #[error("invalid {name}: {reason}")]
    Invalid {
        /// What was wrong.
        name: &'static str,
        /// Why.
        reason: String,
    },
}

/// Result with [`TaskError`].
pub type Result<T> = std::result::Result<T, TaskError>;

/// `TaskError::File` for `path` with `message`.
impl TaskError {
    /// The error of the file at `path`: `message` says what was wrong with it.
    pub fn file(path: &std::path::Path, message: impl ToString) -> Self {
        file_error(path, message)
    }
}

pub(crate) fn file_error(path: &std::path::Path, message: impl ToString) -> TaskError {
    TaskError::File {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}
