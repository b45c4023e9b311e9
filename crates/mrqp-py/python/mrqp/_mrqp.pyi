"""Type stubs of the native module `mrqp._mrqp` (crates/mrqp-py/src). Shapes in the docstrings: `nq`, `nv`
are the model's configuration and velocity sizes; SI units; free flyer `q = [x, y, z, qx, qy, qz, qw]`, its
velocity `[v; w]` in the base frame; spatial vectors `[linear; angular]` (Pinocchio's conventions)."""

from os import PathLike
from typing import Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

F64 = npt.NDArray[np.float64]
StrPath = Union[str, "PathLike[str]"]
State = Tuple[F64, F64]

class MrqpError(ValueError):
    """An error of the Rust library; the message says where (file, line, frame, joint) and how to fix it."""

class ReferenceFrame:
    """The frame a Jacobian is expressed in (Pinocchio's `ReferenceFrame`)."""

    WORLD: "ReferenceFrame"
    LOCAL: "ReferenceFrame"
    LOCAL_WORLD_ALIGNED: "ReferenceFrame"

WORLD: ReferenceFrame
LOCAL: ReferenceFrame
LOCAL_WORLD_ALIGNED: ReferenceFrame

class SE3:
    """A rigid transform (Pinocchio's `SE3`)."""

    def __init__(self, rotation: Optional[F64] = None, translation: Optional[F64] = None) -> None:
        """rotation (3, 3) orthonormal, det +1; translation (3,) m; each defaults to the identity's."""
    @staticmethod
    def Identity() -> "SE3": ...

    @property
    def translation(self) -> F64:
        """(3,) m."""
    @property
    def rotation(self) -> F64:
        """(3, 3)."""
    @property
    def homogeneous(self) -> F64:
        """(4, 4)."""
    def inverse(self) -> "SE3": ...
    def __mul__(self, other: "SE3") -> "SE3": ...

class Model:
    """A compiled kinematic tree (Pinocchio's `Model`), immutable."""

    @staticmethod
    def from_urdf(path: StrPath, free_flyer: bool = True) -> "Model":
        """A URDF file, the root on a free flyer unless `free_flyer=False`."""
    @staticmethod
    def from_urdf_string(text: str, free_flyer: bool = True) -> "Model": ...
    @staticmethod
    def load(name: str, free_flyer: bool = True) -> "Model":
        """A model of the model cache (`"jvrc1"`, `"talos"`, ...; `cargo xtask models`)."""
    @staticmethod
    def cached_urdf_path(name: str) -> str: ...
    def createData(self) -> "Data": ...
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def njoints(self) -> int: ...
    @property
    def nframes(self) -> int: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def frame_names(self) -> list[str]: ...
    @property
    def idx_qs(self) -> list[int]: ...
    @property
    def idx_vs(self) -> list[int]: ...
    @property
    def parents(self) -> list[int]: ...
    @property
    def lowerPositionLimit(self) -> F64:
        """(nq,)."""
    @property
    def upperPositionLimit(self) -> F64:
        """(nq,)."""
    @property
    def velocityLimit(self) -> F64:
        """(nv,)."""
    @property
    def effortLimit(self) -> F64:
        """(nv,)."""
    @property
    def gravity(self) -> F64:
        """(6,) `[g; 0]`, m/s²."""
    def total_mass(self) -> float:
        """kg."""
    def has_free_flyer(self) -> bool: ...
    def getFrameId(self, name: str) -> int:
        """Raises `KeyError` for an unknown name."""
    def existFrame(self, name: str) -> bool: ...
    def getJointId(self, name: str) -> int: ...
    def frame(self, id: int) -> Tuple[str, int, str, SE3]:
        """(name, parent joint, kind, placement in the parent joint)."""

class Data:
    """Per-call buffers of one `Model` (Pinocchio's `Data`)."""

    def __init__(self, model: Model) -> None: ...
    @property
    def tau(self) -> F64:
        """(nv,) N·m, N."""
    @property
    def ddq(self) -> F64:
        """(nv,)."""
    @property
    def M(self) -> F64:
        """(nv, nv), full and symmetric."""
    @property
    def Jcom(self) -> F64:
        """(3, nv)."""
    @property
    def Ag(self) -> F64:
        """(6, nv)."""
    @property
    def J(self) -> F64:
        """(6, nv), WORLD."""
    @property
    def hg(self) -> F64:
        """(6,) `[p; L_G]`."""
    @property
    def com(self) -> list[Tuple[float, float, float]]:
        """(njoints, 3) m."""
    @property
    def vcom(self) -> F64:
        """(3,) m/s."""
    @property
    def acom(self) -> F64:
        """(3,) m/s²."""
    @property
    def mass(self) -> list[float]:
        """(njoints,) kg."""
    @property
    def oMi(self) -> list[SE3]: ...
    @property
    def oMf(self) -> list[SE3]: ...
    @property
    def liMi(self) -> list[SE3]: ...

def rnea(model: Model, data: Data, q: F64, v: F64, a: F64) -> F64:
    """Inverse dynamics, (nv,) N·m, N. q (nq,), v, a (nv,)."""

def crba(model: Model, data: Data, q: F64) -> F64:
    """The mass matrix (nv, nv), full and symmetric."""

def aba(model: Model, data: Data, q: F64, v: F64, tau: F64) -> F64:
    """Forward dynamics (nv,)."""

def nonLinearEffects(model: Model, data: Data, q: F64, v: F64) -> F64:
    """`C(q, v) v + g(q)` (nv,)."""

def computeGeneralizedGravity(model: Model, data: Data, q: F64) -> F64:
    """`g(q)` (nv,)."""

def forwardKinematics(
    model: Model, data: Data, q: F64, v: Optional[F64] = None, a: Optional[F64] = None
) -> None: ...
def updateFramePlacements(model: Model, data: Data) -> None: ...
def updateFramePlacement(model: Model, data: Data, frame_id: int) -> SE3: ...
def framesForwardKinematics(model: Model, data: Data, q: F64) -> None: ...
def computeJointJacobians(model: Model, data: Data, q: F64) -> F64:
    """(6, nv), WORLD."""

def getFrameJacobian(model: Model, data: Data, frame_id: int, rf: ReferenceFrame) -> F64:
    """(6, nv)."""

def computeFrameJacobian(
    model: Model, data: Data, q: F64, frame_id: int, rf: ReferenceFrame = ...
) -> F64:
    """(6, nv), default LOCAL."""

def getJointJacobian(model: Model, data: Data, joint_id: int, rf: ReferenceFrame) -> F64:
    """(6, nv)."""

def centerOfMass(
    model: Model, data: Data, q: F64, v: Optional[F64] = None, a: Optional[F64] = None
) -> F64:
    """(3,) m, world."""

def jacobianCenterOfMass(model: Model, data: Data, q: F64) -> F64:
    """(3, nv)."""

def ccrba(model: Model, data: Data, q: F64, v: F64) -> F64:
    """`A_G` (6, nv)."""

def computeCentroidalMomentum(model: Model, data: Data, q: F64, v: F64) -> F64:
    """`h_G` (6,)."""

def neutral(model: Model) -> F64:
    """(nq,)."""

def integrate(model: Model, q: F64, v: F64) -> F64:
    """`q ⊕ v` (nq,)."""

def difference(model: Model, q0: F64, q1: F64) -> F64:
    """`q1 ⊖ q0` (nv,)."""

def randomConfiguration(model: Model) -> F64:
    """(nq,), seeded by `seed`."""

def seed(seed: int) -> None: ...
def human(
    height_m: float,
    mass_kg: float,
    sex: str = "male",
    segment_points: Optional[Mapping[str, Mapping[str, Sequence[float]]]] = None,
) -> Tuple[Model, str]:
    """The generated human (m, kg, "male" or "female") and its URDF text."""

def repository_root() -> str: ...

class Take:
    """A motion-capture take in MVN's 23 segments and world (Z up, m, s). T: normal frames, S: segments."""

    def __len__(self) -> int: ...
    @property
    def path(self) -> str: ...
    @property
    def format(self) -> str: ...
    @property
    def subject(self) -> str: ...
    @property
    def frame_rate(self) -> float:
        """Hz."""
    @property
    def n_frames(self) -> int: ...
    @property
    def configuration(self) -> Optional[str]: ...
    @property
    def special_frames(self) -> list[str]: ...
    @property
    def time(self) -> F64:
        """(T,) s."""
    @property
    def segment_names(self) -> list[str]: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def positions(self) -> F64:
        """(T, S, 3) m."""
    @property
    def orientations(self) -> F64:
        """(T, S, 4) `[qx, qy, qz, qw]`, world <- segment."""
    @property
    def center_of_mass(self) -> Optional[F64]:
        """(T, 3) m, or None."""
    def joint_angles(self, sequence: str = "zxy") -> F64:
        """(T, 22, 3) degrees, MVN's jointAngle ("zxy") or jointAngleXZY ("xzy")."""
    @property
    def segment_points(self) -> dict[str, dict[str, Tuple[float, float, float]]]:
        """{segment: {point: (x, y, z)}} m, segment frame."""

def read_take(path: StrPath, up_axis: Optional[str] = None, length_unit_m: Optional[float] = None) -> Take:
    """MVNX v3/v4 or BVH, the format from the content."""

class Retargeted:
    """A take on the generated human: t (T,) s, q (T, nq), v, a (T, nv), the model and its URDF."""

    def __len__(self) -> int: ...
    @property
    def t(self) -> F64: ...
    @property
    def q(self) -> F64: ...
    @property
    def v(self) -> F64: ...
    @property
    def a(self) -> F64: ...
    @property
    def model(self) -> Model: ...
    @property
    def urdf(self) -> str: ...
    @property
    def q_names(self) -> list[str]: ...
    @property
    def v_names(self) -> list[str]: ...
    @property
    def max_segment_residual_m(self) -> float: ...

def retarget(
    take: Take,
    rate_hz: Optional[float] = None,
    height_m: Optional[float] = None,
    mass_kg: float = 70.0,
    sex: str = "male",
    fit_subject: bool = True,
) -> Retargeted: ...

class EntityId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class ComTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class PostureTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class FramePoseTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class MirroredHandTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class ForceRegularisationTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class ContactId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class FramePositionTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class FrameOrientationTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class RelativePoseTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class MomentumTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class JointTorqueTaskId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class ComDamperId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class GeometryId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class CollisionPairId:
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int:
        """Its index in its builder's order (a contact: its row of `Step.wrenches`)."""
    @property
    def entity(self) -> int:
        """The index of the entity it acts on in `Controller.entity_names`."""

class Geometry:
    """A convex collision shape placed in a frame (m); `placement`: frame <- geometry (identity by default)."""

    @staticmethod
    def sphere(radius: float, placement: Optional[SE3] = None) -> "Geometry": ...
    @staticmethod
    def capsule(a: F64, b: F64, radius: float, placement: Optional[SE3] = None) -> "Geometry":
        """The segment a-b (3,) swept by a sphere of `radius`."""
    @staticmethod
    def cuboid(half_extents: F64, placement: Optional[SE3] = None) -> "Geometry":
        """half_extents (3,) along the placement's axes."""
    @staticmethod
    def convex_hull(points: Sequence[Sequence[float]], placement: Optional[SE3] = None) -> "Geometry":
        """points: n rows of 3 coordinates."""

class Step:
    """One step's result; its arrays are the controller's, overwritten by the next step."""

    @property
    def status(self) -> str: ...
    @property
    def fallback(self) -> bool: ...
    @property
    def objective(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def primal_residual(self) -> float: ...
    @property
    def accelerations(self) -> Tuple[F64, ...]:
        """Per entity (nv,)."""
    @property
    def torques(self) -> Tuple[F64, ...]:
        """Per entity (nv,) N·m, N."""
    @property
    def wrenches(self) -> F64:
        """(n_contacts, 6) `[f; n]` world axes, moment about the world origin (N, N·m)."""
    @property
    def contact_active(self) -> npt.NDArray[np.bool_]:
        """(n_contacts,)."""
    @property
    def timings_us(self) -> F64:
        """(7,) µs, `Controller.timing_names`."""

class ControllerBuilder:
    """A controller from Python calls (`mrqp::ControllerBuilder`); `dt` in s. Handles of one builder only."""

    def __init__(self, dt: float) -> None: ...
    @property
    def dt(self) -> float: ...
    def add_robot(self, name: str, model: Model) -> EntityId:
        """Actuated but for a free flyer's six coordinates; torque limits ±model.effortLimit."""
    def add_object(self, name: str, model: Model) -> EntityId:
        """Unactuated."""
    def add_entity(
        self, name: str, model: Model, actuated: Sequence[bool], lower: Sequence[float], upper: Sequence[float]
    ) -> EntityId:
        """actuated (nv,); lower, upper: the actuated coordinates' torque limits (N·m, N)."""
    def add_contact(
        self,
        name: str,
        entity: EntityId,
        frame: str,
        half_extents: Optional[Tuple[float, float]] = None,
        placement: Optional[SE3] = None,
        mu: float = 0.7,
        generators: int = 4,
        max_force: Optional[float] = None,
        other: Optional[EntityId] = None,
        other_frame: Optional[str] = None,
        active: bool = True,
        kind: Optional[str] = None,
        points: Optional[Sequence[Sequence[float]]] = None,
    ) -> ContactId:
        """A rectangle (half extents, m), `points` (n rows of 3, m, in `frame`) or a point, contact frame
        `placement` (frame <- contact, z the normal), with the environment or with `other`'s `other_frame`
        (one shared force block). kind: "linearised" (mu, generators edges), "exact" (the exact cone, mu) or
        "bilateral" (max_force, N); default bilateral when max_force is given, else linearised."""
    def add_com_task(
        self,
        name: str,
        entity: EntityId,
        target: F64,
        stiffness: float,
        weight: float,
        damping: Optional[float] = None,
    ) -> ComTaskId:
        """target (3,) m, world; stiffness 1/s², damping 1/s (default 2√stiffness)."""
    def add_posture_task(
        self,
        name: str,
        entity: EntityId,
        target: F64,
        stiffness: float,
        weight: float,
        skip_free_flyer: bool = True,
        damping: Optional[float] = None,
    ) -> PostureTaskId:
        """target (nq,)."""
    def add_frame_pose_task(
        self,
        name: str,
        entity: EntityId,
        frame: str,
        target: SE3,
        stiffness: float,
        weight: float,
        damping: Optional[float] = None,
    ) -> FramePoseTaskId:
        """target: world <- frame."""
    def add_force_regularisation(self, name: str, weight: float) -> ForceRegularisationTaskId:
        """weight ‖λ‖² (1/N²)."""
    def add_joint_limit_dampers(self, entity: EntityId) -> None: ...
    def add_frame_position_task(
        self,
        name: str,
        entity: EntityId,
        frame: str,
        target: F64,
        stiffness: float,
        weight: float,
        damping: Optional[float] = None,
    ) -> FramePositionTaskId:
        """target (3,) m, world."""
    def add_frame_orientation_task(
        self,
        name: str,
        entity: EntityId,
        frame: str,
        target: SE3,
        stiffness: float,
        weight: float,
        damping: Optional[float] = None,
    ) -> FrameOrientationTaskId:
        """target's rotation (world <- frame); its translation is ignored."""
    def add_relative_pose_task(
        self,
        name: str,
        entity: EntityId,
        frame: str,
        other: EntityId,
        other_frame: str,
        target: SE3,
        stiffness: float,
        weight: float,
        damping: Optional[float] = None,
    ) -> RelativePoseTaskId:
        """target: other_frame <- frame."""
    def add_momentum_task(self, name: str, entity: EntityId, gain: float, weight: float) -> MomentumTaskId:
        """Centroidal momentum towards zero, gain 1/s."""
    def add_mirrored_hand_task(
        self,
        name: str,
        entity: EntityId,
        frame: str,
        stiffness: float,
        weight: float,
        position_only: bool = True,
        damping: Optional[float] = None,
    ) -> MirroredHandTaskId:
        """The paper's eqs. 8-12 on the robot hand `frame`; inputs by `Controller.set_mirrored_hand_inputs`."""
    def add_joint_torque_task(self, name: str, entity: EntityId, weight: float) -> JointTorqueTaskId:
        """weight ‖τ_actuated‖² (1/(N·m)²)."""
    def add_force_rate_regularisation(
        self, name: str, contacts: Sequence[ContactId], weight: float
    ) -> ForceRegularisationTaskId:
        """weight ‖λ_c − λ_c⁻‖² over `contacts` (1/N²); weight = w_f τ / dt for a time constant τ (s)."""
    def add_com_bound_damper(
        self,
        entity: EntityId,
        support: Sequence[ContactId],
        interaction: float,
        security: float,
        damping: float,
        damping_offset: float,
    ) -> ComDamperId:
        """Eq. 7: the CoM's ground projection inside the support of the active `support` contacts; m, m/s."""
    def add_collision_geometry(self, entity: EntityId, frame: str, name: str, geometry: Geometry) -> GeometryId: ...
    def add_collision_avoidance(
        self,
        name: str,
        a: GeometryId,
        b: GeometryId,
        interaction: float,
        security: float,
        damping: float,
        damping_offset: float,
    ) -> CollisionPairId:
        """One damper row keeping `a` away from `b`; m, m/s (damping 0: automatic)."""
    def kinematic_only(self) -> None:
        """No dynamics rows, no contact forces (the cascade's first stage)."""
    def cascade(self, entity: EntityId, stage: "ControllerBuilder") -> None:
        """The cascaded QP-MRQP: `stage` (copied now) runs first, its accelerations of `entity` imposed."""
    def contact_gains(self, stiffness: float, damping: float) -> None:
        """K_p (1/s²), K_d (1/s) of the contacts' kinematic rows (Rust default 0, 0)."""
    def diagonal_regularisation(self, epsilon: float) -> None:
        """ε added to the Hessian's diagonal (Rust default 0)."""
    def torques_as_variables(self) -> None: ...
    def backend(self, name: str) -> None:
        """"active_set" (the Rust default) or "clarabel", with their Rust default settings."""
    def build(self) -> "Controller":
        """Every frame name and handle checked (mrqp.MrqpError with the Rust message)."""

class Controller:
    """The multi-robot QP controller: of a scenario (robot, human, pole) or of a `ControllerBuilder`."""

    @staticmethod
    def from_scenario(path_or_name: StrPath, **overrides: object) -> "Controller": ...
    @property
    def dt(self) -> float:
        """s."""
    @property
    def entity_names(self) -> list[str]: ...
    @property
    def models(self) -> list[Model]: ...
    @property
    def contact_names(self) -> list[str]: ...
    @property
    def task_names(self) -> list[str]: ...
    @property
    def timing_names(self) -> list[str]: ...
    def initial_states(self) -> list[State]: ...
    @property
    def robot_com(self) -> ComTaskId: ...
    @property
    def robot_hands(self) -> Tuple[MirroredHandTaskId, MirroredHandTaskId]: ...
    @property
    def robot_grips(self) -> Tuple[ContactId, ContactId]: ...
    @property
    def human_posture(self) -> Optional[PostureTaskId]: ...
    @property
    def human_palms(self) -> Optional[Tuple[FramePoseTaskId, FramePoseTaskId]]: ...
    @property
    def stage_human_posture(self) -> Optional[PostureTaskId]:
        """The cascade's first stage's posture task (cascaded method)."""
    @property
    def stage_human_palms(self) -> Optional[Tuple[FramePoseTaskId, FramePoseTaskId]]: ...
    def step(self, states: Sequence[State]) -> Step:
        """Runs without the GIL (the states are copied first)."""
    def set_com_target(
        self, task: ComTaskId, c: F64, dc: Optional[F64] = None, ddc: Optional[F64] = None
    ) -> None:
        """c (3,) m, dc m/s, ddc m/s², world."""
    def set_posture_target(
        self, task: PostureTaskId, q: F64, v: Optional[F64] = None, a: Optional[F64] = None
    ) -> None: ...
    def set_frame_target(
        self,
        task: Union[FramePoseTaskId, FramePositionTaskId, FrameOrientationTaskId],
        placement: SE3,
        velocity: Optional[F64] = None,
        acceleration: Optional[F64] = None,
    ) -> None:
        """velocity, acceleration (6,) `[linear; angular]`; a position task reads the translation, an
        orientation task the rotation."""
    def set_relative_pose_target(self, task: RelativePoseTaskId, b_from_a: SE3) -> None:
        """Frame a's placement in frame b."""
    def set_momentum_target(self, task: MomentumTaskId, h: F64, hdot: Optional[F64] = None) -> None:
        """h (6,) `[linear; angular]` kg·m/s, kg·m²/s (world axes, about the CoM); hdot N, N·m."""
    def set_mirrored_hand_inputs(
        self, task: MirroredHandTaskId, world_from_robot_ref: SE3, human_ref_from_hand: SE3
    ) -> None: ...
    def begin_mirrored_hand_contact(self, task: MirroredHandTaskId) -> None:
        """Eq. 11's contact mode from now (call it with the robot's grasp)."""
    def end_mirrored_hand_contact(self, task: MirroredHandTaskId) -> None: ...
    def set_contact_active(self, contact: ContactId, active: bool) -> None: ...
    def contact_active(self, contact: ContactId) -> bool: ...
    def com_bound_distances(self, damper: ComDamperId) -> F64:
        """Signed distances (m) of the CoM to each half-plane of the support (inf for unused rows)."""
    def set_task_weight(self, task: object, weight: float) -> None:
        """Any task handle of this controller or of its cascade's first stage."""
