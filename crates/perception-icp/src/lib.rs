//! # perception-icp
mod axis_sweep;
mod camera;
mod error;
mod feature_matching;
mod fpfh;
mod icp;
mod kabsch;
mod mesh_sampling;
mod nearest_grid;
mod neighbours;
mod normals;
mod pair_features;
mod pipeline;
mod ply;
mod point_cloud;
mod pose_blend;
mod radius_grid;
mod ransac;
mod voxel;
pub use camera::{
    depth_to_cloud, DepthImage, DepthMask, Intrinsics, PaperIntrinsics, SegmentationImage,
};
pub use error::{PerceptionError, Result};
pub use feature_matching::match_features;
pub use fpfh::{compute_fpfh, Fpfh, FpfhConfig};
pub use icp::{icp, IcpConfig, IcpMetric, IcpResult, IcpTarget};
pub use kabsch::kabsch;
pub use mesh_sampling::sample_mesh_surface;
pub use nearest_grid::{NearestGrid, NearestPoint};
pub use neighbours::Neighbours;
pub use normals::{estimate_normals, NormalConfig, NormalOrientation};
pub use pipeline::{
    AxisSweep, Estimate, EstimateStatus, PoseEstimator, RegistrationConfig, RegistrationPipeline,
    StageTimes,
};
pub use ply::{read_ply, write_ply, PlyFormat};
pub use point_cloud::PointCloud;
pub use pose_blend::blend_poses;
pub use radius_grid::{radius_neighbourhoods, Neighbourhoods};
pub use ransac::{ransac, RansacConfig, RansacResult, RansacStatus};
pub use voxel::voxel_downsample;
