//! A 3D recording of one episode for the rerun viewer (feature `rerun`; `run --rerun PATH`):
//! per control update, the hand's links, the screwdriver and the table as their collision
//! primitives (boxes, capsules, cylinders, spheres, at the engine's poses), the observed point
//! cloud, the estimated and true poses as axis triads, the plan's fingertip paths and next
//! targets, and the LP forces as arrows; per step, its record's scalars.
//!
//! Open a recording with `pip install rerun-sdk` and `rerun PATH`. The stream is written to
//! `PATH.partial` as the episode runs (a kill leaves the steps so far there, readable) and
//! renamed to `PATH` by [`RerunRecording::finish`].

use std::path::{Path, PathBuf};

use hand_sim::{segment, HandScrewdriverModel, RenderPrimitive, Simulator};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d_f64::shape::TypedShape;
use rerun::{
    Arrows3D, Boxes3D, Capsules3D, Color, Cylinders3D, Ellipsoids3D, FillMode, LineStrips3D,
    Points3D, Quaternion, RecordingStream, RecordingStreamBuilder, Scalars, ViewCoordinates,
};
use screwdriver::{ControlUpdate, Result, StepObserver, StepRecord, TaskError};

/// Length of the pose triads' arrows (m).
const TRIAD_M: f32 = 0.05;
/// Arrow length per newton of LP force (m/N).
const FORCE_M_PER_N: f64 = 0.02;
/// Drawn radius of the observed cloud's points (m).
const CLOUD_POINT_RADIUS_M: f32 = 0.0008;
/// Colours (RGB): table, screwdriver, then four for the hand's links (as the GIF's).
const TABLE_RGB: [u8; 3] = [150, 150, 150];
const SCREWDRIVER_RGB: [u8; 3] = [235, 140, 40];
const LINK_RGB: [[u8; 3]; 4] = [
    [70, 130, 220],
    [90, 190, 110],
    [170, 110, 210],
    [210, 200, 90],
];

/// The rerun observer of one episode.
pub struct RerunRecording<'a> {
    stream: RecordingStream,
    model: &'a HandScrewdriverModel,
    partial: PathBuf,
    path: PathBuf,
    updates: usize,
}

impl std::fmt::Debug for RerunRecording<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RerunRecording")
            .field("path", &self.path)
            .field("updates", &self.updates)
            .finish()
    }
}

/// The primitives of one segment class, by kind, in rerun's terms (f32, world frame).
#[derive(Default)]
struct ShapeBatch {
    boxes: Vec<([f32; 3], [f32; 3], Quaternion, Color)>,
    capsules: Vec<(f32, f32, [f32; 3], Quaternion, Color)>,
    cylinders: Vec<(f32, f32, [f32; 3], Quaternion, Color)>,
    spheres: Vec<(f32, [f32; 3], Color)>,
}

impl<'a> RerunRecording<'a> {
    /// A recording to be written to `path` (streamed to `path` + `.partial` first);
    /// `model` gives the plan's fingertips. `Err` if the file cannot be created.
    pub fn create(path: &Path, model: &'a HandScrewdriverModel) -> Result<Self> {
        let file_error = |message: String| TaskError::File {
            path: path.display().to_string(),
            message,
        };
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let stream = RecordingStreamBuilder::new("screwdriver")
            .save(&partial)
            .map_err(|e| file_error(format!("rerun recording: {e}")))?;
        let recording = Self {
            stream,
            model,
            partial,
            path: path.to_path_buf(),
            updates: 0,
        };
        recording.log_static("world", &ViewCoordinates::RIGHT_HAND_Z_UP())?;
        Ok(recording)
    }

    /// The control updates recorded so far.
    pub fn updates(&self) -> usize {
        self.updates
    }

    /// Flushes the stream and moves the file to its path. `Err` if nothing was recorded (the
    /// partial file is then left) or the file cannot be written.
    pub fn finish(self) -> Result<()> {
        let file_error = |message: String| TaskError::File {
            path: self.path.display().to_string(),
            message,
        };
        if self.updates == 0 {
            return Err(TaskError::Invalid {
                name: "rerun recording",
                reason: "no control update was recorded".into(),
            });
        }
        self.stream
            .flush_blocking()
            .map_err(|e| file_error(format!("rerun flush: {e}")))?;
        self.stream.disconnect();
        std::fs::rename(&self.partial, &self.path)
            .map_err(|e| file_error(format!("renaming {}: {e}", self.partial.display())))
    }

    fn log(&self, entity: &str, what: &impl rerun::AsComponents) -> Result<()> {
        self.stream.log(entity, what).map_err(|e| self.error(e))
    }

    fn log_static(&self, entity: &str, what: &impl rerun::AsComponents) -> Result<()> {
        self.stream
            .log_static(entity, what)
            .map_err(|e| self.error(e))
    }

    fn error(&self, e: rerun::RecordingStreamError) -> TaskError {
        TaskError::File {
            path: self.partial.display().to_string(),
            message: format!("rerun logging: {e}"),
        }
    }

    /// The scene's primitives, one batch per entity (table, screwdriver, hand).
    fn log_scene(&self, primitives: &[RenderPrimitive]) -> Result<()> {
        let mut batches: [(&str, ShapeBatch); 3] = Default::default();
        batches[0].0 = "world/table";
        batches[1].0 = "world/screwdriver";
        batches[2].0 = "world/hand";
        for p in primitives {
            let (slot, rgb) = match p.segment {
                segment::TABLE => (0, TABLE_RGB),
                segment::SCREWDRIVER => (1, SCREWDRIVER_RGB),
                id if segment::is_hand(id) => (
                    2,
                    LINK_RGB[usize::from(id - segment::HAND_LINK_BASE) % LINK_RGB.len()],
                ),
                _ => continue,
            };
            add_primitive(
                &mut batches[slot].1,
                p,
                Color::from_rgb(rgb[0], rgb[1], rgb[2]),
            );
        }
        for (entity, batch) in &batches {
            self.log_batch(entity, batch)?;
        }
        Ok(())
    }

    fn log_batch(&self, entity: &str, b: &ShapeBatch) -> Result<()> {
        self.log(
            &format!("{entity}/boxes"),
            &Boxes3D::from_centers_and_half_sizes(
                b.boxes.iter().map(|x| x.0),
                b.boxes.iter().map(|x| x.1),
            )
            .with_quaternions(b.boxes.iter().map(|x| x.2))
            .with_colors(b.boxes.iter().map(|x| x.3))
            .with_fill_mode(FillMode::Solid),
        )?;
        self.log(
            &format!("{entity}/capsules"),
            &Capsules3D::from_lengths_and_radii(
                b.capsules.iter().map(|x| x.0),
                b.capsules.iter().map(|x| x.1),
            )
            .with_translations(b.capsules.iter().map(|x| x.2))
            .with_quaternions(b.capsules.iter().map(|x| x.3))
            .with_colors(b.capsules.iter().map(|x| x.4))
            .with_fill_mode(FillMode::Solid),
        )?;
        self.log(
            &format!("{entity}/cylinders"),
            &Cylinders3D::from_lengths_and_radii(
                b.cylinders.iter().map(|x| x.0),
                b.cylinders.iter().map(|x| x.1),
            )
            .with_centers(b.cylinders.iter().map(|x| x.2))
            .with_quaternions(b.cylinders.iter().map(|x| x.3))
            .with_colors(b.cylinders.iter().map(|x| x.4))
            .with_fill_mode(FillMode::Solid),
        )?;
        self.log(
            &format!("{entity}/spheres"),
            &Ellipsoids3D::from_centers_and_radii(
                b.spheres.iter().map(|x| x.1),
                b.spheres.iter().map(|x| x.0),
            )
            .with_colors(b.spheres.iter().map(|x| x.2))
            .with_fill_mode(FillMode::Solid),
        )
    }

    /// A pose as a red-green-blue triad of its x, y and z axes.
    fn log_triad(&self, entity: &str, pose: &Isometry3<f64>, brightness: u8) -> Result<()> {
        let origin = f32x3(&pose.translation.vector);
        let axes = [Vector3::x(), Vector3::y(), Vector3::z()]
            .map(|a| f32x3(&(pose.rotation * a)).map(|v| v * TRIAD_M));
        let b = brightness;
        self.log(
            entity,
            &Arrows3D::from_vectors(axes)
                .with_origins([origin; 3])
                .with_colors(
                    [[b, 40, 40], [40, b, 40], [40, 40, b]]
                        .map(|c| Color::from_rgb(c[0], c[1], c[2])),
                ),
        )
    }

    /// The plan's fingertip paths (one strip per fingertip over its rows) and next targets.
    fn log_plan(&self, update: &ControlUpdate<'_>) -> Result<()> {
        let Some(plan) = update.plan else {
            return Ok(());
        };
        let mut paths: [Vec<[f32; 3]>; 3] = Default::default();
        for row in &plan.rows {
            let kin = self.model.kinematics(&row.state)?;
            for (path, tip) in paths.iter_mut().zip(self.model.fingertip_positions(&kin)) {
                path.push(f32x3(&tip.coords));
            }
        }
        self.log(
            "world/plan/fingertip_paths",
            &LineStrips3D::new(paths)
                .with_radii([0.0006])
                .with_colors([Color::from_rgb(230, 60, 60)]),
        )?;
        if let Some(tips) = update.planned_tips {
            self.log(
                "world/plan/next_targets",
                &Points3D::new(tips.map(|t| f32x3(&t.coords)))
                    .with_radii([0.003])
                    .with_colors([Color::from_rgb(230, 60, 60)]),
            )?;
        }
        Ok(())
    }

    /// The LP forces as arrows from the fingertips' contact points.
    fn log_forces(&self, world: &dyn Simulator, forces: &[Vector3<f64>; 3]) -> Result<()> {
        let contacts = world.contacts();
        self.log(
            "world/lp_forces",
            &Arrows3D::from_vectors(forces.map(|f| f32x3(&(f * FORCE_M_PER_N))))
                .with_origins(contacts.map(|c| f32x3(&c.world_point.coords)))
                .with_colors([Color::from_rgb(250, 220, 60)]),
        )
    }

    fn log_scalar(&self, entity: &str, value: f64) -> Result<()> {
        self.log(entity, &Scalars::single(value))
    }
}

impl StepObserver for RerunRecording<'_> {
    fn on_control_update(&mut self, update: &ControlUpdate<'_>) -> Result<()> {
        self.stream.set_time_sequence("step", update.step as i64);
        self.log_scene(&update.world.render_primitives())?;
        let cloud: Vec<[f32; 3]> = update
            .cloud
            .points
            .iter()
            .map(|p| f32x3(&p.coords))
            .collect();
        self.log(
            "world/cloud",
            &Points3D::new(cloud)
                .with_radii([CLOUD_POINT_RADIUS_M])
                .with_colors([Color::from_rgb(240, 240, 240)]),
        )?;
        self.log_triad("world/pose/estimate", &update.estimate, 255)?;
        self.log_triad("world/pose/truth", &update.world.object_pose(), 150)?;
        self.log_plan(update)?;
        if let Some(forces) = &update.corrected.lp_forces {
            self.log_forces(update.world, forces)?;
        }
        self.updates += 1;
        Ok(())
    }

    fn on_step_recorded(&mut self, r: &StepRecord, _world: &dyn Simulator) -> Result<()> {
        self.stream.set_time_sequence("step", r.step as i64);
        self.log_scalar("scalars/yaw/true_rad", r.truth_rpy[2])?;
        self.log_scalar("scalars/yaw/estimate_rad", r.estimate_rpy[2])?;
        self.log_scalar("scalars/yaw_error_deg", r.yaw_error.to_degrees())?;
        self.log_scalar("scalars/yaw_change_rad", r.yaw_change)?;
        let held = r.contacts_held.iter().filter(|&&c| c).count();
        self.log_scalar("scalars/contacts_held", held as f64)?;
        for (name, force) in ["index", "middle", "thumb"].iter().zip(r.normal_forces) {
            self.log_scalar(&format!("scalars/normal_force_n/{name}"), force)?;
        }
        self.log_scalar("scalars/handle_top_offset_mm", 1e3 * r.handle_top_offset)?;
        self.log_scalar("scalars/fitness", r.fitness)?;
        if let Some(eta) = r.lp_eta {
            self.log_scalar("scalars/lp_eta", eta)?;
        }
        let ms = &r.ms;
        for (name, v) in [
            ("perception", ms.perception),
            ("plan", ms.plan),
            ("correction", ms.correction),
            ("simulation", ms.simulation),
        ] {
            self.log_scalar(&format!("scalars/ms/{name}"), v)?;
        }
        Ok(())
    }
}

/// One primitive into its batch, at its world pose.
fn add_primitive(batch: &mut ShapeBatch, p: &RenderPrimitive, color: Color) {
    let pose = &p.world_from_shape;
    let centre = f32x3(&pose.translation.vector);
    match p.shape.as_typed_shape() {
        TypedShape::Cuboid(c) => {
            batch.boxes.push((
                centre,
                f32x3(&c.half_extents),
                quaternion(&pose.rotation),
                color,
            ));
        }
        TypedShape::Ball(b) => batch.spheres.push((b.radius as f32, centre, color)),
        TypedShape::Cylinder(c) => {
            // parry's cylinder runs along its y axis, rerun's along z: turn z onto y.
            let z_to_y =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
            batch.cylinders.push((
                (2.0 * c.half_height) as f32,
                c.radius as f32,
                centre,
                quaternion(&(pose.rotation * z_to_y)),
                color,
            ));
        }
        TypedShape::Capsule(c) => {
            // rerun's capsule runs from its origin along +z: place it at one end.
            let (a, b) = (pose * c.segment.a, pose * c.segment.b);
            let axis = b - a;
            let turn =
                UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                });
            batch.capsules.push((
                axis.norm() as f32,
                c.radius as f32,
                f32x3(&a.coords),
                quaternion(&turn),
                color,
            ));
        }
        _ => {}
    }
}

fn f32x3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::shape::SharedShape;

    fn primitive(shape: SharedShape, pose: Isometry3<f64>) -> RenderPrimitive {
        RenderPrimitive {
            shape,
            world_from_shape: pose,
            segment: segment::SCREWDRIVER,
        }
    }

    #[test]
    fn a_capsule_starts_at_its_segment_end_and_spans_it() {
        let pose = Isometry3::translation(0.1, 0.0, 1.0);
        let p = primitive(SharedShape::capsule_y(0.02, 0.005), pose);
        let mut batch = ShapeBatch::default();
        add_primitive(&mut batch, &p, Color::from_rgb(1, 2, 3));
        let (length, radius, start, turn, _) = batch.capsules[0];
        approx::assert_relative_eq!(length, 0.04, epsilon = 1e-6);
        approx::assert_relative_eq!(radius, 0.005, epsilon = 1e-7);
        approx::assert_relative_eq!(start[1], -0.02, epsilon = 1e-6);
        // +z turned onto +y: the quaternion of a quarter turn about -x.
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            f64::from(turn.0[3]),
            f64::from(turn.0[0]),
            f64::from(turn.0[1]),
            f64::from(turn.0[2]),
        ));
        approx::assert_relative_eq!(q * Vector3::z(), Vector3::y(), epsilon = 1e-6);
    }

    #[test]
    fn a_cylinder_keeps_its_centre_and_turns_its_axis_onto_parrys_y() {
        let pose = Isometry3::translation(0.0, 0.0, 1.3);
        let p = primitive(SharedShape::cylinder(0.05, 0.01), pose);
        let mut batch = ShapeBatch::default();
        add_primitive(&mut batch, &p, Color::from_rgb(1, 2, 3));
        let (length, _, centre, turn, _) = batch.cylinders[0];
        approx::assert_relative_eq!(length, 0.1, epsilon = 1e-6);
        assert_eq!(centre, [0.0, 0.0, 1.3]);
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            f64::from(turn.0[3]),
            f64::from(turn.0[0]),
            f64::from(turn.0[1]),
            f64::from(turn.0[2]),
        ));
        approx::assert_relative_eq!(q * Vector3::z(), Vector3::y(), epsilon = 1e-6);
    }
}
