//! [`Data`]: every buffer the algorithms write, sized once by [`Data::new`] (Pinocchio's `Data`).
//!
//! Fields are grouped by the algorithm that writes them. Matrices are stored column-major in plain vectors
//! and exposed as faer views by the accessors.

use faer::{MatMut, MatRef};
use mrqp_spatial::{Force, Mat6, Motion, OriginInertia, Se3, Vec3};

use crate::model::Model;

/// Per-call buffers of the algorithms for one [`Model`]. Creating it allocates; the algorithms never do.
#[derive(Clone, Debug)]
pub struct Data {
    // --- forward kinematics (positions) ---
    /// `parent_from_joint(q)` of each joint (`liMi`).
    pub parent_from_joint: Vec<Se3>,
    /// `world_from_joint(q)` of each joint (`oMi`).
    pub world_from_joint: Vec<Se3>,
    /// `world_from_frame(q)` of each frame (`oMf`), written by [`crate::update_frame_placements`].
    pub world_from_frame: Vec<Se3>,
    // --- forward kinematics (velocities, accelerations), RNEA ---
    /// Spatial velocity of each joint's body, in the joint frame (m/s, rad/s).
    pub v: Vec<Motion>,
    /// Spatial acceleration of each joint's body, in the joint frame, without gravity.
    pub a: Vec<Motion>,
    /// Spatial acceleration with the gravity offset (`a - g`), in the joint frame (RNEA, ABA).
    pub a_gf: Vec<Motion>,
    /// Spatial force transmitted by each joint to its body, in the joint frame (RNEA).
    pub f: Vec<Force>,
    /// Joint torques (nv): output of RNEA, non-linear effects and gravity.
    pub tau: Vec<f64>,
    /// Generalised accelerations (nv): output of ABA.
    pub ddq: Vec<f64>,
    // --- Jacobians (6 × nv, column-major, world frame at the world origin) ---
    pub(crate) jacobian_world: Vec<f64>,
    // --- CRBA / centroidal ---
    pub(crate) mass_matrix: Vec<f64>,
    pub(crate) mass_matrix_dirty: bool,
    /// Composite inertia of each subtree, in the world frame, written by [`crate::ccrba`].
    pub world_composite_inertia: Vec<OriginInertia>,
    pub(crate) centroidal_matrix: Vec<f64>,
    /// Centroidal momentum `h_G = [p; L_G]` (linear; angular about the CoM, world axes).
    pub centroidal_momentum: Force,
    /// Time derivative of the centroidal momentum `ḣ_G` (world axes, about the CoM).
    pub centroidal_momentum_rate: Force,
    /// Centroidal momentum drift `Ȧ_G v` (`ḣ_G` at zero acceleration and zero gravity).
    pub centroidal_drift: Force,
    /// Each body's spatial acceleration at `v̇ = 0` without gravity, in the joint frame (the drift of
    /// [`crate::centroidal_momentum_time_variation`]).
    pub(crate) drift_acceleration: Vec<Motion>,
    // --- centre of mass ---
    /// Mass of each subtree (kg); `subtree_mass[0]` is the total mass.
    pub subtree_mass: Vec<f64>,
    /// Centre of mass of each subtree in the world frame (m); `subtree_com[0]` is the model's CoM.
    pub subtree_com: Vec<Vec3>,
    /// CoM velocity in the world frame (m/s).
    pub com_velocity: Vec3,
    /// CoM acceleration in the world frame (m/s²).
    pub com_acceleration: Vec3,
    pub(crate) com_jacobian: Vec<f64>,
    // --- ABA scratch ---
    pub(crate) articulated_inertia: Vec<Mat6>,
    pub(crate) bias_force: Vec<Force>,
    pub(crate) aba_u: Vec<[[f64; 6]; 6]>,
    pub(crate) aba_dinv: Vec<[f64; 36]>,
    pub(crate) aba_tau: Vec<f64>,
    // --- scratch for frame Jacobians and composite columns (6 × nv) ---
    pub(crate) scratch6: Vec<f64>,
    // --- CRBA: each tree in the frame of its root joint ---
    /// `root_from_joint(q)` of each joint, the root being the joint's ancestor whose parent is the universe.
    pub(crate) root_from_joint: Vec<Se3>,
    /// Composite inertia of each subtree in the frame of its tree's root joint.
    pub(crate) root_composite_inertia: Vec<OriginInertia>,
    /// The joint Jacobians' columns in the frame of their tree's root joint (6 × nv); not written for a
    /// non-root ball joint, whose F CRBA takes from its placement.
    pub(crate) root_jacobian: Vec<f64>,
}

impl Data {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Data {
        let nj = model.njoints;
        let nv = model.nv;
        Data {
            parent_from_joint: vec![Se3::IDENTITY; nj],
            world_from_joint: vec![Se3::IDENTITY; nj],
            world_from_frame: vec![Se3::IDENTITY; model.frames.len()],
            v: vec![Motion::ZERO; nj],
            a: vec![Motion::ZERO; nj],
            a_gf: vec![Motion::ZERO; nj],
            f: vec![Force::ZERO; nj],
            tau: vec![0.0; nv],
            ddq: vec![0.0; nv],
            jacobian_world: vec![0.0; 6 * nv],
            mass_matrix: vec![0.0; nv * nv],
            mass_matrix_dirty: false,
            world_composite_inertia: vec![OriginInertia::ZERO; nj],
            centroidal_matrix: vec![0.0; 6 * nv],
            centroidal_momentum: Force::ZERO,
            centroidal_momentum_rate: Force::ZERO,
            centroidal_drift: Force::ZERO,
            drift_acceleration: vec![Motion::ZERO; nj],
            subtree_mass: vec![0.0; nj],
            subtree_com: vec![Vec3::ZERO; nj],
            com_velocity: Vec3::ZERO,
            com_acceleration: Vec3::ZERO,
            com_jacobian: vec![0.0; 3 * nv],
            articulated_inertia: vec![Mat6::ZERO; nj],
            bias_force: vec![Force::ZERO; nj],
            aba_u: vec![[[0.0; 6]; 6]; nj],
            aba_dinv: vec![[0.0; 36]; nj],
            aba_tau: vec![0.0; nv],
            scratch6: vec![0.0; 6 * nv],
            root_from_joint: vec![Se3::IDENTITY; nj],
            root_composite_inertia: vec![OriginInertia::ZERO; nj],
            root_jacobian: vec![0.0; 6 * nv],
        }
    }

    /// The joint Jacobians `J` (6 × nv) in the WORLD convention (spatial velocity of each body in world
    /// coordinates at the world origin), written by [`crate::compute_joint_jacobians`]. Column `k` is the
    /// motion axis of velocity coordinate `k`.
    pub fn joint_jacobians(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.jacobian_world, 6, self.tau.len())
    }
    /// The joint-space mass matrix `M` (nv × nv, symmetric), written by [`crate::crba`].
    pub fn mass_matrix(&self) -> MatRef<'_, f64> {
        let nv = self.tau.len();
        MatRef::from_column_major_slice(&self.mass_matrix, nv, nv)
    }
    /// Mutable view of the mass matrix (e.g. to add armature).
    pub fn mass_matrix_mut(&mut self) -> MatMut<'_, f64> {
        let nv = self.tau.len();
        self.mass_matrix_dirty = true;
        MatMut::from_column_major_slice_mut(&mut self.mass_matrix, nv, nv)
    }
    /// The mass matrix as a column-major slice (nv²).
    pub fn mass_matrix_slice(&self) -> &[f64] {
        &self.mass_matrix
    }
    /// The CoM Jacobian `J_com` (3 × nv, world frame), written by [`crate::jacobian_center_of_mass`].
    pub fn com_jacobian(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.com_jacobian, 3, self.tau.len())
    }
    /// The centroidal momentum matrix `A_G` (6 × nv): `h_G = A_G v`, written by [`crate::ccrba`].
    pub fn centroidal_momentum_matrix(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.centroidal_matrix, 6, self.tau.len())
    }
    /// The centre of mass of the whole model in the world frame (m).
    pub fn com(&self) -> Vec3 {
        self.subtree_com[0]
    }
}
